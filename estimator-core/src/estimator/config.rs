//! The estimator's settings, [`Config`] with its defaults, and why a setting is refused,
//! [`ConfigError`].

use crate::biquad::DesignError;
use crate::envelope::EnvelopeError;
use crate::fault_kind::{FaultError, DEFAULT_SNR_THRESHOLD_DB};
use crate::impulse::DetectorError;
use crate::impulse::Locate;
use crate::kurtosis::BankError;
use crate::table::FaultKind;
use core::fmt;

/// Default [`Config::max_decimation`]: largest envelope decimation for detection.
pub const MAX_DECIMATION: u32 = 8;
/// Default systematic timing uncertainty of the envelope-peak interval, s: the largest
/// |envelope-peak interval − event interval| seen on model recordings (`tests/tests/
/// estimator_e2e.rs`: −25…+24 µs, largest for intervals below 1 ms where the two ringing
/// responses overlap; docs/model.md §6 quotes ≤ 40 µs for the reference model).
pub const DEFAULT_TIMING_TOLERANCE_S: f32 = 30e-6;
/// Fraction of the samples that may be non-finite or clipped before the input is flagged.
pub const INPUT_PROBLEM_FRACTION: f32 = 0.01;
/// Default [`Config::max_interval_cv`]: largest per-pulse spread of the kept intervals
/// relative to their median for which a size is reported.
pub const DEFAULT_MAX_INTERVAL_CV: f32 = 0.15;
/// Default [`Config::max_evidence_age_periods`]: a size is `ok` only while its newest interval
/// is younger than 32 periods of the slower fault frequency (BPFO), 4 × the default
/// [`Config::min_pulses`]. Every fault period brings a pulse, so in 32 periods a working
/// detector times many (at 0 dB in-band SNR still most); the same span without a single
/// pulse is what [`Status::NoFaultFound`](super::Status::NoFaultFound) already reads as no
/// fault. NU1007 at 3 Hz (BPFO ≈ 20 Hz): 1.6 s, so an estimate read every second turns
/// `stale` within about two reads of the last pulse.
pub const DEFAULT_MAX_EVIDENCE_AGE_PERIODS: f32 = 32.0;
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

