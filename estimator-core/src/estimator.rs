//! The streaming spall-size estimator: samples in, [`Estimate`] out.
//!
//! Per sample (after band selection), a chunk of [`CHUNK`] samples at a time: input checks
//! and counters, 4-section Butterworth band-pass, into a ring of the band-passed signal
//! ([`crate::capture::SignalRing`]). Every `D`-th sample ([`ENVELOPE_OVERSAMPLING`]): one
//! value of the 63-tap Hilbert envelope for (a) the adaptive-threshold pulse trigger and
//! (b) the box-car decimated envelope spectrum (Goertzel) of the fault-kind decision (and,
//! with [`Config::speed_span`], once, the speed search of [`crate::speed`]). Per captured
//! pulse: the full-rate envelope of the capture (up to `PULSE` samples, anchored on the
//! impact and reaching [`Estimator::max_interval_s`] + [`CAPTURE_MARGIN_S`] before it), the
//! impact-aligned template and the entry it shows ([`crate::template`]), this pulse's
//! dual-impulse timing (§6 of MODEL.md) and the robust interval history. Per
//! [`Estimator::estimate`] call: median/MAD and the table inversion (§7). Cost and RAM:
//! `docs/cost.md`; `size_of` 10.2 KiB at default capacities, 15.9 KiB with `PULSE` 1024.
//!
//! * **Band** ([`BandSelect::Auto`]): for the first `learning_s` a 5-band kurtogram
//!   ([`crate::kurtosis::BandBank`]) over `[1 kHz, 0.45·fs]` picks the band; nothing else
//!   runs then (cost ≈ 400 instructions/sample during learning only). A window that ends
//!   without a usable band (a silent start) is learnt again.
//! * **Intervals** are stored speed-normalised (`T·f_shaft`, constant in speed by MODEL.md
//!   §7.2) so the history survives [`Estimator::set_speed_hz`]; they are converted back at
//!   the current speed.
//! * **Outer faults** use every pulse. **Inner faults** use, per shaft revolution, only the
//!   strongest pulse (largest envelope peak): the fault passes the load zone once per
//!   revolution and the table is tabulated there (`FaultKind::Inner` doc). Revolutions are
//!   counted from the shaft phase at capture completion (a constant latency, so the grouping
//!   is only shifted).
//! * **Spread**: `interval_spread_s = 1.4826·MAD` of the kept intervals (per-pulse σ). A
//!   fault crossed at constant speed gives nearly the same interval every pass (speed and
//!   load-zone variation of a few per cent, plus the envelope's timing jitter), so a
//!   spread above [`Config::max_interval_cv`] (15 %) of the median means the pairs are not
//!   all dual impulses: [`Status::Inconsistent`], no size (real rigs: CWRU 48 kHz outer
//!   faults pair ringing peaks at 8–58 samples, 1.4826·MAD ≈ 22–90 % of the median).
//! * **Bounds** `size_low_m`/`size_high_m`: the extreme sizes over the corners of
//!   `median ± u` (`u` = 95 % interval of the median + [`Config::timing_tolerance_s`]),
//!   `load ± load_tolerance` (or over [`Config::load_range_n`] and the table's load nodes
//!   inside it) and `speed ± speed_tolerance`: an honest range for a reading whose inputs
//!   are uncertain, not only the scatter of the pulses.
//! * **Step 4** of the paper is available for comparison: [`Estimator::step4_size_m`].
//! * **Pair admission**: the template must show an entry before the impact (else
//!   [`Status::Unpaired`], or [`Status::Ambiguous`] for two candidates); this pulse's entry,
//!   near the template's, must stand above the noise floor (`level + 3·spread`) and the
//!   envelope must dip between it and the impact
//!   ([`crate::impulse::TimingConfig::max_valley`]); otherwise the capture is counted as
//!   unpaired. Why: `docs/design.md`, "Dual-impulse timing on real rigs".
//! * **Limit** (model recordings, `tests/tests/estimator_e2e.rs`): to 0 dB in-band SNR
//!   (mean-square power in the demodulation band) the size error stays within a few per cent;
//!   at −6 dB some cases stay `Measuring` but some report wrong sizes (±10–30 %, bounds
//!   missing the true size), mostly inner faults.

use crate::biquad::{butterworth_bandpass4, Cascade, DesignError};
use crate::capture::SignalRing;
use crate::envelope::HilbertTaps;
use crate::fault::{Evidence, FaultAnalyzer, FaultError, Verdict, DEFAULT_SNR_THRESHOLD_DB};
use crate::impulse::{min_over, refine, rise, DetectorConfig, Locate, TimingConfig, Trigger};
use crate::kinematics::Frequencies;
use crate::kurtosis::{BandBank, Selection};
use crate::speed::{FaultRatios, SpeedConfig, SpeedFix, SpeedSearch, SpeedSource};
use crate::stats::{History, MAD_TO_SIGMA};
use crate::table::{Clamp, FaultKind, LookupError, Table};
use crate::template::{entry_near, Entry, EntrySearch, ImpactTemplate};
use core::fmt;

/// Default pulse capture length, samples: at 20 kHz it holds intervals up to 19 ms (the
/// NU1007 table's largest size at its lowest speed), at 48 kHz up to 7.96 ms (see
/// [`Estimator::max_interval_s`] and [`Status::CaptureTooShort`]).
pub const DEFAULT_PULSE: usize = 512;
/// Default cells of the impact-aligned template ([`crate::template`]): a capture of up to
/// 256 samples before its impact is averaged sample by sample, a longer one in cells of
/// `⌈samples/256⌉` (1 KiB of RAM whatever `PULSE` is).
pub const DEFAULT_TEMPLATE: usize = 256;
/// Default interval history length.
pub const DEFAULT_HIST: usize = 64;
/// Hilbert FIR length.
pub const HILBERT_TAPS: usize = 63;
/// Samples filtered at a time (a stack buffer of this many `f32` in [`Estimator::process`];
/// fewer for a capture shorter than `CHUNK + HILBERT_TAPS − 2`, see [`crate::capture`]).
pub const CHUNK: usize = 32;
/// The envelope used for pulse detection and the envelope spectrum is evaluated every `D`
/// samples, `D = ⌊fs / (ENVELOPE_OVERSAMPLING · bandwidth)⌋` clamped to
/// `1..=`[`Config::max_decimation`]: the envelope of a band `B` wide varies on a time
/// scale of `1/B`, so sampling it at `2.5·B` still sees every pulse well above the trigger
/// threshold (on model recordings the pulse counts and sizes are the same as at the full
/// rate: `tests/tests/estimator_e2e.rs`, and `decimated_detection_matches_full_rate` in the
/// unit tests). Dual-impulse timing always uses the full-rate envelope of each captured
/// pulse.
pub const ENVELOPE_OVERSAMPLING: f32 = 2.5;
/// Margin of a pulse capture beyond [`Estimator::max_interval_s`] on either side of the
/// trigger, s: room for the rise to the envelope peak and the decay after it.
pub const CAPTURE_MARGIN_S: f32 = 1e-3;
/// Default [`Config::max_decimation`]: largest envelope decimation for detection.
pub const MAX_DECIMATION: u32 = 8;
/// Once the template holds `2·min_pulses` captures its entry is searched again every this
/// many captures only (`docs/cost.md`).
pub const ENTRY_EVERY: u32 = 4;
/// A capture is anchored on a later envelope maximum instead of the largest one when it is at
/// least this fraction of the largest and the envelope dips between them to half of it: the
/// impact (regaining contact at the exit edge) is the later event, and under heavy load the
/// entry can be the larger one.
pub const LATER_EVENT: f32 = 0.8;
/// Extra evidence a refined speed needs per span it moves away from the nominal speed, dB
/// (on top of the search's own threshold): at the edge of the span 4 dB more.
pub const FAR_FIX_DB: f32 = 4.0;
/// The pulse trigger ignores envelope values below this fraction of the running mean of the
/// accepted impacts' peaks: on a quiet channel events far weaker than the fault's impacts
/// would otherwise trigger captures that keep the trigger busy when the next fault pulse
/// comes (model recordings without noise: 150 of 227 captures were such events).
pub const IMPACT_FLOOR: f32 = 0.1;
/// Bands of the automatic band selection.
pub const BANK_BANDS: usize = 5;
/// Lowest frequency of the automatic band selection, Hz.
pub const BANK_LOW_HZ: f32 = 1000.0;
/// Default systematic timing uncertainty of the envelope-peak interval, s: the largest
/// |envelope-peak interval − event interval| seen on model recordings (`tests/tests/
/// estimator_e2e.rs`: −25…+24 µs, largest for intervals below 1 ms where the two ringing
/// responses overlap; MODEL.md §6 quotes ≤ 40 µs for the reference model).
pub const DEFAULT_TIMING_TOLERANCE_S: f32 = 30e-6;
/// Fraction of the samples that may be non-finite or clipped before the input is flagged.
pub const INPUT_PROBLEM_FRACTION: f32 = 0.01;
/// Default [`Config::max_interval_cv`]: largest per-pulse spread of the kept intervals
/// relative to their median for which a size is reported.
pub const DEFAULT_MAX_INTERVAL_CV: f32 = 0.15;
/// Recommended [`Config::silent_s`], s: half a second without a single change of the sample
/// value. A live accelerometer channel always carries some noise (even a 24-bit ADC's last
/// bits toggle); an unconnected, powered-down or stuck channel repeats one value.
pub const DEFAULT_SILENT_S: f32 = 0.5;

