//! Shaft speed from the envelope spectrum, without a tachometer.
//!
//! Real rigs run off their nominal speed (on one public set by −10 to +7 %), and every
//! frequency the estimator tunes to (fault lines, refractory period, the table's speed axis)
//! scales with it. [`SpeedSearch`] refines a nominal speed from the same decimated envelope
//! stream that feeds [`crate::fault::FaultAnalyzer`], and reports the speed it used and how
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
/// Shaft speeds accepted, Hz (the estimator's range).
pub const SPEED_RANGE_HZ: (f32, f32) = (1e-3, 1e4);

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

impl From<GoertzelError> for SpeedError {
    fn from(_: GoertzelError) -> Self {
        // Windows are built with lengths >= MIN_BLOCK; kept for completeness.
        Self::ObservationTooShort
    }
}

/// One line: a Goertzel bin per candidate, its block window and its accumulated curve.
#[derive(Debug, Clone, PartialEq)]
struct Line<const C: usize> {
    family: Family,
    coeff: [f32; C],
    s1: [f32; C],
    s2: [f32; C],
    /// Sum over valid blocks of the floor-normalised powers.
    curve: [f32; C],
    window: Window,
    /// Blocks to run (0: line not used), run, and valid (finite, non-silent).
    target: u16,
    done: u16,
    valid: u16,
}

impl<const C: usize> Line<C> {
    /// Fold the block's powers into the curve and restart the bins.
    fn close_block(&mut self) {
        let mut p = [0.0f32; C];
        let mut finite = true;
        let mut max = 0.0f32;
        for (((pk, &c), s1), s2) in p
            .iter_mut()
            .zip(self.coeff.iter())
            .zip(self.s1.iter_mut())
            .zip(self.s2.iter_mut())
        {
            let v = *s1 * *s1 + *s2 * *s2 - c * *s1 * *s2;
            finite &= v.is_finite();
            *pk = v.max(0.0);
            max = max.max(*pk);
            *s1 = 0.0;
            *s2 = 0.0;
        }
        self.done = self.done.saturating_add(1);
        if !finite || max <= 0.0 {
            return;
        }
        let mut buf = [0.0f32; C];
        let sorted = sorted_copy(&p, &mut buf);
        let quartile = sorted.get((C - 1) / 4).copied().unwrap_or(max);
        let floor = quartile.max(max / RATIO_CAP);
        for (acc, &pk) in self.curve.iter_mut().zip(p.iter()) {
            *acc += pk / floor;
        }
        self.valid = self.valid.saturating_add(1);
    }

    /// The level (over its median) a line's curve must reach to support a peak: `1 + 4/√n`
    /// for `n` valid blocks (the mean of `n` noise blocks fluctuates by about `1/√n`): 7 dB
    /// for one block, 3.5 dB for 10.
    fn support_ratio(&self) -> f32 {
        1.0 + SUPPORT_K / crate::num::sqrtf(f32::from(self.valid.max(1)))
    }

    /// The mean curve divided by its median, if the line has a valid block.
    fn normalised(&self) -> Option<[f32; C]> {
        if self.valid == 0 {
            return None;
        }
        let mut buf = [0.0f32; C];
        let m = median_sorted(sorted_copy(&self.curve, &mut buf))?;
        if !(m > 0.0 && m.is_finite()) {
            return None;
        }
        let mut c = self.curve;
        c.iter_mut().for_each(|v| *v /= m);
        Some(c)
    }
}

/// Streaming shaft-speed search over `C` candidate speeds (default 16), fed the decimated
/// envelope. See the module documentation for the method, cost and RAM.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedSearch<const C: usize = DEFAULT_CANDIDATES> {
    cfg: SpeedConfig,
    ratios: FaultRatios,
    env_fs_hz: f32,
    /// Internal box-car decimation and its running sum.
    decimation: u32,
    dec_sum: f32,
    dec_n: u32,
    /// Running mean (removed before the bins): cumulative for the first `1/alpha` samples,
    /// then exponential.
    mean: f32,
    mean_alpha: f32,
    mean_n: u32,
    lines: [Line<C>; LINES],
    fix: Option<SpeedFix>,
}

