//! The cross-crate tests of spallgauge, one integration-test binary (`--test integration`)
//! with a module per subject and the shared [`fixtures`]:
//!
//! * [`paper`]: the paper's figures with the default NU1007 parameters;
//! * [`adaptive_accuracy`]: the table's adaptive integrator against the RK4 reference;
//! * [`table_accuracy`]: the committed NU1007 table against direct simulation;
//! * [`table_bits`]: every single-bit flip of every committed table is rejected;
//! * [`properties`]: property tests of the table reader and the estimator;
//! * [`estimator_e2e`]: the estimator's accuracy on model recordings;
//! * [`model_accuracy`]: the estimator on every shipped table's own model recordings;
//! * [`estimator_bad_input`], [`bad_input_matrix`] and [`bad_recording_files`]: unusable
//!   input, each with its own status or error.
//!
//! One module's tests run as `cargo test --release -p spallgauge-tests --test integration
//! <module>::` (libtest's name filter; `paper::` for the paper's figures).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod fixtures;

mod adaptive_accuracy;
mod bad_input_matrix;
mod bad_recording_files;
mod estimator_bad_input;
mod estimator_e2e;
mod model_accuracy;
mod paper;
mod properties;
mod scenarios;
mod table_accuracy;
mod table_bits;