/// Which fault kind to measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultSelect {
    /// Decide from the envelope spectrum.
    Auto,
    /// Outer ring (stationary).
    Outer,
    /// Inner ring (rotating).
    Inner,
}

/// Which frequency band to demodulate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BandSelect {
    /// Largest envelope kurtosis over the learning window.
    Auto,
    /// A fixed band, Hz.
    Fixed {
        /// Lower edge, Hz.
        low_hz: f32,
        /// Upper edge, Hz.
        high_hz: f32,
    },
}

/// Estimator settings. Build with [`Config::new`] and adjust fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Sample rate, Hz.
    pub fs_hz: f32,
    /// Shaft speed, Hz (rev/s).
    pub shaft_hz: f32,
    /// Radial load, N (with [`Config::load_range_n`]: the load the size is given at).
    pub load_n: f32,
    /// The radial load is only known to lie in `(low, high)`, N: the size bounds cover the
    /// whole range (instead of `load_n ± load_tolerance`), and [`Estimate::size_range_m`]
    /// gives the size at both ends (default `None`: the load is `load_n`).
    pub load_range_n: Option<(f32, f32)>,
    /// The shaft speed is nominal, known only to `± speed_span` (a fraction): the estimator
    /// refines it from the envelope spectrum ([`crate::speed`]) once, after the band is
    /// chosen, and then uses the refined speed (default `None`: the speed is measured, e.g.
    /// by a tachometer, and used as given).
    pub speed_span: Option<f32>,
    /// Fault kind selection (default `Auto`).
    pub fault: FaultSelect,
    /// Band selection (default `Auto`).
    pub band: BandSelect,
    /// Band-selection learning window, s (default 1 s).
    pub learning_s: f32,
    /// Intervals needed before a size is reported (default 8).
    pub min_pulses: usize,
    /// |sample| at or above this counts as clipped (default `None`).
    pub clip_level: Option<f32>,
    /// Fault-kind decision threshold, dB (default 6).
    pub snr_threshold_db: f32,
    /// Pulse trigger at `level + k·spread` (default 8).
    pub threshold_k: f32,
    /// Minimum separation of the two impulses, s (default 0.15 ms).
    pub min_gap_s: f32,
    /// Intervals farther than `outlier_k·MAD` from the median are rejected (default 3).
    pub outlier_k: f32,
    /// Which feature of each impulse is timed (default [`Locate::Peak`]).
    pub locate: Locate,
    /// Relative uncertainty of the supplied load, for the size bounds (default 0.05).
    pub load_tolerance: f32,
    /// Relative uncertainty of the supplied speed, for the size bounds (default 0.005).
    pub speed_tolerance: f32,
    /// Systematic uncertainty of the interval extraction, s, for the size bounds
    /// (default [`DEFAULT_TIMING_TOLERANCE_S`]).
    pub timing_tolerance_s: f32,
    /// Report [`InputProblem::Silent`] once the last `silent_s` seconds of finite samples
    /// were all bit-identical (default `None`: off, a flat stream stays `Measuring`;
    /// [`DEFAULT_SILENT_S`] is the recommended value, which the firmware harness uses).
    pub silent_s: Option<f32>,
    /// Largest `interval_spread_s / interval_s` (per-pulse coefficient of variation of the
    /// kept intervals) for which a size is reported; above it the status is
    /// [`Status::Inconsistent`] (default [`DEFAULT_MAX_INTERVAL_CV`]).
    pub max_interval_cv: f32,
    /// Largest envelope decimation for pulse detection and the envelope spectrum (default
    /// [`MAX_DECIMATION`]; `1` evaluates the envelope at every sample, which only costs
    /// more). See [`ENVELOPE_OVERSAMPLING`].
    pub max_decimation: u32,
}

impl Config {
    /// Defaults for sample rate `fs_hz`, shaft speed `shaft_hz` and radial load `load_n`.
    pub const fn new(fs_hz: f32, shaft_hz: f32, load_n: f32) -> Self {
        Self {
            fs_hz,
            shaft_hz,
            load_n,
            load_range_n: None,
            speed_span: None,
            fault: FaultSelect::Auto,
            band: BandSelect::Auto,
            learning_s: 1.0,
            min_pulses: 8,
            clip_level: None,
            snr_threshold_db: DEFAULT_SNR_THRESHOLD_DB,
            threshold_k: 8.0,
            min_gap_s: 0.15e-3,
            outlier_k: 3.0,
            locate: Locate::Peak,
            load_tolerance: 0.05,
            speed_tolerance: 0.005,
            timing_tolerance_s: DEFAULT_TIMING_TOLERANCE_S,
            silent_s: Some(DEFAULT_SILENT_S),
            max_interval_cv: DEFAULT_MAX_INTERVAL_CV,
            max_decimation: MAX_DECIMATION,
        }
    }
}

/// Why an estimator could not be built (or a setter refused).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConfigError {
    /// The sample rate is not finite and positive.
    BadSampleRate,
    /// The sample rate is too low for the band or the bearing's fault harmonics.
    SampleRateTooLow,
    /// The shaft speed is not finite and positive.
    BadSpeed,
    /// The load is not finite and non-negative.
    BadLoad,
    /// A fixed band could not be designed.
    BadBand(DesignError),
    /// A tuning parameter (learning window, thresholds, gaps, `min_pulses`) is invalid.
    BadParameter,
    /// The capacity `PULSE` is below 64, `HIST` below 4 or `TEMPLATE` below 16.
    BadCapacity,
    /// The table has no values for the selected fault kind.
    KindNotInTable(FaultKind),
    /// The table was built for another bearing (name or definition hash differ).
    WrongBearing,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadSampleRate => f.write_str("sample rate must be finite and positive"),
            Self::SampleRateTooLow => {
                f.write_str("sample rate too low for the band or the bearing's fault frequencies")
            }
            Self::BadSpeed => f.write_str("shaft speed must be finite and positive"),
            Self::BadLoad => f.write_str("load must be finite and non-negative"),
            Self::BadBand(e) => write!(f, "band: {e}"),
            Self::BadParameter => f.write_str("a tuning parameter is not finite and positive"),
            Self::BadCapacity => f.write_str("pulse capacity must be >= 64 and history >= 4"),
            Self::KindNotInTable(k) => write!(f, "table has no {k}-ring values"),
            Self::WrongBearing => f.write_str("table is for another bearing"),
        }
    }
}

impl From<FaultError> for ConfigError {
    fn from(e: FaultError) -> Self {
        match e {
            FaultError::BadFrequency => Self::BadSpeed,
            FaultError::SampleRateTooLow | FaultError::Bin(_) => Self::SampleRateTooLow,
        }
    }
}

/// What is wrong with the input signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputProblem {
    /// More than 1 % of the samples were NaN or infinite.
    NonFinite,
    /// More than 1 % of the samples were at or above the clip level.
    Clipping,
    /// The last [`Config::silent_s`] seconds of finite samples all had the same value: the
    /// sensor is disconnected, unpowered or stuck (checked after `NonFinite` and `Clipping`:
    /// a channel stuck at the rail is `Clipping`).
    Silent,
}