impl<const C: usize> SpeedSearch<C> {
    /// A search for `cfg`, fed an envelope sampled at `env_fs_hz` (the estimator's
    /// `fs / D`), for a bearing with fault-frequency ratios `ratios`.
    pub fn new(cfg: SpeedConfig, env_fs_hz: f32, ratios: FaultRatios) -> Result<Self, SpeedError> {
        if !(MIN_CANDIDATES..=MAX_CANDIDATES).contains(&C) {
            return Err(SpeedError::Candidates);
        }
        let f0 = cfg.nominal_hz;
        if !(f0.is_finite() && (SPEED_RANGE_HZ.0..=SPEED_RANGE_HZ.1).contains(&f0)) {
            return Err(SpeedError::NominalHz);
        }
        let s = cfg.span;
        if !(s.is_finite() && s > 0.0 && s < MAX_SPAN) {
            return Err(SpeedError::Span);
        }
        if !(cfg.observe_s.is_finite() && cfg.observe_s > 0.0 && cfg.observe_s <= MAX_OBSERVE_S) {
            return Err(SpeedError::ObserveS);
        }
        if !(cfg.min_strength_db.is_finite() && cfg.min_strength_db >= 0.0) {
            return Err(SpeedError::MinStrengthDb);
        }
        let ok_ratio = |r: f32| r.is_finite() && r > 0.0 && r <= MAX_RATIO;
        if !(ok_ratio(ratios.bpfo) && ok_ratio(ratios.bpfi)) {
            return Err(SpeedError::Ratios);
        }
        if !(env_fs_hz.is_finite() && env_fs_hz > 0.0) {
            return Err(SpeedError::EnvelopeRate);
        }
        let rho = |(family, h): (Family, u8)| f64::from(h) * f64::from(ratios.of(family));
        let rho_max = LINE_PLAN.iter().map(|&l| rho(l)).fold(0.0f64, f64::max);
        let (f0, s, fs_env) = (f64::from(f0), f64::from(s), f64::from(env_fs_hz));
        let f_max = rho_max * f0 * (1.0 + s);
        let m = libm::floor(fs_env / (f64::from(OVERSAMPLING) * f_max));
        if m.is_nan() || m < 1.0 {
            return Err(SpeedError::EnvelopeRate);
        }
        let decimation = m.min(f64::from(1u32 << 24)) as u32;
        let fs2 = fs_env / f64::from(decimation);
        let n_obs = libm::round(f64::from(cfg.observe_s) * fs2).min(f64::from(u32::MAX));
        let step = 2.0 * s * f0 / (C - 1) as f64;
        let idle = Line {
            family: Family::Outer,
            coeff: [0.0; C],
            s1: [0.0; C],
            s2: [0.0; C],
            curve: [0.0; C],
            window: Window::new(MIN_BLOCK, true)?,
            target: 0,
            done: 0,
            valid: 0,
        };
        let mut lines = [
            idle.clone(),
            idle.clone(),
            idle.clone(),
            idle.clone(),
            idle.clone(),
            idle.clone(),
            idle.clone(),
            idle,
        ];
        let mut usable = [0u8; 3];
        for (line, &plan) in lines.iter_mut().zip(LINE_PLAN.iter()) {
            let r = rho(plan);
            line.family = plan.0;
            for (k, c) in line.coeff.iter_mut().enumerate() {
                let f = r * (f0 * (1.0 - s) + step * k as f64);
                *c = (2.0 * libm::cos(2.0 * PI * f / fs2)) as f32;
            }
            let len = libm::floor(f64::from(SPACING_BINS) * fs2 / (r * step));
            if len >= f64::from(MIN_BLOCK) && len <= n_obs {
                let len = len as u32;
                line.window = Window::new(len, true)?;
                line.target = (n_obs as u32)
                    .checked_div(len)
                    .unwrap_or(0)
                    .min(u32::from(u16::MAX)) as u16;
                if let Some(u) = usable.get_mut(family_index(plan.0)) {
                    *u += 1;
                }
            }
        }
        if usable.iter().all(|&u| u < 2) {
            return Err(SpeedError::ObservationTooShort);
        }
        Ok(Self {
            cfg,
            ratios,
            env_fs_hz,
            decimation,
            dec_sum: 0.0,
            dec_n: 0,
            mean: 0.0,
            // High-pass corner ≈ f0/(8π): far below the lowest line (0.8·f0).
            mean_alpha: (f0 / (4.0 * fs2)).clamp(1e-7, 1.0) as f32,
            mean_n: 0,
            lines,
            fix: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SpeedConfig {
        &self.cfg
    }

    /// The fault-frequency ratios.
    pub fn ratios(&self) -> &FaultRatios {
        &self.ratios
    }

    /// The envelope rate it is fed at, Hz.
    pub fn envelope_rate_hz(&self) -> f32 {
        self.env_fs_hz
    }

    /// Internal box-car decimation of the fed envelope.
    pub fn decimation(&self) -> u32 {
        self.decimation
    }

    /// Candidate `k`'s shaft speed, Hz (`k < C`).
    pub fn candidate_hz(&self, k: usize) -> f32 {
        let (f0, s) = (self.cfg.nominal_hz, self.cfg.span);
        f0 * (1.0 - s + 2.0 * s * k as f32 / (C - 1) as f32)
    }

    /// Goertzel bins in use (lines whose block fits in the observation, times `C`).
    pub fn bins(&self) -> usize {
        self.lines.iter().filter(|l| l.target > 0).count() * C
    }

    /// Fed envelope samples until the observation is complete (from the start).
    pub fn observation_samples(&self) -> u64 {
        let longest = self
            .lines
            .iter()
            .map(|l| u64::from(l.target) * u64::from(l.window.len()))
            .max()
            .unwrap_or(0);
        longest * u64::from(self.decimation)
    }

    /// Forget everything and observe again (same configuration).
    pub fn restart(&mut self) {
        self.dec_sum = 0.0;
        self.dec_n = 0;
        self.mean = 0.0;
        self.mean_n = 0;
        for l in self.lines.iter_mut() {
            l.s1 = [0.0; C];
            l.s2 = [0.0; C];
            l.curve = [0.0; C];
            l.window.reset();
            l.done = 0;
            l.valid = 0;
        }
        self.fix = None;
    }

    /// Feed one envelope sample (the stream fed to `FaultAnalyzer::push`, at
    /// [`SpeedSearch::envelope_rate_hz`]). Non-finite samples are ignored; once the
    /// observation is complete this returns at once.
    #[inline]
    pub fn push(&mut self, e: f32) {
        if !e.is_finite() || self.fix.is_some() {
            return;
        }
        self.dec_sum += e.clamp(-INPUT_LIMIT, INPUT_LIMIT);
        self.dec_n += 1;
        if self.dec_n >= self.decimation {
            let x = self.dec_sum / self.dec_n as f32;
            self.dec_sum = 0.0;
            self.dec_n = 0;
            self.step(x);
        }
    }

    /// One internal-rate sample.
    fn step(&mut self, x: f32) {
        self.mean_n = self.mean_n.saturating_add(1);
        let alpha = (1.0 / self.mean_n as f32).max(self.mean_alpha);
        self.mean += alpha * (x - self.mean);
        let v0 = x - self.mean;
        let mut closed = false;
        for line in self.lines.iter_mut() {
            if line.done >= line.target {
                continue;
            }
            let (w, last) = line.window.advance();
            let v = w * v0;
            for ((&c, s1), s2) in line
                .coeff
                .iter()
                .zip(line.s1.iter_mut())
                .zip(line.s2.iter_mut())
            {
                let s = v + c * *s1 - *s2;
                *s2 = *s1;
                *s1 = s;
            }
            if last {
                line.close_block();
                closed = true;
            }
        }
        if closed && self.lines.iter().all(|l| l.done >= l.target) {
            self.fix = Some(self.decide());
        }
    }

    /// True once the observation is complete ([`SpeedSearch::fix`] is then `Some`).
    pub fn is_done(&self) -> bool {
        self.fix.is_some()
    }

    /// The result, once the observation is complete.
    pub fn fix(&self) -> Option<SpeedFix> {
        self.fix
    }

    /// Each family's evidence so far (outer, inner, shaft; `None` for a family with fewer
    /// than two lines holding a valid block).
    pub fn families(&self) -> [Option<FamilyScore>; 3] {
        Family::ALL.map(|f| self.family_score(f))
    }

    fn family_score(&self, family: Family) -> Option<FamilyScore> {
        let mut sum = [0.0f32; C];
        let mut used = 0u8;
        for c in self
            .lines
            .iter()
            .filter(|l| l.family == family)
            .filter_map(Line::normalised)
        {
            sum.iter_mut().zip(c.iter()).for_each(|(a, &v)| *a += v);
            used += 1;
        }
        if used < 2 {
            return None;
        }
        let (k, peak) =
            sum.iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f32::NEG_INFINITY),
                    |b, (k, v)| if v > b.1 { (k, v) } else { b },
                );
        let mut buf = [0.0f32; C];
        let median = median_sorted(sorted_copy(&sum, &mut buf))?;
        let strength_db = 10.0 * libm::log10f(peak / median);
        if !strength_db.is_finite() {
            return None;
        }
        let near = k.saturating_sub(1)..=(k + 1).min(C - 1);
        let lines_supporting = self
            .lines
            .iter()
            .filter(|l| l.family == family)
            .filter_map(|l| Some((l.normalised()?, l.support_ratio())))
            .filter(|(c, t)| {
                c.get(near.clone())
                    .is_some_and(|w| w.iter().any(|v| v >= t))
            })
            .count() as u8;
        let at_edge = k == 0 || k + 1 == C;
        let pos = k as f32 + if at_edge { 0.0 } else { vertex(&sum, k) };
        let (f0, s) = (self.cfg.nominal_hz, self.cfg.span);
        Some(FamilyScore {
            family,
            peak_hz: f0 * (1.0 - s + 2.0 * s * pos / (C - 1) as f32),
            strength_db,
            lines_used: used,
            lines_supporting,
            at_edge,
        })
    }

    fn decide(&self) -> SpeedFix {
        let scores = self.families();
        let qualifies = |f: &FamilyScore| {
            !f.at_edge && f.lines_supporting >= 2 && f.strength_db >= self.cfg.min_strength_db
        };
        let strongest = |pred: &dyn Fn(&FamilyScore) -> bool| {
            scores.iter().flatten().filter(|f| pred(f)).copied().fold(
                None,
                |b: Option<FamilyScore>, f| match b {
                    Some(b) if b.strength_db >= f.strength_db => Some(b),
                    _ => Some(f),
                },
            )
        };
        let nominal = |kept, strength_db| SpeedFix {
            shaft_hz: self.cfg.nominal_hz,
            source: SpeedSource::Nominal,
            strength_db,
            kept: Some(kept),
        };
        let Some(any) = strongest(&|_| true) else {
            return nominal(KeptBecause::NoEvidence, 0.0);
        };
        // Fault harmonics first: they are what the estimator tunes to, and a 1×/2× pair
        // could belong to another shaft. Shaft lines only when no fault family qualifies.
        let fault = |f: &FamilyScore| f.family != Family::Shaft && qualifies(f);
        let Some(win) = strongest(&fault).or_else(|| strongest(&qualifies)) else {
            let why = if any.at_edge && any.strength_db >= self.cfg.min_strength_db {
                KeptBecause::AtEdge
            } else {
                KeptBecause::Weak
            };
            return nominal(why, any.strength_db);
        };
        let spacing = 2.0 * self.cfg.span * self.cfg.nominal_hz / (C - 1) as f32;
        let conflict = scores
            .iter()
            .flatten()
            .filter(|f| qualifies(f))
            .any(|f| (f.peak_hz - win.peak_hz).abs() > 2.0 * spacing);
        if conflict {
            return nominal(KeptBecause::Conflict, win.strength_db);
        }
        SpeedFix {
            shaft_hz: win.peak_hz,
            source: win.family.source(),
            strength_db: win.strength_db,
            kept: None,
        }
    }
}

/// Offset of the peak of `y` near its maximum `k` (`0 < k < C−1`), candidates: vertex of the
/// least-squares parabola through the logs of the five values around it (three at the
/// second and last-but-one candidates), clamped to ±0.5. On a Hann main lobe sampled at
/// 0.45 bin the bias is below 0.011 candidate (0.005 for three points).
fn vertex(y: &[f32], k: usize) -> f32 {
    let ln = |j: usize| y.get(j).map(|&v| libm::logf(v));
    let off = if k >= 2 && k + 2 < y.len() {
        match (ln(k - 2), ln(k - 1), ln(k), ln(k + 1), ln(k + 2)) {
            (Some(a), Some(b), Some(c), Some(d), Some(e)) => {
                // Orthogonal polynomials on x = −2..2: slope Σxy/10, curvature Σ(x²−2)y/14.
                let slope = 2.0 * (e - a) + (d - b);
                let curv = 2.0 * (a + e) - (b + d) - 2.0 * c;
                if curv < 0.0 {
                    -0.7 * slope / curv
                } else {
                    0.0
                }
            }
            _ => 0.0,
        }
    } else {
        match (ln(k.wrapping_sub(1)), ln(k), ln(k + 1)) {
            (Some(a), Some(b), Some(c)) if a - 2.0 * b + c < 0.0 => {
                0.5 * (a - c) / (a - 2.0 * b + c)
            }
            _ => 0.0,
        }
    };
    if off.is_finite() {
        off.clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

fn family_index(f: Family) -> usize {
    match f {
        Family::Outer => 0,
        Family::Inner => 1,
        Family::Shaft => 2,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    use super::*;
    extern crate std;
    use core::f64::consts::PI;
    use std::println;

    /// CWRU / HIT-SM 6205: 9 balls, 7.94 mm, pitch 39.04 mm, 0°.
    fn ratios() -> FaultRatios {
        FaultRatios::from_geometry(&Geometry::new(9, 7.94e-3, 39.04e-3, 0.0).unwrap())
    }

    /// 51.2 kHz accelerometer, envelope every D = 8 samples.
    const ENV_FS: f64 = 51_200.0 / 8.0;

    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        /// Approximately normal (sum of 4 uniforms), unit variance.
        fn normal(&mut self) -> f64 {
            (0..4).map(|_| self.uniform()).sum::<f64>() * 3.0f64.sqrt() - 2.0 * 3.0f64.sqrt()
        }
    }

    /// A synthetic envelope at `ENV_FS`.
    #[derive(Clone, Copy)]
    struct Signal {
        /// True shaft speed, Hz.
        shaft_hz: f64,
        /// Impulse rate per Hz of shaft (BPFO or BPFI ratio; 0: no impulses).
        rate_ratio: f64,
        /// Peak of each decaying impulse (time constant 1 ms).
        pulse: f64,
        /// Depth of the 1× amplitude modulation of the impulses (inner race).
        modulation: f64,
        /// Timing jitter of each impulse, fraction of the period (uniform ±).
        jitter: f64,
        /// Amplitudes of the 1× and 2× shaft lines.
        shaft_lines: (f64, f64),
        /// A fixed tone (frequency Hz, amplitude), unrelated to the speed.
        tone: (f64, f64),
        /// Standard deviation of the white noise.
        noise: f64,
        seed: u64,
    }

    impl Signal {
        fn new(shaft_hz: f64, rate_ratio: f64) -> Self {
            Self {
                shaft_hz,
                rate_ratio,
                pulse: 0.5,
                modulation: 0.0,
                jitter: 0.005,
                shaft_lines: (0.0, 0.0),
                tone: (0.0, 0.0),
                noise: 0.2,
                seed: 7,
            }
        }

        /// Feed `seconds` of it to `s`.
        fn feed<const C: usize>(&self, s: &mut SpeedSearch<C>, seconds: f64) {
            let mut rng = Rng(self.seed);
            let rate = self.rate_ratio * self.shaft_hz;
            let period = if rate > 0.0 {
                1.0 / rate
            } else {
                f64::INFINITY
            };
            // Per-pulse jitter from a hash of the pulse index (deterministic, any order).
            let jit = |k: i64| {
                let mut h = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ self.seed;
                h ^= h >> 29;
                h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
                h ^= h >> 32;
                ((h >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * self.jitter * period
            };
            let n = (seconds * ENV_FS) as usize;
            for i in 0..n {
                let t = i as f64 / ENV_FS;
                let mut e = 1.0 + self.noise * rng.normal();
                if rate > 0.0 {
                    let k = libm::floor(t / period) as i64;
                    for j in [k - 1, k, k + 1] {
                        let t0 = j as f64 * period + jit(j);
                        let since = t - t0;
                        if since >= 0.0 {
                            let m =
                                1.0 + self.modulation * libm::cos(2.0 * PI * self.shaft_hz * t0);
                            e += self.pulse * m * libm::exp(-since / 1e-3);
                        }
                    }
                }
                let ph = 2.0 * PI * self.shaft_hz * t;
                e += self.shaft_lines.0 * libm::cos(ph + 0.3)
                    + self.shaft_lines.1 * libm::cos(2.0 * ph + 1.1)
                    + self.tone.1 * libm::cos(2.0 * PI * self.tone.0 * t);
                s.push(e as f32);
            }
        }
    }

    fn search(nominal: f32) -> SpeedSearch {
        SpeedSearch::new(SpeedConfig::new(nominal), ENV_FS as f32, ratios()).unwrap()
    }

    fn run(nominal: f32, sig: Signal) -> (SpeedFix, [Option<FamilyScore>; 3]) {
        run_q(nominal, sig, false)
    }

    fn run_q(nominal: f32, sig: Signal, quiet: bool) -> (SpeedFix, [Option<FamilyScore>; 3]) {
        run_cfg(SpeedConfig::new(nominal), sig, quiet)
    }

    fn run_cfg(cfg: SpeedConfig, sig: Signal, quiet: bool) -> (SpeedFix, [Option<FamilyScore>; 3]) {
        let nominal = cfg.nominal_hz;
        let mut s = SpeedSearch::<16>::new(cfg, ENV_FS as f32, ratios()).unwrap();
        let secs = s.observation_samples() as f64 / ENV_FS + 0.01;
        sig.feed(&mut s, secs);
        assert!(s.is_done(), "not done after {secs} s");
        let fix = s.fix().unwrap();
        if quiet {
            return (fix, s.families());
        }
        for l in s.lines.iter() {
            if let Some(c) = l.normalised() {
                let v: std::vec::Vec<std::string::String> = c
                    .iter()
                    .map(|x| std::format!("{:5.1}", 10.0 * x.log10()))
                    .collect();
                println!(
                    "  {:?} blocks {} len {}: {}",
                    l.family,
                    l.valid,
                    l.window.len(),
                    v.join(" ")
                );
            }
        }
        println!(
            "nominal {nominal} true {:.4}: {fix:?}\n  {:?}",
            sig.shaft_hz,
            s.families()
        );
        (fix, s.families())
    }

    fn rel(fix: &SpeedFix, truth: f64) -> f64 {
        (f64::from(fix.shaft_hz) - truth).abs() / truth
    }

    /// Seeds 1..=5 of `sig`; every fix from `source` within `tol` of the truth.
    fn check(nominal: f32, sig: Signal, source: SpeedSource, tol: f64) {
        for seed in 1..=5 {
            let (fix, _) = run(nominal, Signal { seed, ..sig });
            assert_eq!(fix.source, source, "seed {seed}: {fix:?}");
            assert!(rel(&fix, sig.shaft_hz) < tol, "seed {seed}: {fix:?}");
            assert!(fix.strength_db >= DEFAULT_MIN_STRENGTH_DB);
            assert_eq!(fix.kept, None);
        }
    }

    #[test]
    fn outer_race_six_percent_slow() {
        let truth = 20.0 * 0.94;
        let mut sig = Signal::new(truth, f64::from(ratios().bpfo));
        sig.shaft_lines = (0.1, 0.0);
        check(20.0, sig, SpeedSource::OuterHarmonics, 0.003);
    }

    #[test]
    fn inner_race_seven_percent_fast() {
        let truth = 20.0 * 1.07;
        let mut sig = Signal::new(truth, f64::from(ratios().bpfi));
        sig.modulation = 0.8;
        check(20.0, sig, SpeedSource::InnerHarmonics, 0.003);
    }

    #[test]
    fn exactly_nominal() {
        // A clearer signal than the other cases (noise 0.1, lines ≈ 15–20 dB): the error
        // scales with the noise (docs/design.md).
        let mut sig = Signal::new(20.0, f64::from(ratios().bpfo));
        sig.noise = 0.1;
        check(20.0, sig, SpeedSource::OuterHarmonics, 0.002);
    }

    #[test]
    fn shaft_lines_alone() {
        // 1× and 2× only (no fault), 4 % fast, at 10 Hz with a 6 s observation (the 1×
        // line needs 28 revolutions).
        let mut sig = Signal::new(10.4, 0.0);
        sig.shaft_lines = (0.05, 0.03);
        let mut cfg = SpeedConfig::new(10.0);
        cfg.observe_s = 6.0;
        let (fix, _) = run_cfg(cfg, sig, false);
        assert_eq!(fix.source, SpeedSource::ShaftLines);
        assert!(rel(&fix, 10.4) < 0.003, "{fix:?}");
        // With the default 2 s the shaft family has too few lines: nothing is claimed.
        let (fix, fam) = run(10.0, sig);
        assert_eq!(fix.source, SpeedSource::Nominal);
        assert!(fam[2].is_none());
    }

    #[test]
    fn one_tone_cannot_move_the_speed() {
        // A strong fixed tone inside the 2× shaft line's span (e.g. mains), nothing else:
        // one line of one family, so the nominal speed is kept.
        for seed in 1..=5 {
            let mut sig = Signal::new(20.0, 0.0);
            sig.tone = (42.7, 0.2);
            sig.seed = seed;
            let (fix, _) = run(20.0, sig);
            assert_eq!(fix.source, SpeedSource::Nominal, "seed {seed}");
            assert_eq!(fix.shaft_hz, 20.0);
        }
        // The same tone next to an outer-race fault does not disturb it.
        let mut sig = Signal::new(19.0, f64::from(ratios().bpfo));
        sig.tone = (42.7, 0.2);
        check(20.0, sig, SpeedSource::OuterHarmonics, 0.003);
    }

    #[test]
    fn garbage_input_does_not_panic() {
        let mut s = search(20.0);
        let mut rng = Rng(11);
        let specials = [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MAX,
            -f32::MAX,
            0.0,
            1e30,
            -1e-30,
        ];
        let n = 2 * s.observation_samples() as usize;
        for i in 0..n {
            let e = if i % 7 == 0 {
                specials[(rng.uniform() * specials.len() as f64) as usize % specials.len()]
            } else {
                (rng.normal() * 1e20) as f32
            };
            s.push(e);
        }
        let fix = s.fix().unwrap();
        assert!(fix.shaft_hz.is_finite());
        assert_eq!(fix.source, SpeedSource::Nominal, "{fix:?}");
        // A silent stream: no evidence at all.
        let mut s = search(20.0);
        for _ in 0..s.observation_samples() {
            s.push(0.0);
        }
        assert_eq!(s.fix().unwrap().kept, Some(KeptBecause::NoEvidence));
        // Restart observes again.
        s.restart();
        assert!(!s.is_done());
        let secs = s.observation_samples() as f64 / ENV_FS + 0.01;
        Signal::new(20.0, f64::from(ratios().bpfo)).feed(&mut s, secs);
        assert_eq!(s.fix().unwrap().source, SpeedSource::OuterHarmonics);
    }

    #[test]
    fn pure_noise_keeps_nominal() {
        for seed in 1..=20 {
            let mut sig = Signal::new(20.0, 0.0);
            sig.seed = seed;
            let (fix, _) = run(20.0, sig);
            assert_eq!(fix.source, SpeedSource::Nominal, "seed {seed}");
            assert_eq!(fix.shaft_hz, 20.0);
            assert_eq!(fix.kept, Some(KeptBecause::Weak));
        }
    }

    #[test]
    fn bad_config_is_a_typed_error() {
        let r = ratios();
        let fs = ENV_FS as f32;
        let with = |f: &dyn Fn(&mut SpeedConfig)| {
            let mut c = SpeedConfig::new(20.0);
            f(&mut c);
            SpeedSearch::<16>::new(c, fs, r).err()
        };
        assert_eq!(
            with(&|c| c.nominal_hz = f32::NAN),
            Some(SpeedError::NominalHz)
        );
        assert_eq!(with(&|c| c.nominal_hz = 0.0), Some(SpeedError::NominalHz));
        assert_eq!(with(&|c| c.nominal_hz = -5.0), Some(SpeedError::NominalHz));
        assert_eq!(with(&|c| c.span = 1.0), Some(SpeedError::Span));
        assert_eq!(with(&|c| c.span = 0.25), Some(SpeedError::Span));
        assert_eq!(with(&|c| c.span = 0.0), Some(SpeedError::Span));
        assert_eq!(with(&|c| c.span = f32::NAN), Some(SpeedError::Span));
        assert_eq!(with(&|c| c.observe_s = 0.0), Some(SpeedError::ObserveS));
        assert_eq!(
            with(&|c| c.observe_s = f32::INFINITY),
            Some(SpeedError::ObserveS)
        );
        assert_eq!(
            with(&|c| c.min_strength_db = f32::NAN),
            Some(SpeedError::MinStrengthDb)
        );
        assert_eq!(
            with(&|c| c.observe_s = 0.05),
            Some(SpeedError::ObservationTooShort)
        );
        let c = SpeedConfig::new(20.0);
        let bad = FaultRatios {
            bpfo: f32::NAN,
            bpfi: 5.4,
        };
        assert_eq!(
            SpeedSearch::<16>::new(c, fs, bad).err(),
            Some(SpeedError::Ratios)
        );
        let zero = FaultRatios::from_frequencies(
            &Geometry::new(9, 7.94e-3, 39.04e-3, 0.0)
                .unwrap()
                .frequencies(0.0),
        );
        assert_eq!(
            SpeedSearch::<16>::new(c, fs, zero).err(),
            Some(SpeedError::Ratios)
        );
        assert_eq!(
            SpeedSearch::<16>::new(c, 0.0, r).err(),
            Some(SpeedError::EnvelopeRate)
        );
        assert_eq!(
            SpeedSearch::<16>::new(c, f32::NAN, r).err(),
            Some(SpeedError::EnvelopeRate)
        );
        assert_eq!(
            SpeedSearch::<16>::new(c, 500.0, r).err(),
            Some(SpeedError::EnvelopeRate)
        );
        assert_eq!(
            SpeedSearch::<4>::new(c, fs, r).err(),
            Some(SpeedError::Candidates)
        );
    }

    #[test]
    #[ignore]
    fn explore() {
        let bpfo = f64::from(ratios().bpfo);
        let bpfi = f64::from(ratios().bpfi);
        let observe: f32 = std::env::var("OBSERVE")
            .map(|v| v.parse().unwrap())
            .unwrap_or(2.0);
        for (name, ratio, m, noise) in [
            ("outer", bpfo, 0.0, 0.3),
            ("outer", bpfo, 0.0, 0.2),
            ("inner", bpfi, 0.8, 0.3),
            ("inner", bpfi, 0.8, 0.2),
            ("noise", 0.0, 0.0, 0.3),
        ] {
            for factor in [0.90, 0.94, 1.0, 1.03, 1.07, 1.10] {
                let truth = 20.0 * factor;
                let mut errs = std::vec::Vec::new();
                let mut srcs = [0usize; 4];
                for seed in 1..=20 {
                    let mut sig = Signal::new(truth, ratio);
                    sig.modulation = m;
                    sig.noise = noise;
                    sig.seed = seed;
                    let mut cfg = SpeedConfig::new(20.0);
                    cfg.observe_s = observe;
                    let (fix, _) = run_cfg(cfg, sig, true);
                    srcs[fix.source as usize] += 1;
                    if fix.source != SpeedSource::Nominal {
                        errs.push(100.0 * (f64::from(fix.shaft_hz) / truth - 1.0));
                    }
                }
                let max = errs.iter().fold(0.0f64, |a, &e| a.max(e.abs()));
                let rms =
                    (errs.iter().map(|e| e * e).sum::<f64>() / errs.len().max(1) as f64).sqrt();
                println!("{name} noise {noise} x{factor}: nominal/outer/inner/shaft {srcs:?}  err rms {rms:.3} % max {max:.3} %");
            }
        }
    }

    #[test]
    fn sizes_and_cost() {
        let s = search(20.0);
        println!(
            "size_of SpeedSearch<16> {} B, <12> {} B; decimation {} (internal {:.0} Hz), {} bins, observation {} envelope samples",
            core::mem::size_of::<SpeedSearch<16>>(),
            core::mem::size_of::<SpeedSearch<12>>(),
            s.decimation(),
            ENV_FS / f64::from(s.decimation()),
            s.bins(),
            s.observation_samples(),
        );
    }
}
