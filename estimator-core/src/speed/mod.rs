//! Shaft speed from the envelope spectrum, without a tachometer.
//!
//! Real rigs run off their nominal speed (on one public set by −10 to +7 %), and every
//! frequency the estimator tunes to (fault lines, refractory period, the table's speed axis)
//! scales with it. [`SpeedSearch`] refines a nominal speed from the same decimated envelope
//! stream that feeds [`crate::fault_kind::FaultAnalyzer`], and reports the speed it used and how
//! it found it ([`SpeedFix`]).
//!
//! # Method
//!
//! * **Candidates**: `C` shaft speeds evenly spaced over `nominal·(1 ± span)`
//!   (default ±[`DEFAULT_SPAN`], spacing `Δ = 2·span·nominal/(C−1)`).
//! * **Lines** ([`LINES`] = 8, in three families): outer `h·BPFO`, inner `h·BPFI`
//!   (`h = 1..=3`) and shaft `1×`, `2×`. For each line and each candidate one Goertzel bin
//!   at `ρ·f_k` (`ρ` the line's ratio to the shaft speed): `8·C` bins in all.
//!   The inner family uses the line centres, not the `±1×` shaft sidebands: an amplitude
//!   modulation `q(t) ≥ 0` has a mean at least as large as half its `1×` amplitude, so the
//!   centre line of an inner fault is never weaker than one of its sidebands, and the
//!   sidebands would cost 6 more lines (48 bins, 768 B).
//! * **Resolution**: each line has its own block length, chosen so that the candidate
//!   spacing at that line, `ρ·Δ`, is [`SPACING_BINS`] (0.45) of a bin: every line resolves
//!   the candidates equally, whatever its harmonic. A line whose block does not fit in the
//!   observation is not used (at 2 s: the `1×` shaft line needs 28 revolutions with the
//!   defaults, `28/ρ` for a line of ratio `ρ`). Blocks are Hann-windowed and repeated
//!   over the observation (powers summed incoherently).
//! * **Normalisation**: at the end of each block a line's `C` powers are divided by their
//!   lower quartile (the local noise floor: the neighbouring candidates *are* the
//!   neighbouring bins, at 0.45 bin spacing over `0.45·(C−1)` bins), capped at +40 dB, and
//!   accumulated. At the end every line's curve is divided by its median, so each line counts
//!   the same and a strong line of one family does not swamp another.
//! * **Decision**: per family, the mean of its lines' curves; the largest candidate,
//!   interpolated (parabola through the log scores of it and its neighbours). Its strength is
//!   its score over the median score of all candidates, dB. A family qualifies if its
//!   strength is at least [`SpeedConfig::min_strength_db`] (default 6 dB), its peak is not
//!   at an end of the span (the speed could lie beyond), and at least two of its lines
//!   reach [`SUPPORT_K`] at the peak (±1 candidate): one line alone, e.g. an
//!   electrical or other-shaft tone that happens to fall in a line's span, cannot move the
//!   speed. The strongest qualifying fault family wins (the shaft lines only if neither
//!   fault family qualifies: a 1×/2× pair may belong to another shaft); if another
//!   qualifying family disagrees
//!   by more than two candidate spacings, or none qualifies, the nominal speed is kept
//!   ([`SpeedSource::Nominal`], with the reason): never a confident wrong speed.
//!
//! # Cost (6205 ratios, `C` = 16; `docs/design.md`)
//!
//! Per fed envelope sample a box-car add; every `M`-th one (the internal decimation: the
//! rate `fs₂ = f_env/M` is at least [`OVERSAMPLING`] × the highest line at `+span`) the
//! mean removal and, for each line still running, its Hann weight (a rotating phasor) and
//! `C` Goertzel updates (3 flops each): `8·(3·16 + 8) ≈ 450` flops per internal sample.
//! Per input sample that is `450·fs₂/fs`: `fs₂` scales with the shaft speed, not with `D`
//! (`M` absorbs it). Callgrind (x86_64, bins SSE-vectorised), per input sample at 48 kHz and
//! `D` = 8 over a whole observation: 23 instructions at a 30 Hz shaft, 16 at 20 Hz, 8 at
//! 10 Hz, 5 at 4 Hz; half of it is the eight window phasors. Scalar Cortex-M4F estimate
//! (≈ 7 cycles per bin): ≈ 31, 21, 9, 3.5 cycles. Once the observation is complete
//! [`SpeedSearch::push`] returns at once. RAM: `size_of::<SpeedSearch<16>>()` = 2 400 B
//! (`C` = 12: 1 888 B), no heap, no statics; [`SpeedSearch::families`] puts ≈ 3·`C` floats
//! on the stack.

use crate::goertzel::{GoertzelError, Window};
use crate::kinematics::SPEED_RANGE_HZ;
use crate::kinematics::{Frequencies, Geometry};
use crate::stats::{median_sorted, sorted_copy};
use core::f64::consts::PI;
use core::fmt;

