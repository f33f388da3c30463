//! # firmware-sim
//!
//! A std harness that replays test-rig recordings through `estimator-core` block by block,
//! as firmware would. This library part holds the recording readers ([`recording`]) and the
//! parser for the shared recordings' manifest ([`manifest`]).

pub mod batch;
pub mod batch_plot;
pub mod conditions;
pub mod explain;
pub mod manifest;
pub mod plots;
pub mod raw;
pub mod recording;
pub mod report;
pub mod run;
pub mod sha256;

pub use recording::{
    open, read_all, Format, OpenOptions, Recording, RecordingError, RecordingReader,
};
