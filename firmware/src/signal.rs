//! The synthetic recording: `scripts/callgrind.sh`'s (and `docs/cost.md`'s) signal. An
//! outer-race fault on the paper's NU1007 at 4 Hz shaft speed, sampled at 48 kHz: a dual
//! impulse every 1/BPFO = 36.1 ms (entry 0.8 of the exit impact, 0.9 ms apart), each a
//! 3 kHz ring with τ = 0.2 ms, plus Gaussian noise σ = 0.03 (seed 42).
//!
//! `build.rs` renders [`LEN`] samples of it into flash for the ARM image; the host twin
//! generates them directly. Both use this file, so both have the same samples.

use estimator_core::testing::{DualImpulseTrain, Noise};

/// Sample rate, Hz.
pub const FS_HZ: f32 = 48_000.0;
/// Seconds of signal per run.
pub const SECONDS: usize = 10;
/// Samples per run.
pub const LEN: usize = SECONDS * 48_000;

/// The signal's generator.
pub fn train() -> DualImpulseTrain {
    DualImpulseTrain {
        ring_hz: 3000.0,
        noise: Noise::Gauss(0.03),
        seed: 42,
        ..DualImpulseTrain::new(f64::from(FS_HZ), 1.0 / 27.711, 0.9e-3)
    }
}
