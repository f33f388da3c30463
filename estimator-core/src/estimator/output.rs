//! What the estimator reports: an [`Estimate`] with its [`Status`] and [`Counters`], and the
//! paper's Step 4 size for comparison ([`step4_size_m`]).

use crate::fault_kind::Evidence;
use crate::speed::SpeedFix;
use crate::table::{FaultKind, LookupError, Table};

/// What is wrong with the input signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum InputProblem {
    /// More than 1 % of the recent samples (the last 0.5–1 s, see
    /// [`HEALTH_WINDOW_S`](super::HEALTH_WINDOW_S)) were NaN or infinite.
    NonFinite,
    /// More than 1 % of the recent samples (as for `NonFinite`) were at or above the clip
    /// level.
    Clipping,
    /// The last [`Config::silent_s`](super::Config::silent_s) seconds of finite samples all had the same value: the
    /// sensor is disconnected, unpowered or stuck (checked after `NonFinite` and `Clipping`:
    /// a channel stuck at the rail is `Clipping`).
    Silent,
}

/// State of the estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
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
    /// per-pulse spread exceeds [`Config::max_interval_cv`](super::Config::max_interval_cv) of their median. The pairs mix
    /// the dual impulse with ringing or resonance peaks (or the dual impulse is not
    /// resolved and only ringing is paired), so the median is no size. `interval_s` and
    /// `interval_spread_s` are given, `size_m` is not.
    Inconsistent,
    /// The pulse capture cannot hold the dual-impulse interval of the table's largest size
    /// at this speed (its arc-length bound `1.1·L/v` is longer than the capture's room before
    /// the impact, [`Estimator::max_interval_s`](super::Estimator::max_interval_s)): a fault that large would have its entry outside the capture, and another
    /// event would pass for it, giving a size far too small (−75 % seen on model recordings
    /// at 48 kHz and 1.5 Hz with a 256-sample capture; −68 % with the impact-aligned
    /// template in a 512-sample one). So no size is reported, as soon as the kind is known.
    /// The capture is a long one already (cells of [`LONG_CAPTURE`](super::LONG_CAPTURE)
    /// samples, [`crate::long_capture`]) and still too short: use a longer capture or a lower
    /// sample rate.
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
    /// The interval history would give a size (`size_m` and its bounds are that size, as
    /// information), but its newest interval is older than the freshness bound
    /// ([`Config::max_evidence_age_periods`](super::Config::max_evidence_age_periods) fault
    /// periods; [`Estimate::evidence_age_s`] is its age): no pulse was timed since, e.g. the
    /// sensor's gain dropped, the mount loosened or the fault stopped showing, so the size
    /// is not a reading of the present.
    Stale,
    /// The median interval is shorter than the band in use resolves
    /// ([`resolution_s`](super::resolution_s): [`RESOLUTION_PER_INVERSE_BAND`](super::RESOLUTION_PER_INVERSE_BAND)
    /// inverse band widths, at least [`MIN_RESOLVED_SAMPLES`](super::MIN_RESOLVED_SAMPLES)):
    /// the two events would merge into one envelope bump, so what was paired may be the
    /// impact's own rise or ringing. `size_high_m` is an upper bound (the size whose
    /// interval is the resolution); no size is given.
    BelowResolution,
    /// The band in use does not time the entry for this fault: its lower edge completes fewer
    /// than [`MIN_BAND_CYCLES`](super::MIN_BAND_CYCLES) cycles while the element rolls
    /// compressed inside the spall (`L/v − T` for the size read), so the entry's envelope
    /// rises with the whole unloading and reads early (model recordings: the interval up to
    /// 1.7 inverse band widths too long). The bounds cover an entry that early; no size is given.
    BandLimited,
    /// The entry is weak (its prominence in the impact-aligned average below
    /// [`WEAK_ENTRY`](super::WEAK_ENTRY) of the impact) and the interval, read as an arc
    /// length `v·T`, is shorter than [`WEAK_ENTRY_ARC`](super::WEAK_ENTRY_ARC) of the
    /// table's detection limit at this load and speed: a
    /// pit too small to unload the element shows events where the element starts to drop in
    /// and where it leaves at about that spacing, so the pair may not be a loss and regain
    /// of contact. `size_high_m` is an upper bound (the size the interval reads as a dual
    /// impulse); no size is given.
    WeakEntry,
    /// The estimator has no configuration yet ([`Estimator::EMPTY`](super::Estimator::EMPTY)
    /// before [`Estimator::configure`](super::Estimator::configure), or after a rejected one
    /// on an empty estimator): it processes nothing and counts nothing.
    NotConfigured,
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
    /// `capture_too_short`, `unpaired`, `ambiguous`, `stale`, `below_resolution`,
    /// `band_limited`, `weak_entry`, `not_configured`.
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
            Status::Stale => "stale",
            Status::BelowResolution => "below_resolution",
            Status::BandLimited => "band_limited",
            Status::WeakEntry => "weak_entry",
            Status::NotConfigured => "not_configured",
        }
    }
}

