//! The synthetic recordings, one per measured [`Scenario`]: `scripts/callgrind.sh`'s (and
//! `docs/cost.md`'s) signals, sampled at 48 kHz, each a dual impulse every 1/BPFO (entry 0.8
//! of the exit impact), each impulse a ring with τ = 0.2 ms, plus Gaussian noise σ = 0.03
//! (seed 42):
//!
//! * [`Scenario::Nu1007`]: an outer-race fault on the paper's NU1007 (cylindrical rollers) at
//!   4 Hz shaft speed: impulses 36.1 ms apart (BPFO 27.711 Hz), the entry 0.9 ms before the
//!   exit, a 3 kHz ring.
//! * [`Scenario::Ball6205`]: a 3 mm outer-race fault on the 6205 ball bearing (the CWRU
//!   rig's, `tables/6205.toml`) at 25 Hz shaft speed and 1000 N: impulses 11.2 ms apart
//!   (BPFO 89.620 Hz, 3.24 times the NU1007's pulse rate), the entry 1.497 ms before the exit
//!   (the table's interval of a 3.000 mm fault there), a 2.9 kHz ring (the table's seat
//!   mode).
//!
//! It reaches the estimator as a 16-bit ADC would deliver it: [`to_code`] quantises a sample
//! to an `i16` code over ±[`FULL_SCALE`], [`from_code`] is the firmware's conversion back.
//! `build.rs` renders [`LEN`] codes of each into flash for the ARM image; the host twin
//! generates them directly. Both use this file, so both have the same samples.

use estimator_core::testing::{DualImpulseTrain, Noise};

/// Sample rate, Hz.
pub const FS_HZ: f32 = 48_000.0;
/// Seconds of signal per run.
pub const SECONDS: usize = 10;
/// Samples per run.
pub const LEN: usize = SECONDS * 48_000;

/// The ADC's full scale, in signal units: codes ±32767 are ±`FULL_SCALE`.
pub const FULL_SCALE: f32 = 4.0;

/// A measured scenario: a bearing, its fault and its operating point (`scenario.rs` has the
/// table, the speed, the load and the fixed band of each).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// NU1007 roller bearing, outer race, 4 Hz, 1000 N.
    Nu1007,
    /// 6205 ball bearing, outer race, 25 Hz, 1000 N.
    Ball6205,
}

impl Scenario {
    /// Every scenario, in the order the image runs them.
    pub const ALL: [Scenario; 2] = [Scenario::Nu1007, Scenario::Ball6205];

    /// Name in the report lines (the table's name).
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Nu1007 => "NU1007",
            Scenario::Ball6205 => "6205",
        }
    }
}

/// The ADC's code for `x` (rounded, saturated at full scale).
pub fn to_code(x: f32) -> i16 {
    libm::roundf(x / FULL_SCALE * 32767.0).clamp(-32767.0, 32767.0) as i16
}

/// The sample a code stands for (what firmware multiplies its ADC codes by).
pub fn from_code(c: i16) -> f32 {
    f32::from(c) * (FULL_SCALE / 32767.0)
}

/// The signal's generator in `scenario`.
pub fn train(scenario: Scenario) -> DualImpulseTrain {
    // (BPFO, Hz; dual-impulse interval, s; ring, Hz)
    let (bpfo_hz, interval_s, ring_hz) = match scenario {
        Scenario::Nu1007 => (27.711, 0.9e-3, 3000.0),
        Scenario::Ball6205 => (89.620, 1.497e-3, 2900.0),
    };
    DualImpulseTrain {
        ring_hz,
        noise: Noise::Gauss(0.03),
        seed: 42,
        ..DualImpulseTrain::new(f64::from(FS_HZ), 1.0 / bpfo_hz, interval_s)
    }
}
