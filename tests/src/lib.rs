//! Cross-crate and paper-reproduction tests live in `tests/tests/`: one integration-test
//! binary, `tests/tests/main.rs`, with a module per subject.

pub mod model_suite;