/// Sample counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Counters {
    /// Samples received.
    pub samples: u64,
    /// Non-finite samples (each replaced by the previous finite sample, so that time runs on;
    /// lifetime total: the input check reads a recent window).
    pub nonfinite_samples: u64,
    /// Samples at or above the clip level (still processed; lifetime total).
    pub clipped_samples: u64,
    /// Samples exactly equal to the previous one, substitutes for non-finite samples included
    /// (a silent or stuck input makes this ≈ `samples`).
    pub flat_samples: u64,
    /// Pulses the trigger fired on (every one: those whose capture was lost count too).
    pub pulses: u32,
    /// Of those, the ones that gave no interval: no admissible second impulse, or a capture
    /// lost (the ring no longer held it, or the speed search had the capture memory).
    pub unpaired_pulses: u32,
    /// Length of the current run of flat samples (equal to the previous sample, substitutes
    /// included); `0` after any change.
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
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Estimate {
    /// The fault kind measured (selected, or decided from the spectrum).
    pub kind: Option<FaultKind>,
    /// Median dual-impulse interval at the current speed, s.
    pub interval_s: Option<f32>,
    /// `1.4826·MAD` of the intervals, s.
    pub interval_spread_s: Option<f32>,
    /// Fault size, m.
    pub size_m: Option<f32>,
    /// Lower size bound, m: see [`Estimator::estimate`](super::Estimator::estimate) (interval, load and speed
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
    /// Demodulation band `(low, high)`, Hz, once chosen: the band pulses are detected in.
    pub band_hz: Option<(f32, f32)>,
    /// The band the captured passages are timed in, Hz ([`Config::timing_band`](super::Config::timing_band)):
    /// the demodulation band where no other is used.
    pub timing_band_hz: Option<(f32, f32)>,
    /// Counters.
    pub counters: Counters,
    /// Why the table could not invert the interval (e.g. which axis is out of range), when
    /// the status is `OutsideTable` or `BelowDetectionLimit` because of a lookup error.
    pub lookup_error: Option<LookupError>,
    /// Shaft speed in use, Hz (the given one, or the one refined from the signal).
    pub shaft_hz: f32,
    /// How the speed was refined ([`Config::speed_span`](super::Config::speed_span)), once the search is complete.
    pub speed_fix: Option<SpeedFix>,
    /// With [`Config::load_range_n`](super::Config::load_range_n): the size at the low and at the high end of the load
    /// range (clamped to the table's load axis), m.
    pub size_range_m: Option<(f32, f32)>,
    /// Age of the evidence, s of stream: the time since the last capture that gave an
    /// interval to the history (`None` before the first, and after the history was
    /// segmented by a load change). `ok` needs it below the freshness bound
    /// ([`Config::max_evidence_age_periods`](super::Config::max_evidence_age_periods)),
    /// else [`Status::Stale`].
    pub evidence_age_s: Option<f32>,
    /// The entry's prominence in the impact-aligned average of the captures, a fraction of the
    /// impact (`None` until the average shows an entry; [`Status::WeakEntry`]).
    pub entry_prominence: Option<f32>,
    /// Signal samples per captured value: 1 where the pulses are captured at the full rate,
    /// more in a long capture (intervals longer than `PULSE` samples hold; the events are
    /// timed to a cell, and the bounds widen by half of one: [`crate::long_capture`]).
    pub capture_cell_samples: u32,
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
