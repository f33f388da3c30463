//! # estimator-core
//!
//! The part of spallgauge that runs inside edge firmware: it streams accelerometer samples
//! through band-pass filtering and envelope detection, times the two impulses a rolling
//! element makes as it crosses a spall (losing, then regaining, compression), decides the
//! fault kind from the envelope spectrum, and inverts a calibration table (built offline by
//! `table-gen` from the dynamic model) to report the spall size with a bound.
//!
//! `#![no_std]`, no allocation, no panics (clippy denies `unwrap`, `expect`, `panic` and
//! indexing), a fixed memory budget (`size_of::<Estimator>()` is 10.5 KiB at default
//! capacities, 16.1 KiB with a 1024-sample capture) and a bounded cost per sample (see `docs/cost.md`). SI units everywhere
//! (m, N, s, Hz) unless a name says otherwise.
//!
//! Modules, in signal order: [`biquad`] (band-pass), [`kurtosis`] (automatic band choice),
//! [`capture`] (the band-passed signal's history), [`envelope`], [`impulse`] (pulse
//! detection and dual-impulse timing), [`template`] (the impact-aligned average of the
//! pulses and the entry in it), [`stats`] (robust aggregation), [`goertzel`] and [`fault_kind`]
//! (fault-kind decision), [`speed`] (the shaft speed from the envelope spectrum), [`table`] (the calibration
//! table, zero-copy), [`estimator`] (all of it, block by block); [`kinematics`] is shared by
//! every crate; [`testing`] is the synthetic test-signal kit every test uses.
//!
//! ```
//! use estimator_core::estimator::{Config, Estimator, Status};
//! use estimator_core::Table;
//!
//! // In firmware the table sits in flash: `include_bytes!("NU1007.tbl")`.
//! static TABLE: &[u8] = include_bytes!("../../tables/NU1007.tbl");
//! let table = Table::from_bytes(TABLE).unwrap();
//! assert!((table.geometry().frequencies(4.0).bpfo_hz - 27.711).abs() < 1e-3);
//!
//! // 20 kHz accelerometer, shaft at 4 Hz (tachometer), 1000 N radial load (load cell).
//! let mut est: Estimator = Estimator::new(Config::new(20_000.0, 4.0, 1000.0), table).unwrap();
//! let dma_half_buffer = [0.0f32; 512];
//! est.process(&dma_half_buffer); // call from the DMA half-transfer interrupt
//! est.set_speed_hz(4.1).unwrap(); // runtime updates
//! let e = est.estimate();
//! assert!(matches!(e.status, Status::Measuring | Status::InputProblem(_)));
//! assert_eq!(e.counters.samples, 512);
//! ```
#![no_std]
// The `optimize-size` feature (off by default; for toolchains that allow unstable features,
// as the firmware's build does): the estimator's cold paths (set-up, speed and load
// changes, the band's start, the rare input repairs) are optimised for size wherever the
// generic estimator is instantiated, as this crate's own code already is in the firmware.
#![cfg_attr(feature = "optimize-size", feature(optimize_attribute))]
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
pub mod capture;
pub mod envelope;
pub mod estimator;
pub mod fault_kind;
pub mod goertzel;
pub mod impulse;
pub mod kinematics;
pub mod kurtosis;
pub mod long_capture;
pub mod num;
pub mod speed;
pub mod stats;
pub mod table;
pub mod template;
pub mod testing;
pub use table::{FaultKind, LookupError, Table, TableError};
