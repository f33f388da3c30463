//! Cross-crate and paper-reproduction tests live in `tests/tests/`: one integration-test
//! binary, `tests/tests/main.rs`, with a module per subject; the model suites they share are
//! here.

pub mod model_suite;
pub mod real_stream;
pub mod scenario;
pub mod soak;
