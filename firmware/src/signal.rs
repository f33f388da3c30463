//! The synthetic recording: `scripts/callgrind.sh`'s (and `docs/cost.md`'s) signal. An
//! outer-race fault on the paper's NU1007 at 4 Hz shaft speed, sampled at 48 kHz: a dual
//! impulse every 1/BPFO = 36.1 ms (entry 0.8 of the exit impact, 0.9 ms apart), each a
//! 3 kHz ring with τ = 0.2 ms, plus Gaussian noise σ = 0.03 (seed 42).
//!
//! It reaches the estimator as a 16-bit ADC would deliver it: [`to_code`] quantises a sample
//! to an `i16` code over ±[`FULL_SCALE`], [`from_code`] is the firmware's conversion back.
//! `build.rs` renders [`LEN`] codes into flash for the ARM image; the host twin generates
//! them directly. Both use this file, so both have the same samples.

use estimator_core::testing::{DualImpulseTrain, Noise};

/// Sample rate, Hz.
pub const FS_HZ: f32 = 48_000.0;
/// Seconds of signal per run.
pub const SECONDS: usize = 10;
/// Samples per run.
pub const LEN: usize = SECONDS * 48_000;

/// The ADC's full scale, in signal units: codes ±32767 are ±`FULL_SCALE`.
pub const FULL_SCALE: f32 = 4.0;

/// The ADC's code for `x` (rounded, saturated at full scale).
pub fn to_code(x: f32) -> i16 {
    libm::roundf(x / FULL_SCALE * 32767.0).clamp(-32767.0, 32767.0) as i16
}

/// The sample a code stands for (what firmware multiplies its ADC codes by).
pub fn from_code(c: i16) -> f32 {
    f32::from(c) * (FULL_SCALE / 32767.0)
}

/// The signal's generator.
pub fn train() -> DualImpulseTrain {
    DualImpulseTrain {
        ring_hz: 3000.0,
        noise: Noise::Gauss(0.03),
        seed: 42,
        ..DualImpulseTrain::new(f64::from(FS_HZ), 1.0 / 27.711, 0.9e-3)
    }
}
