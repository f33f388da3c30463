//! The measured scenarios, shared by the ARM image (`main.rs`) and its host twin
//! (`host/main.rs`), so that both make exactly the same calls in the same order and their
//! estimates can be compared bit for bit.
//!
//! Each scenario ([`Scenario`], [`crate::signal`]) runs in both modes ([`Mode`]). The signal
//! arrives as 16-bit ADC codes in 480-sample (10 ms) half buffers at 48 kHz, converted 32 at
//! a time, and the tachometer and load cell are read once a second. The order of the calls,
//! per half buffer: the reading published since the last half, if any ([`apply`]:
//! `set_speed_hz`, then `set_load_n`), then the half ([`feed`]); after the half, thread mode
//! reads the sensors when an update is due ([`update_due`], [`sensors`]), for the next half.
//! The estimate is taken after the last.

use core::fmt;
use estimator_core::estimator::{BandSelect, Config, ConfigError, Estimate, Estimator};
use estimator_core::{Table, TableError};

/// The estimator as the firmware ships it: the default capacities (512-sample capture,
/// 64 intervals per kind, 256-cell template).
pub type FirmwareEstimator = Estimator<'static>;

pub use crate::signal::{Scenario, FS_HZ, LEN};

/// Samples per DMA half buffer (10 ms at 48 kHz).
pub const HALF: usize = 480;
/// Half buffers per second: the tachometer and load-cell update period.
pub const HALVES_PER_UPDATE: u32 = 100;

impl Scenario {
    /// The calibration table, in flash.
    pub fn table_bytes(self) -> &'static [u8] {
        match self {
            Scenario::Nu1007 => include_bytes!("../../tables/NU1007.tbl"),
            Scenario::Ball6205 => include_bytes!("../../tables/6205.tbl"),
        }
    }

    /// Shaft speed, Hz.
    pub fn shaft_hz(self) -> f32 {
        match self {
            Scenario::Nu1007 => 4.0,
            Scenario::Ball6205 => 25.0,
        }
    }

    /// Radial load, N.
    pub fn load_n(self) -> f32 {
        1000.0
    }

    /// The fixed demodulation band, Hz. Its lower edge times the entry
    /// (`estimator::MIN_BAND_CYCLES`): 3 kHz completes 2.6 cycles over the NU1007's unloading
    /// time at 4 Hz and 1000 N, 1.6 over the 6205's (0.54 ms: 3 mm crossed at 1.47 m/s, less
    /// the 1.497 ms interval) at 25 Hz and 1000 N. The 6205's band is 4 kHz wide (envelope
    /// decimation 5); 3–6, 3–6.5 and 4–7 kHz size it too (they left 844 of its 851 pulses
    /// unpaired until the template's noise σ was read from its floor alone).
    pub fn fixed_band_hz(self) -> (f32, f32) {
        match self {
            Scenario::Nu1007 => (3000.0, 6000.0),
            Scenario::Ball6205 => (3000.0, 7000.0),
        }
    }
}

/// The two runs: a fixed demodulation band (steady state from the first sample) and
/// automatic band selection (1 s of kurtogram learning, then steady state).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Fixed band ([`Scenario::fixed_band_hz`]).
    Fixed,
    /// Band learnt from the signal.
    Auto,
}

impl Mode {
    /// Name in the report line.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Fixed => "fixed",
            Mode::Auto => "auto",
        }
    }

    /// The estimator's configuration in this mode for `scenario`.
    pub fn config(self, scenario: Scenario) -> Config {
        let mut cfg = Config::new(FS_HZ, scenario.shaft_hz(), scenario.load_n());
        if self == Mode::Fixed {
            let (low_hz, high_hz) = scenario.fixed_band_hz();
            cfg.band = BandSelect::Fixed { low_hz, high_hz };
        }
        cfg
    }
}

/// Parse `scenario`'s table (CRC and header checked).
pub fn table(scenario: Scenario) -> Result<Table<'static>, TableError> {
    Table::from_bytes(scenario.table_bytes())
}

/// ADC codes converted and passed to `process` at a time (a 128-byte buffer on the stack).
pub const CONVERT: usize = 32;

/// Convert a half buffer of ADC `codes` and feed it to `est`, [`CONVERT`] samples at a
/// time; `call(est, samples)` makes each `process` call (the ARM image counts its
/// instructions).
pub fn feed(
    est: &mut FirmwareEstimator,
    codes: &[i16; HALF],
    mut call: impl FnMut(&mut FirmwareEstimator, &[f32]),
) {
    let mut buf = [0.0f32; CONVERT];
    for chunk in codes.chunks_exact(CONVERT) {
        for (b, &c) in buf.iter_mut().zip(chunk) {
            *b = crate::signal::from_code(c);
        }
        call(est, &buf);
    }
}

const _: () = assert!(
    HALF.is_multiple_of(CONVERT),
    "a half buffer is whole conversions"
);

/// Whether thread mode reads and publishes sensor update number `published + 1` after
/// `done` of the run's `halves` half buffers: once every [`HALVES_PER_UPDATE`], not after the
/// last. The update is applied before the next half.
pub fn update_due(done: u32, published: u32, halves: u32) -> bool {
    done < halves && done / HALVES_PER_UPDATE > published
}

/// The tachometer and load-cell readings at update `k` (once a second): the rig's speed
/// and load in `scenario`, with a small deterministic wobble so that the updates do
/// something.
pub fn sensors(scenario: Scenario, k: u32) -> (f32, f32) {
    let wobble = (k % 3) as f32 - 1.0; // −1, 0, +1
    (
        scenario.shaft_hz() + 0.002 * wobble,
        scenario.load_n() + 5.0 * wobble,
    )
}

/// Apply a sensor reading: the speed, then the load.
pub fn apply(est: &mut FirmwareEstimator, speed_hz: f32, load_n: f32) -> Result<(), ConfigError> {
    est.set_speed_hz(speed_hz)?;
    est.set_load_n(load_n)
}

/// The estimate of a scenario's run as one line of bit patterns (`f32::to_bits` in hex),
/// which the ARM image and the host must print identically.
pub struct Bits<'e>(pub Scenario, pub Mode, pub &'e Estimate);

impl fmt::Display for Bits<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = self.2;
        let opt = |f: &mut fmt::Formatter<'_>, name: &str, x: Option<f32>| match x {
            Some(v) => write!(f, " {name}={:08x}", v.to_bits()),
            None => write!(f, " {name}=-"),
        };
        write!(
            f,
            "estimate {} {}: status={}",
            self.0.name(),
            self.1.name(),
            e.status.as_str()
        )?;
        match e.kind {
            Some(k) => write!(f, " kind={k:?}")?,
            None => f.write_str(" kind=-")?,
        }
        opt(f, "interval_s", e.interval_s)?;
        opt(f, "spread_s", e.interval_spread_s)?;
        opt(f, "size_m", e.size_m)?;
        opt(f, "low_m", e.size_low_m)?;
        opt(f, "high_m", e.size_high_m)?;
        opt(f, "shaft_hz", Some(e.shaft_hz))?;
        write!(
            f,
            " used={} pulses={} unpaired={} samples={}",
            e.pulses_used, e.counters.pulses, e.counters.unpaired_pulses, e.counters.samples
        )
    }
}