/// State of the estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Status {
    /// Still learning the band, or not enough pulses / spectrum yet.
    Measuring,
    /// A size inside the table.
    Ok,
    /// The envelope spectrum shows neither fault kind above the threshold.
    NoFaultFound,
    /// The interval is shorter than that of the smallest measurable size (`size_m` is that
    /// limit, an upper bound), or the table says the element does not unload.
    BelowDetectionLimit,
    /// Load or speed outside the table, or the interval longer than the largest size's.
    OutsideTable,
    /// The input is unusable.
    InputProblem(InputProblem),
    /// Enough intervals were kept, but they scatter too much to stand for one fault: their
    /// per-pulse spread exceeds [`Config::max_interval_cv`] of their median. The pairs mix
    /// the dual impulse with ringing or resonance peaks (or the dual impulse is not
    /// resolved and only ringing is paired), so the median is no size. `interval_s` and
    /// `interval_spread_s` are given, `size_m` is not.
    Inconsistent,
    /// The pulse capture cannot hold the dual-impulse interval of the table's largest size
    /// at this load and speed ([`Estimator::max_interval_s`] is shorter than 1.05× that
    /// interval): a fault that large would have its entry outside the capture, and another
    /// event would pass for it, giving a size far too small (−75 % seen on model recordings
    /// at 48 kHz and 1.5 Hz with a 256-sample capture; −68 % with the impact-aligned
    /// template in a 512-sample one). So no size is reported, as soon as the kind is known.
    /// Use a longer capture (`PULSE ≥ fs·T + 2 ms·fs`: the capture reaches `T` + 1 ms before
    /// its impact and 1 ms after it) or a lower sample rate.
    CaptureTooShort,
    /// Pulses are captured but (almost) none holds an admissible dual impulse: at least
    /// `4·min_pulses` captures, more than 3/4 of them unpaired, and fewer than `min_pulses`
    /// intervals kept. The fault pulses are there but their two impulses are not resolved
    /// (merged at this sampling rate / band, or the entry event is below the noise): the
    /// size cannot be measured from this signal, and waiting will not change that.
    Unpaired,
    /// The impact-aligned average of the pulses ([`crate::template`]) shows two candidate
    /// entry events of similar prominence at different distances before the impact: the
    /// evidence does not say which one is the entry, so no size is reported.
    /// `interval_s` is not given either.
    Ambiguous,
}

impl InputProblem {
    /// Stable snake_case name (`non_finite`, `clipping`, `silent`), as reports print it.
    pub const fn as_str(self) -> &'static str {
        match self {
            InputProblem::NonFinite => "non_finite",
            InputProblem::Clipping => "clipping",
            InputProblem::Silent => "silent",
        }
    }
}

impl Status {
    /// Stable snake_case name, as reports print it: `measuring`, `ok`, `no_fault_found`,
    /// `below_detection_limit`, `outside_table`, `input_problem`, `inconsistent`,
    /// `capture_too_short`, `unpaired`, `ambiguous`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Status::Measuring => "measuring",
            Status::Ok => "ok",
            Status::NoFaultFound => "no_fault_found",
            Status::BelowDetectionLimit => "below_detection_limit",
            Status::OutsideTable => "outside_table",
            Status::InputProblem(_) => "input_problem",
            Status::Inconsistent => "inconsistent",
            Status::CaptureTooShort => "capture_too_short",
            Status::Unpaired => "unpaired",
            Status::Ambiguous => "ambiguous",
        }
    }
}

/// Sample counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Samples received.
    pub samples: u64,
    /// Non-finite samples (skipped).
    pub nonfinite_samples: u64,
    /// Samples at or above the clip level (still processed).
    pub clipped_samples: u64,
    /// Finite samples exactly equal to the previous finite sample (a silent or stuck input
    /// makes this ≈ `samples`).
    pub flat_samples: u64,
    /// Pulses captured.
    pub pulses: u32,
    /// Captures without an admissible second impulse.
    pub unpaired_pulses: u32,
    /// Length of the current run of flat samples (finite samples equal to the previous
    /// finite sample); `0` after any change.
    pub flat_run: u64,
}

impl Counters {
    /// All zero (what [`Default`] gives, as a `const`).
    pub const ZERO: Self = Self {
        samples: 0,
        nonfinite_samples: 0,
        clipped_samples: 0,
        flat_samples: 0,
        pulses: 0,
        unpaired_pulses: 0,
        flat_run: 0,
    };
}

/// The estimator's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The fault kind measured (selected, or decided from the spectrum).
    pub kind: Option<FaultKind>,
    /// Median dual-impulse interval at the current speed, s.
    pub interval_s: Option<f32>,
    /// `1.4826·MAD` of the intervals, s.
    pub interval_spread_s: Option<f32>,
    /// Fault size, m.
    pub size_m: Option<f32>,
    /// Lower size bound, m: see [`Estimator::estimate`] (interval, load and speed
    /// uncertainties combined).
    pub size_low_m: Option<f32>,
    /// Upper size bound, m.
    pub size_high_m: Option<f32>,
    /// Intervals kept after outlier rejection.
    pub pulses_used: usize,
    /// State.
    pub status: Status,
    /// Envelope-spectrum SNRs.
    pub evidence: Evidence,
    /// Demodulation band `(low, high)`, Hz, once chosen.
    pub band_hz: Option<(f32, f32)>,
    /// Counters.
    pub counters: Counters,
    /// Why the table could not invert the interval (e.g. which axis is out of range), when
    /// the status is `OutsideTable` or `BelowDetectionLimit` because of a lookup error.
    pub lookup_error: Option<LookupError>,
    /// Shaft speed in use, Hz (the given one, or the one refined from the signal).
    pub shaft_hz: f32,
    /// How the speed was refined ([`Config::speed_span`]), once the search is complete.
    pub speed_fix: Option<SpeedFix>,
    /// With [`Config::load_range_n`]: the size at the low and at the high end of the load
    /// range (clamped to the table's load axis), m.
    pub size_range_m: Option<(f32, f32)>,
}

/// Size by the paper's Step 4: `L = L0 + v(n)·(T_meas − T_sim(L0, Q, n))`, with `T_sim` from
/// the table's forward lookup and `v(n)` the raceway surface speed.
pub fn step4_size_m(
    table: &Table<'_>,
    kind: FaultKind,
    load_n: f64,
    speed_hz: f64,
    l0_m: f64,
    t_meas_s: f64,
) -> Result<f64, LookupError> {
    let t_sim = table.interval_s(kind, load_n, speed_hz, l0_m)?;
    Ok(l0_m + table.geometry().surface_speed_m_s(speed_hz) * (t_meas_s - t_sim))
}

/// Streaming estimator with pulse capture length `PULSE`, interval history `HIST` and
/// `TEMPLATE` cells of the impact-aligned template.
#[derive(Debug, Clone)]
pub struct Estimator<
    'a,
    const PULSE: usize = DEFAULT_PULSE,
    const HIST: usize = DEFAULT_HIST,
    const TEMPLATE: usize = DEFAULT_TEMPLATE,