/// Which band each captured passage is timed in ([`Config::timing_band`]): pulses are
/// detected in the demodulation band ([`BandSelect`]), and timed in this one, band-passed
/// after capture from the raw samples ([`crate::capture::TimingRing`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimingBand {
    /// With a raw ring (`TIMING ≥ PULSE`), the band the captures' own evidence asks for: the
    /// demodulation band while it times the fault; where the interval history would be read
    /// [`Status::BandLimited`](super::Status::BandLimited) (the band's lower edge completes
    /// too few cycles over the unloading `L/v − T`), the lowest band of the bank's grid whose
    /// lower edge completes [`MIN_BAND_CYCLES`](super::MIN_BAND_CYCLES) over it (the grid's
    /// highest where none does), dropped for the demodulation band for good where its
    /// average shows the impact within 5× of its floor
    /// ([`MAX_TIMING_FLOOR`](super::MAX_TIMING_FLOOR)). Without a raw ring the demodulation
    /// band. Why: the entry (the loss of compression, the sharp end of a smooth unloading)
    /// is timed without bias only by a band whose lower edge completes cycles over the
    /// unloading, and the kurtogram, under noise, picks the low band of the seat modes
    /// (docs/design.md, "Detection and timing apart").
    Auto,
    /// The demodulation band (one band for both).
    Detection,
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
    /// whole range (instead of `load_n ± load_tolerance`), and [`Estimate::size_range_m`](super::Estimate::size_range_m)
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
    /// The band the captured passages are timed in (default [`TimingBand::Auto`]).
    pub timing_band: TimingBand,
    /// Band-selection learning window, s (default 1 s).
    pub learning_s: f32,
    /// Intervals needed before a size is reported (default 8; at most the history length
    /// `HIST`).
    pub min_pulses: usize,
    /// |sample| at or above this counts as clipped (default `None`).
    pub clip_level: Option<f32>,
    /// Fault-kind decision threshold, dB (default 6).
    pub snr_threshold_db: f32,
    /// Pulse trigger at `level + k·spread` (default 8).
    pub threshold_k: f32,
    /// Minimum separation of the two impulses, s (default 0.15 ms). Where the band resolves
    /// finer (1.5/B, at least 3 samples) the entry is searched down to that: a loss of
    /// compression closer to the impact is timed, not the element's entering the spall.
    pub min_gap_s: f32,
    /// Intervals farther than `outlier_k·MAD` from the median are rejected (default 3).
    pub outlier_k: f32,
    /// Which feature of each impulse is timed (default [`Locate::Peak`]; a
    /// [`Locate::Rise`]'s `fraction` must lie in `(0, 1)`).
    pub locate: Locate,
    /// Relative uncertainty of the supplied load, for the size bounds (default 0.05).
    pub load_tolerance: f32,
    /// Relative uncertainty of the supplied speed, for the size bounds (default 0.005).
    pub speed_tolerance: f32,
    /// Systematic uncertainty of the interval extraction, s, for the size bounds
    /// (default [`DEFAULT_TIMING_TOLERANCE_S`]).
    pub timing_tolerance_s: f32,
    /// Report [`InputProblem::Silent`](super::InputProblem::Silent) once the last `silent_s` seconds of finite samples
    /// were all bit-identical (default `None`: off, a flat stream stays `Measuring`;
    /// [`DEFAULT_SILENT_S`] is the recommended value, which the firmware harness uses).
    pub silent_s: Option<f32>,
    /// Largest `interval_spread_s / interval_s` (per-pulse coefficient of variation of the
    /// kept intervals) for which a size is reported; above it the status is
    /// [`Status::Inconsistent`](super::Status::Inconsistent) (default [`DEFAULT_MAX_INTERVAL_CV`]).
    pub max_interval_cv: f32,
    /// Largest envelope decimation for pulse detection and the envelope spectrum (default
    /// [`MAX_DECIMATION`]; `1` evaluates the envelope at every sample, which only costs
    /// more). See [`ENVELOPE_OVERSAMPLING`](super::ENVELOPE_OVERSAMPLING).
    pub max_decimation: u32,
    /// Freshness bound, in periods of the slower fault frequency (BPFO) at the current
    /// speed: a size is [`Status::Ok`](super::Status::Ok) only while
    /// [`Estimate::evidence_age_s`](super::Estimate::evidence_age_s) is below
    /// `max_evidence_age_periods / BPFO`; older evidence is
    /// [`Status::Stale`](super::Status::Stale) (default
    /// [`DEFAULT_MAX_EVIDENCE_AGE_PERIODS`]).
    pub max_evidence_age_periods: f32,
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
            timing_band: TimingBand::Auto,
            learning_s: 1.0,
            min_pulses: 8,
            clip_level: None,
            snr_threshold_db: DEFAULT_SNR_THRESHOLD_DB,
            threshold_k: 8.0,
            min_gap_s: 0.15e-3,
            outlier_k: 3.0,
            locate: Locate::PeakLessRise { fraction: 0.5 },
            load_tolerance: 0.05,
            speed_tolerance: 0.005,
            timing_tolerance_s: DEFAULT_TIMING_TOLERANCE_S,
            silent_s: Some(DEFAULT_SILENT_S),
            max_interval_cv: DEFAULT_MAX_INTERVAL_CV,
            max_decimation: MAX_DECIMATION,
            max_evidence_age_periods: DEFAULT_MAX_EVIDENCE_AGE_PERIODS,
        }
    }
}

/// Why an estimator could not be built (or a setter refused).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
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
    /// The [`Config`] field named is outside its range (see the field's documentation):
    /// `learning_s`, `snr_threshold_db`, `threshold_k`, `outlier_k`, `min_gap_s`,
    /// `min_pulses`, `clip_level`, `load_tolerance`, `speed_tolerance`,
    /// `timing_tolerance_s`, `silent_s`, `max_interval_cv`, `max_decimation`,
    /// `speed_span`, `locate` or `max_evidence_age_periods`.
    BadParameter(&'static str),
    /// The pulse trigger could not be set up from the configuration.
    Detector(DetectorError),
    /// The detection envelope's Hilbert filter could not be designed.
    Envelope(EnvelopeError),
    /// The band bank of the automatic band selection could not be set up.
    BandBank(BankError),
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
            Self::BadBand(_) => f.write_str("the fixed band cannot be designed"),
            Self::BadParameter(name) => write!(f, "`{name}` is out of range"),
            Self::Detector(_) => f.write_str("the pulse trigger cannot be set up"),
            Self::Envelope(_) => f.write_str("the detection envelope cannot be designed"),
            Self::BandBank(_) => f.write_str("the band selection cannot be set up"),
            Self::BadCapacity => f.write_str("pulse capacity must be >= 64 and history >= 4"),
            Self::KindNotInTable(k) => write!(f, "table has no {k}-ring values"),
            Self::WrongBearing => f.write_str("table is for another bearing"),
        }
    }
}

impl core::error::Error for ConfigError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::BadBand(e) => Some(e),
            Self::Detector(e) => Some(e),
            Self::Envelope(e) => Some(e),
            Self::BandBank(e) => Some(e),
            _ => None,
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
