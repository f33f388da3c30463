//! # estimator-core
//!
//! The part of spallgauge that runs inside edge firmware: bearing kinematics, the calibration
//! table format, and (in later modules) the streaming dual-impulse estimator.
//!
//! `#![no_std]`, no allocation, no panics. Everything is in SI units (m, N, s, Hz) unless a
//! name says otherwise.
//!
//! ```
//! use estimator_core::kinematics::Geometry;
//! // The paper's NU1007: 16 rollers of 6.5 mm on a 48.5 mm pitch circle.
//! let g = Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap();
//! let f = g.frequencies(4.0);
//! assert!((f.bpfo_hz - 27.711).abs() < 1e-3);
//! assert!((f.bpfi_hz - 36.289).abs() < 1e-3);
//! ```
#![no_std]
#![deny(missing_docs)]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing,
    clippy::unreachable,
    clippy::todo,
    clippy::unimplemented
)]

pub mod biquad;
pub mod envelope;
pub mod estimator;
pub mod fault;
pub mod goertzel;
pub mod impulse;
pub mod kinematics;
pub mod kurtosis;
pub mod stats;
pub mod table;
pub use table::{FaultKind, LookupError, Table, TableError};