> {
    cfg: Config,
    table: Table<'a>,
    bank: Option<BandBank<BANK_BANDS>>,
    band_hz: Option<(f32, f32)>,
    bandpass: Cascade<4>,
    hilbert: HilbertTaps<HILBERT_TAPS>,
    /// Band-passed signal history (finite samples of the main path).
    ring: SignalRing<PULSE>,
    /// Envelope detection runs on every `decimation`-th sample; `dec_left` samples remain
    /// until the next one.
    decimation: u32,
    dec_left: u32,
    trigger: Trigger,
    /// A triggered capture waiting for its last sample.
    pending: Option<Pending>,
    /// The speed search while it runs, then the full-rate envelope of the last capture (its
    /// first `capture_len` samples): the two share their memory.
    work: Work<PULSE>,
    capture_len: usize,
    /// Impact-aligned average of the captures (reset when the speed changes) and what it
    /// says about the entry; `hist_gap` is the template gap the interval history was
    /// timed against (samples).
    template: ImpactTemplate<TEMPLATE>,
    entry: Entry,
    hist_gap: f32,
    /// Running mean of the accepted impacts' envelope peaks (see [`IMPACT_FLOOR`]).
    impact_level: f32,
    /// The speed search's result ([`Config::speed_span`]).
    speed_fix: Option<SpeedFix>,
    /// Samples the pulse trigger was armed for (band chosen, speed search done).
    armed_samples: u64,
    /// Capture reach before and after its anchor (the impact), samples, and the longest
    /// gap the capture holds before the anchor, s (see `update_max_gap`).
    capture_pre: usize,
    capture_post: usize,
    capture_room_s: f32,
    timing: TimingConfig,
    spectrum: FaultAnalyzer,
    outer: History<HIST>,
    inner: History<HIST>,
    /// Shaft phase in revolutions, `[0, 1)`, and revolution counter.
    phase: f32,
    revolution: u32,
    /// Strongest pulse of the current revolution: (revolution, peak, normalised interval).
    rev_best: Option<(u32, f32, f32)>,
    counters: Counters,
    /// Bits of the previous finite sample (for `flat_samples`).
    last_bits: u32,
}

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE>
{
    /// Build an estimator for `table`, checking first that the table was built for the
    /// bearing `name` with model definition hash `definition_hash`
    /// ([`ConfigError::WrongBearing`] otherwise).
    pub fn for_bearing(
        cfg: Config,
        table: Table<'a>,
        name: &str,
        definition_hash: u64,
    ) -> Result<Self, ConfigError> {
        table
            .check_bearing(name, definition_hash)
            .map_err(|_| ConfigError::WrongBearing)?;
        Self::new(cfg, table)
    }

    /// An estimator with no table and no configuration: it ignores samples and estimates
    /// `Measuring` until [`Estimator::configure`] sets it up. A `const`, so firmware can
    /// place the estimator in a `static` and configure it there, in place: no stack frame
    /// the size of the estimator (10.4 KB at the default capacities) is ever needed.
    ///
    /// ```
    /// use estimator_core::estimator::{Config, Estimator};
    /// use estimator_core::Table;
    ///
    /// static TABLE: &[u8] = include_bytes!("../../tables/NU1007.tbl");
    /// // In firmware: `static EST: Mutex<RefCell<Estimator<'static>>> = ...(Estimator::EMPTY)`.
    /// let mut est: Estimator<'static> = Estimator::EMPTY;
    /// est.configure(Config::new(20_000.0, 4.0, 1000.0), Table::from_bytes(TABLE).unwrap())
    ///     .unwrap();
    /// assert!(est.is_configured());
    /// ```
    pub const EMPTY: Self = Self {
        cfg: Config::new(0.0, 0.0, 0.0),
        table: Table::EMPTY,
        bank: None,
        band_hz: None,
        bandpass: Cascade::IDENTITY,
        hilbert: HilbertTaps::ZERO,
        ring: SignalRing::new(),
        decimation: 1,
        dec_left: 0,
        trigger: Trigger::IDLE,
        pending: None,
        work: Work::Capture([0.0; PULSE]),
        capture_len: 0,
        template: ImpactTemplate::new(),
        entry: Entry::NotReady,
        hist_gap: 0.0,
        impact_level: 0.0,
        speed_fix: None,
        armed_samples: 0,
        capture_pre: PULSE / 2,
        capture_post: PULSE / 4,
        capture_room_s: 0.0,
        timing: TimingConfig::new(0.0),
        spectrum: FaultAnalyzer::IDLE,
        outer: History::new(),
        inner: History::new(),
        phase: 0.0,
        revolution: 0,
        rev_best: None,
        counters: Counters::ZERO,
        last_bits: f32::NAN.to_bits(),
    };

    /// Build an estimator for `table` ([`Estimator::EMPTY`], then
    /// [`Estimator::configure`]).
    pub fn new(cfg: Config, table: Table<'a>) -> Result<Self, ConfigError> {
        let mut est = Self::EMPTY;
        est.configure(cfg, table)?;
        Ok(est)
    }

    /// Whether [`Estimator::configure`] has succeeded (always, for one from
    /// [`Estimator::new`]).
    pub fn is_configured(&self) -> bool {
        self.cfg.fs_hz > 0.0
    }

    /// Set the estimator up for `cfg` and `table`, in place: everything is checked first,
    /// then every part is reset (the state starts over as in a new estimator). On error the
    /// estimator is left as it was.
    pub fn configure(&mut self, cfg: Config, table: Table<'a>) -> Result<(), ConfigError> {
        if PULSE < 64 || HIST < 4 || TEMPLATE < 16 {
            return Err(ConfigError::BadCapacity);
        }
        let fs = cfg.fs_hz;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(ConfigError::BadSampleRate);
        }
        check_speed(cfg.shaft_hz)?;
        check_load(cfg.load_n)?;
        if let Some((lo, hi)) = cfg.load_range_n {
            check_load(lo)?;
            check_load(hi)?;
            if lo > hi {
                return Err(ConfigError::BadLoad);
            }
        }
        let pos = |x: f32| x.is_finite() && x > 0.0;
        let nonneg = |x: f32| x.is_finite() && x >= 0.0;
        if !(pos(cfg.learning_s)
            && pos(cfg.snr_threshold_db + 100.0)
            && pos(cfg.threshold_k)
            && pos(cfg.outlier_k)
            && cfg.min_gap_s.is_finite()
            && cfg.min_gap_s >= 0.0
            && cfg.min_pulses >= 1
            && cfg.clip_level.is_none_or(pos)
            && nonneg(cfg.load_tolerance)
            && cfg.load_tolerance < 1.0
            && nonneg(cfg.speed_tolerance)
            && cfg.speed_tolerance < 1.0
            && nonneg(cfg.timing_tolerance_s)
            && cfg.silent_s.is_none_or(pos)
            && pos(cfg.max_interval_cv)
            && cfg.max_decimation >= 1
            && cfg
                .speed_span
                .is_none_or(|s| s.is_finite() && s > 0.0 && s < crate::speed::MAX_SPAN))
        {
            return Err(ConfigError::BadParameter);
        }
        for (sel, kind) in [
            (FaultSelect::Outer, FaultKind::Outer),
            (FaultSelect::Inner, FaultKind::Inner),
        ] {
            if cfg.fault == sel && !table.has_kind(kind) {
                return Err(ConfigError::KindNotInTable(kind));
            }
        }
        let (bank, band_hz, bandpass) = match cfg.band {
            BandSelect::Fixed { low_hz, high_hz } => {
                let c = butterworth_bandpass4(fs, low_hz, high_hz).map_err(ConfigError::BadBand)?;
                (None, Some((low_hz, high_hz)), Cascade::new(c))
            }
            BandSelect::Auto => {
                if 0.45 * fs <= 2.0 * BANK_LOW_HZ {
                    return Err(ConfigError::SampleRateTooLow);
                }
                let n = (cfg.learning_s * fs).clamp(1.0, u32::MAX as f32) as u32;
                (
                    Some((BANK_LOW_HZ, 0.45 * fs, n)),
                    None,
                    Cascade::new([crate::biquad::Coeffs::IDENTITY; 4]),
                )
            }
        };
        let freqs = table.geometry().frequencies(f64::from(cfg.shaft_hz));
        // Validated at the full rate; rebuilt at the detection rate once the band is known.
        let spectrum = FaultAnalyzer::plan(fs, &freqs)?;
        let trigger = detection_trigger(&cfg, fs, &freqs)?;
        let hilbert = HilbertTaps::new().map_err(|_| ConfigError::BadParameter)?;
        // The bank first, in place: the one step that can still fail leaves the rest as it was.
        match bank {
            Some((low_hz, high_hz, n)) => self.configure_bank(fs, low_hz, high_hz, n)?,
            None => self.bank = None,
        }
        // Field by field, not `*self = Self::EMPTY`: a whole-estimator temporary is the stack
        // frame building in place avoids (`EMPTY` lists the same start values).
        self.cfg = cfg;
        self.table = table;
        self.band_hz = band_hz;
        self.bandpass = bandpass;
        self.hilbert = hilbert;
        self.ring.clear();
        self.decimation = 1;
        self.dec_left = 0;
        self.trigger = trigger;
        self.pending = None;
        self.work.clear_capture();
        self.capture_len = 0;
        self.template.clear();
        self.entry = Entry::NotReady;
        self.hist_gap = 0.0;
        self.impact_level = 0.0;
        self.speed_fix = None;
        self.armed_samples = 0;
        self.capture_pre = PULSE / 2;
        self.capture_post = PULSE / 4;
        self.capture_room_s = 0.0;
        self.timing = TimingConfig::new(fs);
        self.spectrum.configure(&spectrum, cfg.snr_threshold_db);
        self.outer.clear();
        self.inner.clear();
        self.phase = 0.0;
        self.revolution = 0;
        self.rev_best = None;
        self.counters = Counters::ZERO;
        self.last_bits = f32::NAN.to_bits();
        if let Some((low_hz, high_hz)) = band_hz {
            self.set_detection_rate(low_hz, high_hz);
        }
        self.timing.min_gap_s = cfg.min_gap_s;
        self.timing.locate = cfg.locate;
        self.update_max_gap();
        Ok(())
    }

    /// Set the band bank up in place for learning over `[low_hz, high_hz]` for `n` samples
    /// (on error the estimator is left as it was).
    fn configure_bank(
        &mut self,
        fs: f32,
        low_hz: f32,
        high_hz: f32,
        n: u32,
    ) -> Result<(), ConfigError> {
        let had_bank = self.bank.is_some();
        let bank = self.bank.get_or_insert(BandBank::IDLE);
        let configured = bank.configure(fs, low_hz, high_hz, n);
        if configured.is_err() && !had_bank {
            self.bank = None;
        }
        configured.map_err(|_| ConfigError::SampleRateTooLow)
    }

    /// Largest admissible gap: the largest tabulated size crossed at the surface speed
    /// (`T ≤ L/v`), +10 %, limited to what the capture holds before its impact; and the
    /// capture's shape. A capture is anchored on the **impact** (the largest envelope
    /// value within `max_gap` after the trigger: the trigger may fire on either event) and
    /// reaches `max_gap + margin` before it and `margin` after it, so the entry, which comes
    /// *before* the impact, is inside it even when it is too weak to trigger. The margin
    /// ([`CAPTURE_MARGIN_S`], plus the detection decimation for the anchor's uncertainty)
    /// holds the rise to the envelope peak and the Hilbert skirt.
    fn update_max_gap(&mut self) {
        let fs = self.cfg.fs_hz;
        let v = self
            .table
            .geometry()
            .surface_speed_m_s(f64::from(self.cfg.shaft_hz));
        let l = self.table.size_axis_m().last().unwrap_or(0.0);
        let margin = libm::ceilf(CAPTURE_MARGIN_S * fs).clamp(1.0, PULSE as f32) as usize;
        let d = self.decimation.max(1) as usize;
        let post = (margin + d).min(PULSE / 4);
        let room = PULSE.saturating_sub(post + margin + 2 * d + 2).max(8);
        self.capture_room_s = room as f32 / fs;
        let t = (1.1 * l / v) as f32;
        self.timing.max_gap_s = if t.is_finite() && t > 0.0 {
            t.min(self.capture_room_s)
        } else {
            self.capture_room_s
        };
        let gap =
            crate::num::clamp(libm::ceilf(self.timing.max_gap_s * fs), 1.0, room as f32) as usize;
        let pre = (gap + margin + d + 1).min(PULSE - 1 - post);
        if (pre, post) != (self.capture_pre, self.capture_post) || self.template.is_empty() {
            // The template is in samples before the impact: it stays valid across a speed
            // change that leaves the capture's shape alone (the gap moves by the speed
            // change, within the per-pulse window).
            self.capture_post = post;
            self.capture_pre = pre;
            // The impact lies within the anchor's uncertainty (±d) of `pre`.
            self.template.reset(pre.saturating_sub(d + 1).max(1));
            self.entry = Entry::NotReady;
        }
    }

    /// The interval history of `kind`, oldest first, speed-normalised (`T·f_shaft`, in
    /// revolutions; divide by the shaft speed for seconds).
    pub fn interval_history(&self, kind: FaultKind) -> &[f32] {
        match kind {
            FaultKind::Outer => self.outer.values(),
            FaultKind::Inner => self.inner.values(),
        }
    }

    /// The envelope decimation of pulse detection and the envelope spectrum: the envelope
    /// is evaluated every this many samples (1 until the band is chosen; see
    /// [`ENVELOPE_OVERSAMPLING`]).
    pub fn envelope_decimation(&self) -> u32 {
        self.decimation
    }

    /// Longest dual-impulse interval that can be measured now, s: the table's largest size
    /// crossed at the current surface speed (+10 %), or what the capture holds after its
    /// trigger, `(0.75·PULSE − 2)/fs`, whichever is shorter. When the capture is the limit
    /// (e.g. `PULSE = 256` at 48 kHz holds 3.96 ms, while the NU1007 table's 1.3 mm at 1.5 Hz
    /// takes 9 ms), a larger fault's second impulse falls outside the capture and its
    /// pulses pair with ringing instead: choose `PULSE ≥ 1.5·fs·T` for the longest interval
    /// `T` to be measured (`tests/tests/estimator_e2e.rs` uses 1024 at 48 kHz).
    pub fn max_interval_s(&self) -> f32 {
        self.timing.max_gap_s
    }

    /// The settings in force.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Change the shaft speed, Hz: retunes the spectrum bins (its evidence restarts) and
    /// the refractory period; the interval history is kept (speed-normalised).
    pub fn set_speed_hz(&mut self, shaft_hz: f32) -> Result<(), ConfigError> {
        check_speed(shaft_hz)?;
        let freqs = self.table.geometry().frequencies(f64::from(shaft_hz));
        self.spectrum.set_frequencies(&freqs)?;
        self.cfg.shaft_hz = shaft_hz;
        self.trigger
            .set_refractory_s(0.5 / freqs.bpfo_hz.max(freqs.bpfi_hz) as f32);
        self.update_max_gap();
        Ok(())
    }

    /// Change the radial load, N.
    pub fn set_load_n(&mut self, load_n: f32) -> Result<(), ConfigError> {
        check_load(load_n)?;
        self.cfg.load_n = load_n;
        Ok(())
    }

    /// Process a block of samples (any length; the result does not depend on the split).
    /// An estimator not yet configured ([`Estimator::EMPTY`]) ignores them.
    ///
    /// Per sample: counters and checks, then (once the band is chosen) the band-pass, a
    /// block at a time, into the signal history. Every `D`-th sample (see
    /// [`ENVELOPE_OVERSAMPLING`]): one envelope value for the pulse trigger and the envelope
    /// spectrum. Per captured pulse: the full-rate envelope of the capture and its timing.
    pub fn process(&mut self, samples: &[f32]) {
        if !self.is_configured() {
            return;
        }
        let mut buf = [0.0f32; CHUNK];
        for block in samples.chunks(Self::CHUNK_LEN) {
            let n = self.admit(block, &mut buf);
            let xs = buf.get_mut(..n).unwrap_or_default();
            let xs = self.learn(xs);
            if !xs.is_empty() {
                self.run(xs);
            }
        }
    }

    /// Counters and input checks of a block of at most [`CHUNK`] samples; copies its finite
    /// samples into `buf` and returns how many there are.
    #[inline]
    fn admit(&mut self, block: &[f32], buf: &mut [f32; CHUNK]) -> usize {
        let c = &mut self.counters;
        c.samples += block.len() as u64;
        // The common case, every sample finite, in loops without branches (they vectorise).
        let finite = block.iter().fold(true, |ok, x| ok & x.is_finite());
        let n = if finite {
            if let Some(dst) = buf.get_mut(..block.len()) {
                crate::num::copy(dst, block);
            }
            block.len()
        } else {
            let mut n = 0;
            for &x in block {
                if x.is_finite() {
                    if let Some(slot) = buf.get_mut(n) {
                        *slot = x;
                        n += 1;
                    }
                }
            }
            c.nonfinite_samples += (block.len() - n) as u64;
            n
        };
        let xs = buf.get(..n).unwrap_or_default();
        let Some(&newest) = xs.last() else {
            return 0;
        };
        // Flat samples: equal to the previous finite sample (bit for bit).
        let mut prev = self.last_bits;
        let mut flat = 0u64;
        for x in xs {
            let b = x.to_bits();
            flat += u64::from(b == prev);
            prev = b;
        }
        c.flat_samples += flat;
        // Current flat run: the samples after the last change (usually the newest one).
        let mut run = 0u64;
        let mut changed = false;
        let mut later = newest.to_bits();
        for x in xs.iter().rev().skip(1) {
            if x.to_bits() != later {
                changed = true;
                break;
            }
            run += 1;
            later = x.to_bits();
        }
        if !changed {
            let first_repeats = xs.first().is_some_and(|x| x.to_bits() == self.last_bits);
            c.flat_run = if first_repeats {
                c.flat_run + run + 1
            } else {
                run
            };
        } else {
            c.flat_run = run;
        }
        self.last_bits = newest.to_bits();
        if let Some(level) = self.cfg.clip_level {
            c.clipped_samples += xs.iter().map(|x| u64::from(x.abs() >= level)).sum::<u64>();
        }
        n
    }

    /// Feed the band-selection bank while it learns; returns the samples left for the main
    /// path (all of them once the band is chosen, none while learning).
    fn learn<'x>(&mut self, xs: &'x mut [f32]) -> &'x mut [f32] {
        let Some(bank) = self.bank.as_mut() else {
            return xs;
        };
        let mut from = 0;
        let (sel, c) = loop {
            let rest = xs.get(from..).unwrap_or_default();
            let (used, chosen) = bank.process_block(rest);
            from += used;
            if !bank.is_done() {
                return xs.get_mut(xs.len()..).unwrap_or_default();
            }
            // The window closed. Without a usable band (no band had a kurtosis: a silent
            // start; or the band cannot be designed) learn again on what follows.
            let design = |s: Selection| {
                butterworth_bandpass4(self.cfg.fs_hz, s.low_hz, s.high_hz)
                    .ok()
                    .map(|c| (s, c))
            };
            match chosen.and_then(design) {
                Some(found) => break found,
                None if used == 0 => return xs.get_mut(xs.len()..).unwrap_or_default(),
                None => bank.restart(),
            }
        };
        self.bank = None;
        self.bandpass = Cascade::new(c);
        self.band_hz = Some((sel.low_hz, sel.high_hz));
        self.set_detection_rate(sel.low_hz, sel.high_hz);
        xs.get_mut(from..).unwrap_or_default()
    }

    /// Choose the envelope decimation for the band and rebuild the trigger and the spectrum
    /// at that rate (kept at the full rate if either cannot be built there).
    fn set_detection_rate(&mut self, low_hz: f32, high_hz: f32) {
        let fs = self.cfg.fs_hz;
        let d = libm::floorf(fs / (ENVELOPE_OVERSAMPLING * (high_hz - low_hz)));
        let d = if d.is_finite() {
            crate::num::clamp(d, 1.0, self.cfg.max_decimation.clamp(1, 4096) as f32) as u32
        } else {
            1
        };
        let fs_d = fs / d as f32;
        let freqs = self
            .table
            .geometry()
            .frequencies(f64::from(self.cfg.shaft_hz));
        if let (Ok(spectrum), Ok(trigger)) = (
            FaultAnalyzer::plan(fs_d, &freqs),
            detection_trigger(&self.cfg, fs_d, &freqs),
        ) {
            self.spectrum
                .configure(&spectrum, self.cfg.snr_threshold_db);
            self.trigger = trigger;
            self.decimation = d;
            self.dec_left = 0;
        }
        // The speed search runs on the same detection-rate envelope (once per estimator).
        if let (Some(span), None) = (self.cfg.speed_span, self.speed_fix) {
            self.start_speed_search(span, &freqs);
        }
        self.update_max_gap();
    }

    /// Start the speed search in the capture memory. Apart (and never inlined) because the
    /// search is built on the stack and moved in: only an estimator that searches pays for
    /// that frame (≈ 5 KB), once.
    #[inline(never)]
    fn start_speed_search(&mut self, span: f32, freqs: &Frequencies) {
        let mut sc = SpeedConfig::new(self.cfg.shaft_hz);
        sc.span = span;
        let ratios = FaultRatios::from_frequencies(freqs);
        let fs = self.cfg.fs_hz / self.decimation as f32;
        if let Ok(search) = SpeedSearch::new(sc, fs, ratios) {
            self.work = Work::Speed(search);
            self.pending = None;
        }
    }

    /// Samples per chunk: a capture completes at most a chunk late, and its `PULSE +
    /// HILBERT_TAPS − 1` signal samples must still be in the `2·PULSE` ring.
    const CHUNK_LEN: usize = {
        let room = (PULSE + 2).saturating_sub(HILBERT_TAPS);
        if room < 1 {
            1
        } else if room < CHUNK {
            room
        } else {
            CHUNK
        }
    };

    /// The main path for finite samples `xs`: band-pass, history, decimated envelope
    /// (spectrum, trigger) and the captures that complete.
    fn run(&mut self, xs: &mut [f32]) {
        if matches!(self.work, Work::Capture(_)) {
            self.armed_samples += xs.len() as u64;
        }
        self.bandpass.process_block(xs);
        let first = self.ring.count();
        self.ring.extend(xs);
        let stop = self.ring.count();
        let d = u64::from(self.decimation.max(1));
        let step = d as f32 * self.cfg.shaft_hz / self.cfg.fs_hz;
        let mut i = first + u64::from(self.dec_left);
        let mut tmp = [0.0f32; HILBERT_TAPS];
        while i < stop {
            self.complete_before(i);
            let e = match self.ring.window(i, &mut tmp) {
                Some(w) => self.hilbert.at(w),
                None => f32::NAN,
            };
            self.spectrum.push(e);
            if let Work::Speed(search) = &mut self.work {
                search.push(e);
                if search.is_done() {
                    self.apply_speed_fix();
                }
            }
            self.phase += step;
            if self.phase >= 1.0 {
                self.phase -= 1.0;
                self.revolution = self.revolution.wrapping_add(1);
            }
            if let Some(p) = self.pending.as_mut().filter(|p| p.end.is_none()) {
                // Watching for the impact: the largest envelope value within `max_gap`, or a
                // later event nearly as large after a clear valley (the impact is the later
                // of the two events; under heavy load the entry can be the larger one).
                if e > p.anchor_value {
                    p.anchor = i;
                    p.anchor_value = e;
                    p.valley = e;
                } else {
                    p.valley = p.valley.min(e);
                    if e >= LATER_EVENT * p.anchor_value && p.valley <= 0.3 * e {
                        p.anchor = i;
                        p.anchor_value = e;
                        p.valley = e;
                    }
                }
                if i >= p.watch_end {
                    p.end = Some(p.anchor + self.capture_post as u64);
                }
            }
            let armed = self.pending.is_none() && matches!(self.work, Work::Capture(_));
            if self.trigger.process(e, armed).is_some() {
                let gap = libm::ceilf(self.timing.max_gap_s * self.cfg.fs_hz) as u64;
                self.pending = Some(Pending {
                    watch_end: i + gap,
                    anchor: i,
                    anchor_value: e,
                    valley: e,
                    end: None,
                    len: self.capture_pre + self.capture_post + 1,
                });
            }
            i += d;
        }
        self.dec_left = u32::try_from(i - stop).unwrap_or(0);
        self.complete_before(stop);
    }

    /// Complete the pending capture if its last sample is before index `limit`.
    fn complete_before(&mut self, limit: u64) {
        let Some((p, end)) = self
            .pending
            .and_then(|p| p.end.map(|end| (p, end)))
            .filter(|&(_, end)| end < limit)
        else {
            return;
        };
        self.pending = None;
        let len = p.len.min(PULSE);
        let Work::Capture(buf) = &mut self.work else {
            return;
        };
        let (Some(x), Some(capture)) = (
            self.ring.stretch(end, len + HILBERT_TAPS - 1),
            buf.get_mut(..len),
        ) else {
            return;
        };
        self.hilbert.block(x, capture);
        self.capture_len = len;
        self.on_pulse();
    }

    /// Per-pulse work: find the impact, add the capture to the impact-aligned template,
    /// ask the template where the entry is, and time this capture's entry near there
    /// ([`crate::template`]). The entry must stand above the noise floor (`level + 3·spread`
    /// of the trigger) and the envelope must dip between it and the impact; otherwise, or
    /// while the template does not show an entry, the capture counts as unpaired.
    fn on_pulse(&mut self) {
        self.counters.pulses = self.counters.pulses.saturating_add(1);
        let Work::Capture(buf) = &self.work else {
            return;
        };
        let capture = buf.get(..self.capture_len).unwrap_or_default();
        let fs = self.cfg.fs_hz;
        let d = self.decimation.max(1) as usize;
        // The impact: the largest maximum within the anchor's uncertainty.
        let anchor = self.capture_pre;
        let (lo, hi) = (
            anchor.saturating_sub(d + 1),
            (anchor + d + 1).min(capture.len()),
        );
        let impact = capture
            .get(lo..hi)
            .unwrap_or_default()
            .iter()
            .enumerate()
            .fold(None, |best: Option<(usize, f32)>, (k, &v)| match best {
                Some((_, bv)) if bv >= v => best,
                _ => Some((lo + k, v)),
            });
        let Some((p, peak)) = impact else {
            self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
            return;
        };
        if !self.template.add(capture, p) {
            self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
            return;
        }
        // The trigger ignores events below a tenth of the typical impact (a running mean
        // over about 8 accepted captures).
        self.impact_level += (peak - self.impact_level) * 0.125;
        self.trigger.set_floor(IMPACT_FLOOR * self.impact_level);
        let band = self.band_hz.map_or(fs, |(a, b)| b - a);
        let resolution = (1.5 * fs / band).max(3.0);
        let search = EntrySearch {
            min_gap: self.timing.min_gap_s * fs,
            max_gap: self.timing.max_gap_s * fs,
            min_count: self.cfg.min_pulses as u32,
            resolution,
        };
        // The search reads an average of many pulses: once it is settled it is repeated
        // every ENTRY_EVERY-th capture only (it costs ~26 k instructions; a pulse ~50 k).
        let n = self.template.count();
        let min = search.min_count.max(1);
        if n <= 2 * min || n % ENTRY_EVERY == 0 || self.entry == Entry::NotReady {
            self.entry = self.template.entry(&search);
        }
        let (level, spread) = self.trigger.level_spread();
        let min_amp = level + 3.0 * spread;
        let (gap, window) = match self.entry {
            Entry::Found { gap, .. } => (gap, (0.1 * gap).max(resolution)),
            // Until the template is ready every admissible entry is timed; what disagrees
            // with the template once it is ready is dropped below.
            Entry::NotReady => {
                let (a, b) = (search.min_gap, search.max_gap);
                (0.5 * (a + b), 0.5 * (b - a))
            }
            Entry::NotFound | Entry::Ambiguous { .. } => {
                self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
                return;
            }
        };
        if let Entry::Found { .. } = self.entry {
            if (gap - self.hist_gap).abs() > window {
                // The template settled on (or moved to) an event: keep only the intervals
                // timed near it.
                let to_norm = self.cfg.shaft_hz / fs;
                let (lo, hi) = ((gap - window) * to_norm, (gap + window) * to_norm);
                let near = |v: &f32| *v >= lo && *v <= hi;
                self.outer.retain(near);
                self.inner.retain(near);
                if self.rev_best.is_some_and(|(_, _, g)| !near(&g)) {
                    self.rev_best = None;
                }
                self.hist_gap = gap;
            }
        }
        let Some((k_entry, _)) =
            entry_near(capture, p, gap, window, min_amp, self.timing.max_valley)
        else {
            self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
            return;
        };
        let (t_entry, t_impact) = match self.timing.locate {
            Locate::Peak => (
                refine(capture, k_entry, self.timing.refine),
                refine(capture, p, self.timing.refine),
            ),
            Locate::Rise { fraction } => {
                // Each rise from the valley before it: for the entry, the lowest point over
                // as far back as it is from the impact; for the impact, the valley between.
                let back = p - k_entry;
                let base_e = min_over(capture, k_entry.saturating_sub(back), k_entry);
                let base_i = min_over(capture, k_entry, p);
                (
                    rise(capture, k_entry, base_e, fraction),
                    rise(capture, p, base_i, fraction),
                )
            }
        };
        let g = (t_impact - t_entry) / fs * self.cfg.shaft_hz;
        self.outer.push(g);
        match self.rev_best {
            Some((rev, best, _)) if rev == self.revolution => {
                if peak > best {
                    self.rev_best = Some((rev, peak, g));
                }
            }
            Some((_, _, best_g)) => {
                self.inner.push(best_g);
                self.rev_best = Some((self.revolution, peak, g));
            }
            None => self.rev_best = Some((self.revolution, peak, g)),
        }
    }

    /// Take the completed speed search's result: use the refined speed (the interval
    /// history, stored as `T·f`, is rescaled to it), and drop the search.
    fn apply_speed_fix(&mut self) {
        let fix = match &self.work {
            Work::Speed(search) => search.fix(),
            Work::Capture(_) => return,
        };
        self.work.clear_capture();
        let Some(fix) = fix else {
            return;
        };
        let old = self.cfg.shaft_hz;
        let span = self.cfg.speed_span.unwrap_or(crate::speed::DEFAULT_SPAN);
        let moved = ((fix.shaft_hz - old) / old).abs() / span;
        // A fix far from the nominal speed needs more evidence: a healthy bearing's shaft
        // harmonics line up with a fault family at some speed inside a wide span (HIT-SM
        // healthy 600 rpm: the 4× shaft line is BPFO at +11 %).
        let fix = if fix.source != SpeedSource::Nominal
            && fix.strength_db < crate::speed::DEFAULT_MIN_STRENGTH_DB + FAR_FIX_DB * moved
        {
            SpeedFix {
                shaft_hz: old,
                source: SpeedSource::Nominal,
                kept: Some(crate::speed::KeptBecause::Weak),
                ..fix
            }
        } else {
            fix
        };
        self.speed_fix = Some(fix);
        if fix.source != SpeedSource::Nominal && self.set_speed_hz(fix.shaft_hz).is_ok() {
            let k = self.cfg.shaft_hz / old;
            self.outer.scale(k);
            self.inner.scale(k);
            if let Some((rev, peak, g)) = self.rev_best {
                self.rev_best = Some((rev, peak, g * k));
            }
        }
    }

    /// What the impact-aligned template says about the entry so far.
    pub fn entry(&self) -> Entry {
        self.entry
    }

    /// The impact-aligned average envelope so far (impact last, normalised to 1), written
    /// into `out`; returns the filled part (see [`crate::template`]).
    pub fn template<'o>(&self, out: &'o mut [f32]) -> &'o [f32] {
        self.template.average(out)
    }

    /// The fault kind in use (selected, or decided so far).
    fn kind(&self) -> Result<FaultKind, Status> {
        match self.cfg.fault {
            FaultSelect::Outer => Ok(FaultKind::Outer),
            FaultSelect::Inner => Ok(FaultKind::Inner),
            FaultSelect::Auto => match self.spectrum.verdict() {
                None => Err(Status::Measuring),
                Some(Verdict::NoFault) => Err(Status::NoFaultFound),
                Some(Verdict::Outer) => Ok(FaultKind::Outer),
                Some(Verdict::Inner) => Ok(FaultKind::Inner),
            },
        }
    }

    /// The current estimate (median interval, its table inversion and the size bounds).
    pub fn estimate(&self) -> Estimate {
        let mut est = self.assess();
        // A kind is only reported with a status that rests on it: while still measuring
        // the spectrum's lean is not a decision (HIT-SM healthy 900 rpm read `inner`).
        if est.status == Status::Measuring && self.cfg.fault == FaultSelect::Auto {
            est.kind = None;
        }
        est
    }

    /// [`Estimator::estimate`] before the kind is withheld while measuring.
    fn assess(&self) -> Estimate {
        let mut est = Estimate {
            kind: None,
            interval_s: None,
            interval_spread_s: None,
            size_m: None,
            size_low_m: None,
            size_high_m: None,
            pulses_used: 0,
            status: Status::Measuring,
            evidence: self.spectrum.evidence(),
            band_hz: self.band_hz,
            counters: self.counters,
            lookup_error: None,
            shaft_hz: self.cfg.shaft_hz,
            speed_fix: self.speed_fix,
            size_range_m: None,
        };
        if !self.is_configured() {
            return est;
        }
        let n = self.counters.samples.max(1) as f32;
        if self.counters.nonfinite_samples as f32 > INPUT_PROBLEM_FRACTION * n {
            est.status = Status::InputProblem(InputProblem::NonFinite);
            return est;
        }
        if self.counters.clipped_samples as f32 > INPUT_PROBLEM_FRACTION * n {
            est.status = Status::InputProblem(InputProblem::Clipping);
            return est;
        }
        if let Some(silent_s) = self.cfg.silent_s {
            // `flat_run` counts repeats, so a run of `m` equal samples has `m − 1`.
            if (self.counters.flat_run + 1) as f32 > silent_s * self.cfg.fs_hz {
                est.status = Status::InputProblem(InputProblem::Silent);
                return est;
            }
        }
        let kind = match self.kind() {
            Ok(k) => k,
            Err(s) => {
                est.status = s;
                return est;
            }
        };
        // The spectrum's verdict needs the impulses it stands for: over 4·min_pulses fault
        // periods without a single pulse above the noise the lean is no fault (HIT-SM
        // healthy 900 rpm: BPFI 6.7 dB, not one pulse in 2 s).
        if self.cfg.fault == FaultSelect::Auto && self.counters.pulses == 0 {
            let freqs = self
                .table
                .geometry()
                .frequencies(f64::from(self.cfg.shaft_hz));
            let bpf = match kind {
                FaultKind::Outer => freqs.bpfo_hz,
                FaultKind::Inner => freqs.bpfi_hz,
            } as f32;
            let periods = self.armed_samples as f32 / self.cfg.fs_hz * bpf;
            if periods >= 4.0 * self.cfg.min_pulses as f32 {
                est.status = Status::NoFaultFound;
                return est;
            }
        }
        est.kind = Some(kind);
        let hist = match kind {
            FaultKind::Outer => &self.outer,
            FaultKind::Inner => &self.inner,
        };
        let c = self.counters;
        // Load or speed outside the table: said as such, whatever the pulses show.
        if let Some(largest) = self.table.size_axis_m().last() {
            let (q, n) = (f64::from(self.cfg.load_n), f64::from(self.cfg.shaft_hz));
            if let Err(
                e @ (LookupError::LoadOutOfRange { .. } | LookupError::SpeedOutOfRange { .. }),
            ) = self.table.interval_s(kind, q, n, largest)
            {
                est.status = Status::OutsideTable;
                est.lookup_error = Some(e);
                return est;
            }
        }
        // A capture that cannot hold the table's largest interval at this speed cannot see
        // the entry of a fault that large, and something inside the spall then passes for
        // it (model, 1.27 mm at 1.5 Hz in a 7.5 ms capture: an event 1.15 ms before the
        // impact, −68 %): no size, whatever the pulses show.
        if self.capture_too_short(kind) {
            est.status = Status::CaptureTooShort;
            return est;
        }
        match self.entry {
            Entry::Ambiguous { .. } => {
                est.status = Status::Ambiguous;
                return est;
            }
            // The averaged pulses show no entry before the impact: nothing to time.
            Entry::NotFound => {
                est.status = Status::Unpaired;
                return est;
            }
            Entry::NotReady | Entry::Found { .. } => {}
        }
        let mostly_unpaired = u64::from(c.pulses) >= 4 * self.cfg.min_pulses as u64
            && 4 * u64::from(c.unpaired_pulses) > 3 * u64::from(c.pulses);
        let Some(summary) = hist.robust(self.cfg.outlier_k) else {
            if mostly_unpaired {
                est.status = Status::Unpaired;
            }
            return est;
        };
        let fr = self.cfg.shaft_hz;
        let t = summary.median / fr;
        let spread = MAD_TO_SIGMA * summary.mad / fr;
        est.interval_s = Some(t);
        est.interval_spread_s = Some(spread);
        est.pulses_used = summary.used;
        if summary.used < self.cfg.min_pulses {
            if mostly_unpaired {
                est.status = Status::Unpaired;
            }
            return est;
        }
        if !(spread.is_finite() && spread <= self.cfg.max_interval_cv * t) {
            est.status = Status::Inconsistent;
            return est;
        }
        let (q, n_hz) = (f64::from(self.cfg.load_n), f64::from(fr));
        let lookup = |t: f32| self.table.size_m(kind, q, n_hz, f64::from(t));
        match lookup(t) {
            Ok(s) => {
                est.size_m = Some(s.size_m as f32);
                est.status = match s.clamped {
                    Clamp::None => Status::Ok,
                    Clamp::Low => Status::BelowDetectionLimit,
                    Clamp::High => Status::OutsideTable,
                };
            }
            Err(e) => {
                est.status = lookup_status(e);
                est.lookup_error = Some(e);
                return est;
            }
        }
        let (lo, hi) = self.bounds(kind, t, spread, summary.used);
        est.size_low_m = lo;
        est.size_high_m = hi;
        if let Some((q_lo, q_hi)) = self.cfg.load_range_n {
            let at = |q: f32| {
                let q = clamp_to(self.table.load_axis_n(), f64::from(q));
                self.table
                    .size_m(kind, q, n_hz, f64::from(t))
                    .ok()
                    .map(|s| s.size_m as f32)
            };
            est.size_range_m = at(q_lo).zip(at(q_hi));
        }
        est
    }

    /// True if the capture cannot hold 1.05× the interval of the table's largest size at
    /// the current load and speed (false if the table cannot say: the lookup then reports).
    fn capture_too_short(&self, kind: FaultKind) -> bool {
        let Some(largest) = self.table.size_axis_m().last() else {
            return false;
        };
        let (q, n) = (f64::from(self.cfg.load_n), f64::from(self.cfg.shaft_hz));
        let capture_s = f64::from(self.capture_room_s);
        self.table
            .interval_s(kind, q, n, largest)
            .is_ok_and(|t| 1.05 * t > capture_s)
    }

    /// Size bounds: the extreme sizes over the corners of `interval ± u`, `load ± tol`,
    /// `speed ± tol` (load and speed clamped to the table), with
    /// `u = 2·1.2533·σ/√n + timing_tolerance_s` (≈ 95 % interval of the median of `n`
    /// intervals of per-pulse spread `σ`, plus the systematic timing uncertainty). A corner
    /// whose interval is below the detection limit contributes the detection limit.
    fn bounds(
        &self,
        kind: FaultKind,
        t: f32,
        spread: f32,
        used: usize,
    ) -> (Option<f32>, Option<f32>) {
        let c = &self.cfg;
        let n = used.max(1) as f32;
        let u = f64::from(2.0 * 1.2533 * spread / crate::num::sqrtf(n) + c.timing_tolerance_s);
        let axis = clamp_to;
        let (q, f) = (f64::from(c.load_n), f64::from(c.shaft_hz));
        let (tq, tf) = (f64::from(c.load_tolerance), f64::from(c.speed_tolerance));
        // The load's corners: the given range, or the load ± its tolerance.
        let (q_lo, q_hi) = match c.load_range_n {
            Some((a, b)) => (f64::from(a), f64::from(b)),
            None => (q * (1.0 - tq), q * (1.0 + tq)),
        };
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut take = |qq: f64, ff: f64, tt: f64, shorter: bool| {
            let size = match self.table.size_m(kind, qq, ff, tt) {
                Ok(s) => Some(s.size_m),
                Err(_) if shorter => self.table.detection_limit_m(kind, qq, ff).ok(),
                Err(_) => None,
            };
            if let Some(s) = size.filter(|s| s.is_finite()) {
                lo = lo.min(s);
                hi = hi.max(s);
            }
        };
        // Loads: both ends of the range and, for a range, the table's load nodes inside it
        // (at the light end of a wide range the element may not unload at all: that load
        // then says nothing, the lightest one that does bounds the size).
        let nodes = self
            .table
            .load_axis_n()
            .iter()
            .filter(|&x| c.load_range_n.is_some() && x > q_lo && x < q_hi);
        let ends = [q_lo, q_hi];
        for qq in ends.into_iter().chain(nodes) {
            let qq = axis(self.table.load_axis_n(), qq);
            for df in [-1.0, 1.0] {
                let ff = axis(self.table.speed_axis_hz(), f * (1.0 + df * tf));
                take(qq, ff, f64::from(t) - u, true);
                take(qq, ff, f64::from(t) + u, false);
            }
        }
        let fin = |x: f64| x.is_finite().then_some(x as f32);
        (fin(lo), fin(hi))
    }

    /// The paper's Step-4 size from the current median interval, for reference size `l0_m`
    /// (m) of the measured kind.
    pub fn step4_size_m(&self, l0_m: f64) -> Option<f64> {
        let e = self.estimate();
        step4_size_m(
            &self.table,
            e.kind?,
            f64::from(self.cfg.load_n),
            f64::from(self.cfg.shaft_hz),
            l0_m,
            f64::from(e.interval_s?),
        )
        .ok()
    }
}