/// Lines per candidate: outer `h·BPFO`, inner `h·BPFI` (`h = 1..=3`), shaft `1×`, `2×`.
pub const LINES: usize = 8;
/// Default candidate count (the `C` of [`SpeedSearch`]).
pub const DEFAULT_CANDIDATES: usize = 16;
/// Fewest candidates accepted.
pub const MIN_CANDIDATES: usize = 8;
/// Most candidates accepted.
pub const MAX_CANDIDATES: usize = 128;
/// Default half-width of the searched speed range, as a fraction of the nominal speed:
/// 0.12, so that drifts of ±10 % still peak inside the span (a peak on its end candidate is
/// not trusted).
pub const DEFAULT_SPAN: f32 = 0.12;
/// Largest span (exclusive): from `(1 + s)/(1 − s) = 3/2` on, a line's second harmonic at
/// one speed could pass for its third at another.
pub const MAX_SPAN: f32 = 0.2;
/// Default observation length, s.
pub const DEFAULT_OBSERVE_S: f32 = 2.0;
/// Longest observation accepted, s.
pub const MAX_OBSERVE_S: f32 = 3600.0;
/// Default [`SpeedConfig::min_strength_db`], dB.
pub const DEFAULT_MIN_STRENGTH_DB: f32 = 6.0;
/// A line with `n` valid blocks supports a family's peak if its own curve reaches
/// `1 + SUPPORT_K/√n` times its median within ±1 candidate of the peak (7 dB for one block,
/// 3.5 dB for ten).
pub const SUPPORT_K: f32 = 4.0;
/// The internal rate is at least this multiple of the highest line frequency at `+span`.
pub const OVERSAMPLING: f32 = 2.5;
/// Candidate spacing at each line, in bins of that line's block (< 0.5).
pub const SPACING_BINS: f32 = 0.45;

/// Shortest block, internal samples.
const MIN_BLOCK: u32 = 16;
/// Input samples are clamped to ± this (keeps every power finite in `f32`).
const INPUT_LIMIT: f32 = 1e12;
/// Largest normalised power of one line in one block (+40 dB over its floor).
const RATIO_CAP: f32 = 1e4;
/// Largest fault-frequency ratio accepted (a bearing with ~180 elements).
const MAX_RATIO: f32 = 100.0;

const LINE_PLAN: [(Family, u8); LINES] = [
    (Family::Outer, 1),
    (Family::Outer, 2),
    (Family::Outer, 3),
    (Family::Inner, 1),
    (Family::Inner, 2),
    (Family::Inner, 3),
    (Family::Shaft, 1),
    (Family::Shaft, 2),
];

/// A family of envelope-spectrum lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum Family {
    /// `h·BPFO`, `h = 1..=3` (outer-race fault).
    Outer,
    /// `h·BPFI`, `h = 1..=3` (inner-race fault).
    Inner,
    /// `1×` and `2×` shaft (unbalance, misalignment, looseness).
    Shaft,
}

impl Family {
    /// All families, in the order of [`SpeedSearch::families`].
    pub const ALL: [Family; 3] = [Family::Outer, Family::Inner, Family::Shaft];

    fn source(self) -> SpeedSource {
        match self {
            Self::Outer => SpeedSource::OuterHarmonics,
            Self::Inner => SpeedSource::InnerHarmonics,
            Self::Shaft => SpeedSource::ShaftLines,
        }
    }
}

/// The bearing's fault frequencies per Hz of shaft speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultRatios {
    /// `BPFO / f_shaft`.
    pub bpfo: f32,
    /// `BPFI / f_shaft`.
    pub bpfi: f32,
}

impl FaultRatios {
    /// From a bearing geometry (its frequencies at 1 Hz).
    pub fn from_geometry(g: &Geometry) -> Self {
        Self::from_frequencies(&g.frequencies(1.0))
    }

    /// From the frequencies at any shaft speed (non-finite if that speed is 0; rejected by
    /// [`SpeedSearch::new`]).
    pub fn from_frequencies(f: &Frequencies) -> Self {
        Self {
            bpfo: (f.bpfo_hz / f.shaft_hz) as f32,
            bpfi: (f.bpfi_hz / f.shaft_hz) as f32,
        }
    }

    fn of(&self, family: Family) -> f32 {
        match family {
            Family::Outer => self.bpfo,
            Family::Inner => self.bpfi,
            Family::Shaft => 1.0,
        }
    }
}

