//! Cross-crate and paper-reproduction tests live in `tests/tests/`.