/// Memory the estimator uses in turn: while the speed is searched ([`Config::speed_span`],
/// after the band is chosen) no pulse is captured; then the capture's envelope.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
enum Work<const PULSE: usize> {
    Speed(SpeedSearch),
    Capture([f32; PULSE]),
}

impl<const PULSE: usize> Work<PULSE> {
    /// Become an all-zero capture buffer, in place where it is one already.
    fn clear_capture(&mut self) {
        match self {
            Work::Capture(c) => c.fill(0.0),
            Work::Speed(_) => self.end_speed_search(),
        }
    }

    /// The end of a speed search: the memory becomes the capture buffer. Apart (and never
    /// inlined): the new variant is built on the stack (≈ 2 KB at `PULSE` 512), a frame only
    /// an estimator that searched pays, once.
    #[cold]
    #[inline(never)]
    fn end_speed_search(&mut self) {
        *self = Work::Capture([0.0; PULSE]);
    }
}

/// A triggered capture: while `end` is `None` it watches the envelope until `watch_end`
/// for its anchor (the impact: the largest value after the trigger); then `end` is its last
/// full-rate sample index. `len` is its length.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pending {
    watch_end: u64,
    anchor: u64,
    anchor_value: f32,
    valley: f32,
    end: Option<u64>,
    len: usize,
}