/// What to search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedConfig {
    /// Nominal shaft speed, Hz (the centre of the search).
    pub nominal_hz: f32,
    /// Half-width of the search, fraction of the nominal speed, `(0, MAX_SPAN)` (default
    /// [`DEFAULT_SPAN`]).
    pub span: f32,
    /// Observation length, s (default [`DEFAULT_OBSERVE_S`]). Longer observations use more
    /// lines at low speed (a line of ratio `ρ` needs `0.45·(C−1)/(2·span·ρ)` revolutions)
    /// and average more blocks.
    pub observe_s: f32,
    /// A family's peak must stand this far above the median of its candidates, dB (default
    /// [`DEFAULT_MIN_STRENGTH_DB`]).
    pub min_strength_db: f32,
}

impl SpeedConfig {
    /// Defaults around `nominal_hz`.
    pub fn new(nominal_hz: f32) -> Self {
        Self {
            nominal_hz,
            span: DEFAULT_SPAN,
            observe_s: DEFAULT_OBSERVE_S,
            min_strength_db: DEFAULT_MIN_STRENGTH_DB,
        }
    }
}

/// Where the reported speed came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum SpeedSource {
    /// No family stood out (see [`SpeedFix::kept`]): the nominal speed is kept.
    Nominal,
    /// The outer-race harmonics `h·BPFO`.
    OuterHarmonics,
    /// The inner-race harmonics `h·BPFI`.
    InnerHarmonics,
    /// The `1×` and `2×` shaft lines.
    ShaftLines,
}

/// Why the nominal speed was kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum KeptBecause {
    /// No family has two lines with valid blocks (silent, flat or non-finite input).
    NoEvidence,
    /// No family reached the strength threshold with two supporting lines.
    Weak,
    /// The strongest family peaks on an end of the span: the speed may lie outside it.
    AtEdge,
    /// Two qualifying families disagree by more than two candidate spacings.
    Conflict,
}

/// The result of a completed observation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SpeedFix {
    /// The speed to use, Hz (the nominal one if `source` is [`SpeedSource::Nominal`]).
    pub shaft_hz: f32,
    /// How it was found.
    pub source: SpeedSource,
    /// The winning family's peak over the median of its candidates, dB; for
    /// [`SpeedSource::Nominal`], the strongest family's (0 if there was none).
    pub strength_db: f32,
    /// Why the nominal speed was kept (`None` if a family won).
    pub kept: Option<KeptBecause>,
}

/// One family's evidence (diagnostics; [`SpeedSearch::families`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyScore {
    /// The family.
    pub family: Family,
    /// Interpolated speed of its largest candidate, Hz.
    pub peak_hz: f32,
    /// Its score over the median of all candidates, dB.
    pub strength_db: f32,
    /// Lines with at least one valid block.
    pub lines_used: u8,
    /// Lines reaching [`SUPPORT_K`] at the peak (±1 candidate).
    pub lines_supporting: u8,
    /// The peak is on the first or last candidate.
    pub at_edge: bool,
}

/// Why a [`SpeedSearch`] could not be built (the variant names the bad parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SpeedError {
    /// `nominal_hz` is not finite or outside [`SPEED_RANGE_HZ`].
    NominalHz,
    /// `span` is not finite or outside `(0, MAX_SPAN)`.
    Span,
    /// `observe_s` is not finite or outside `(0, MAX_OBSERVE_S]`.
    ObserveS,
    /// `min_strength_db` is not finite or negative.
    MinStrengthDb,
    /// A fault-frequency ratio is not finite or outside `(0, 100]`.
    Ratios,
    /// The envelope rate is not finite and positive, or below [`OVERSAMPLING`] × the
    /// highest line at `+span`.
    EnvelopeRate,
    /// The candidate count `C` is outside `MIN_CANDIDATES..=MAX_CANDIDATES`.
    Candidates,
    /// No family has two lines whose block fits in the observation: lengthen
    /// `observe_s` (or widen `span`, or use fewer candidates).
    ObservationTooShort,
}

impl fmt::Display for SpeedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NominalHz => "nominal shaft speed must be finite, 1 mHz to 10 kHz",
            Self::Span => "speed search span must be finite, in (0, 0.2)",
            Self::ObserveS => "speed observation must be finite, in (0, 3600] s",
            Self::MinStrengthDb => "speed strength threshold must be finite and >= 0 dB",
            Self::Ratios => "fault-frequency ratios must be finite, in (0, 100]",
            Self::EnvelopeRate => "envelope rate too low for the speed search's highest line",
            Self::Candidates => "speed candidate count must be 8 to 128",
            Self::ObservationTooShort => {
                "speed observation too short: no family has two lines whose block fits"
            }
        })
    }
}

impl core::error::Error for SpeedError {}

impl From<GoertzelError> for SpeedError {
    fn from(_: GoertzelError) -> Self {
        // Windows are built with lengths >= MIN_BLOCK; kept for completeness.
        Self::ObservationTooShort
    }
}

mod search;
pub use search::SpeedSearch;

#[cfg(test)]
mod tests;
