//! Deterministic synthetic test signal shared by the throughput benchmark
//! (`benches/process.rs`) and the instruction-count driver (`examples/callgrind_driver.rs`).
//!
//! An outer-race fault on the paper's NU1007 at 4 Hz shaft speed: a dual impulse (entry and
//! exit, 0.9 ms apart, exit 1.25× stronger) at BPFO ≈ 27.71 Hz, each impulse a 3 kHz
//! ringing with τ = 0.2 ms, plus white noise of σ = 0.03 (a fixed LCG, sum of 4 uniforms).

#![allow(dead_code)]

use core::f64::consts::PI;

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
pub const FIXED_BAND_HZ: (f32, f32) = (2000.0, 5000.0);

/// The calibration table the estimator is measured with.
pub static TABLE: &[u8] = include_bytes!("../../../tables/NU1007.tbl");

fn ring(t: f64, t0: f64) -> f64 {
    if t < t0 {
        0.0
    } else {
        let d = t - t0;
        libm::exp(-d / 0.2e-3) * libm::sin(2.0 * PI * RING_HZ * d)
    }
}

/// `n` samples of the synthetic recording at [`FS`].
pub fn signal(n: usize) -> Vec<f32> {
    let fs = f64::from(FS);
    let period = 1.0 / BPFO_HZ;
    let mut seed = 42u32;
    let mut uniform = move || {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        f64::from(seed >> 8) / f64::from(1u32 << 24) - 0.5
    };
    (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            let k = libm::floor(t / period);
            let mut x = 0.0;
            for j in [k - 1.0, k] {
                if j >= 0.0 {
                    // Fractional start so pulses do not sit on the sample grid.
                    let t0 = j * period + 0.37e-3;
                    x += 0.8 * ring(t, t0) + ring(t, t0 + INTERVAL_S);
                }
            }
            let g = (uniform() + uniform() + uniform() + uniform()) * 1.732;
            (x + 0.03 * g) as f32
        })
        .collect()
}