/// `x` clamped to the range of `axis`.
fn clamp_to(axis: crate::table::Axis<'_>, x: f64) -> f64 {
    let (lo, hi) = (axis.first().unwrap_or(x), axis.last().unwrap_or(x));
    crate::num::clamp64(x, lo.min(hi), hi.max(lo))
}

/// The pulse trigger for an envelope at `fs_hz` (the detection rate).
fn detection_trigger(
    cfg: &Config,
    fs_hz: f32,
    freqs: &Frequencies,
) -> Result<Trigger, ConfigError> {
    let bpf = freqs.bpfo_hz.max(freqs.bpfi_hz) as f32;
    let mut dcfg = DetectorConfig::new(fs_hz, bpf);
    dcfg.threshold_k = cfg.threshold_k;
    Trigger::new(dcfg).map_err(|_| ConfigError::BadParameter)
}

fn lookup_status(e: LookupError) -> Status {
    match e {
        LookupError::BelowDetectionLimit { .. } | LookupError::NonPositiveInterval => {
            Status::BelowDetectionLimit
        }
        LookupError::LoadOutOfRange { .. }
        | LookupError::SpeedOutOfRange { .. }
        | LookupError::SizeOutOfRange { .. }
        | LookupError::KindMissing(_) => Status::OutsideTable,
        LookupError::NonFinite => Status::InputProblem(InputProblem::NonFinite),
    }
}

/// Shaft speeds the estimator accepts, Hz: 1 mHz to 10 kHz (the table format's speed domain).
/// A subnormal speed used to be accepted and made the interval infinite (found by fuzzing).
pub const SPEED_RANGE_HZ: (f32, f32) = (1e-3, 1e4);

fn check_speed(shaft_hz: f32) -> Result<(), ConfigError> {
    if shaft_hz.is_finite() && shaft_hz >= SPEED_RANGE_HZ.0 && shaft_hz <= SPEED_RANGE_HZ.1 {
        Ok(())
    } else {
        Err(ConfigError::BadSpeed)
    }
}

fn check_load(load_n: f32) -> Result<(), ConfigError> {
    if load_n.is_finite() && load_n >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::BadLoad)
    }
}

#[cfg(test)]
mod tests;
