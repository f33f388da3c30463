//! Deterministic synthetic test signals shared by the throughput benchmark
//! (`benches/process.rs`) and the instruction-count driver (`examples/callgrind_driver.rs`),
//! the firmware's two scenarios (`firmware/src/signal.rs`).
//!
//! An outer-race fault on the paper's NU1007 at 4 Hz shaft speed: a dual impulse (entry and
//! exit, 0.9 ms apart, exit 1.25× stronger) at BPFO ≈ 27.71 Hz, each impulse a 3 kHz
//! ringing with τ = 0.2 ms, plus white noise of σ = 0.03 (the test kit's
//! [`DualImpulseTrain`] with [`Noise::Gauss`]: a fixed LCG, sum of 4 uniforms).

#![allow(dead_code)]

use estimator_core::testing::{DualImpulseTrain, Noise};

/// Sample rate, Hz.
pub const FS: f32 = 48_000.0;
/// Shaft speed, Hz.
pub const SHAFT_HZ: f32 = 4.0;
/// Radial load, N.
pub const LOAD_N: f32 = 1000.0;
/// BPFO of the NU1007 at 4 Hz (16 rollers, d/D = 6.5/48.5).
pub const BPFO_HZ: f64 = 27.711;
/// Entry → exit impulse separation, s.
pub const INTERVAL_S: f64 = 0.9e-3;
/// Ringing frequency of the impulses, Hz.
pub const RING_HZ: f64 = 3000.0;
/// The fixed band used by the steady-state (no band learning) measurements, Hz.
pub const FIXED_BAND_HZ: (f32, f32) = (3000.0, 6000.0);

/// The calibration table the estimator is measured with.
pub static TABLE: &[u8] = include_bytes!("../../../tables/NU1007.tbl");

/// The synthetic recording's dual-impulse train at [`FS`]: the kit's default timing (entry
/// 0.8 of the exit impact, first entry at 0.37 ms) with a [`RING_HZ`] ring, τ = 0.2 ms, and
/// Gaussian-like noise of σ = 0.03 from seed 42.
pub fn train() -> DualImpulseTrain {
    DualImpulseTrain {
        ring_hz: RING_HZ,
        noise: Noise::Gauss(0.03),
        seed: 42,
        ..DualImpulseTrain::new(f64::from(FS), 1.0 / BPFO_HZ, INTERVAL_S)
    }
}

/// `n` samples of the synthetic recording at [`FS`].
pub fn signal(n: usize) -> Vec<f32> {
    train().samples().take(n).collect()
}

/// The shaft speed of the slow recording, Hz: at 48 kHz the default 512-sample capture
/// cannot hold the NU1007 table's longest interval here (1.5 mm, about 19 ms), so the
/// estimator captures in cells (a long capture, `estimator_core::long_capture`).
pub const SLOW_SHAFT_HZ: f32 = 1.0;

/// `n` samples of the same fault at [`SLOW_SHAFT_HZ`]: BPFO and the interval scaled with the
/// speed (a quarter of the rate, four times the interval).
pub fn slow_signal(n: usize) -> Vec<f32> {
    let scale = f64::from(SHAFT_HZ / SLOW_SHAFT_HZ);
    DualImpulseTrain {
        ring_hz: RING_HZ,
        noise: Noise::Gauss(0.03),
        seed: 42,
        ..DualImpulseTrain::new(f64::from(FS), scale / BPFO_HZ, scale * INTERVAL_S)
    }
    .samples()
    .take(n)
    .collect()
}

/// The ball-bearing scenario (the firmware's `6205`): a 3 mm outer-race fault on the CWRU
/// rig's 6205 (`tables/6205.toml`) at 25 Hz and 1000 N, at [`FS`]: dual impulses at BPFO
/// 89.620 Hz (9 balls, d/D = 7.94/39.04), the entry [`BALL_INTERVAL_S`] before the exit (the
/// table's interval of a 3.000 mm fault there), a 2.9 kHz ring (the table's seat mode),
/// τ = 0.2 ms, σ = 0.03 noise from seed 42.
pub const BALL_SHAFT_HZ: f32 = 25.0;
/// Radial load of the ball-bearing scenario, N.
pub const BALL_LOAD_N: f32 = 1000.0;
/// BPFO of the 6205 at [`BALL_SHAFT_HZ`], Hz.
pub const BALL_BPFO_HZ: f64 = 89.620;
/// Entry → exit impulse separation of the ball-bearing scenario, s.
pub const BALL_INTERVAL_S: f64 = 1.497e-3;
/// Ringing frequency of its impulses, Hz.
pub const BALL_RING_HZ: f64 = 2900.0;
/// Its fixed band, Hz: 4 kHz wide (envelope decimation 5, `firmware/src/scenario.rs`).
pub const BALL_FIXED_BAND_HZ: (f32, f32) = (3000.0, 7000.0);

/// The ball-bearing scenario's calibration table.
pub static BALL_TABLE: &[u8] = include_bytes!("../../../tables/6205.tbl");

/// `n` samples of the ball-bearing scenario at [`FS`].
pub fn ball_signal(n: usize) -> Vec<f32> {
    DualImpulseTrain {
        ring_hz: BALL_RING_HZ,
        noise: Noise::Gauss(0.03),
        seed: 42,
        ..DualImpulseTrain::new(f64::from(FS), 1.0 / BALL_BPFO_HZ, BALL_INTERVAL_S)
    }
    .samples()
    .take(n)
    .collect()
}
