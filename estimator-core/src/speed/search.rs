//! The streaming search itself: one Goertzel bin per line and candidate, block by block,
//! and the decision over the families (the method of the [module documentation](super)).

use super::*;

/// One line: a Goertzel bin per candidate, its block window and its accumulated curve.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Line<const C: usize> {
    pub(super) family: Family,
    coeff: [f32; C],
    s1: [f32; C],
    s2: [f32; C],
    /// Sum over valid blocks of the floor-normalised powers.
    curve: [f32; C],
    pub(super) window: Window,
    /// Blocks to run (0: line not used), run, and valid (finite, non-silent).
    target: u16,
    done: u16,
    pub(super) valid: u16,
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
    pub(super) fn normalised(&self) -> Option<[f32; C]> {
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
    pub(super) lines: [Line<C>; LINES],
    fix: Option<SpeedFix>,
}

/// The estimator's search (the default `C`), reached through entry points that are not
/// generic and not inlined: they are compiled once, in this crate, whatever capacities the
/// estimator is built with, so a firmware build optimises the search for size (it runs for
/// the first seconds only) while the estimator's generic hot path is optimised for speed
/// (`firmware/Cargo.toml`).
impl SpeedSearch<DEFAULT_CANDIDATES> {
    /// [`SpeedSearch::new`].
    #[inline(never)]
    pub(crate) fn start(
        cfg: SpeedConfig,
        env_fs_hz: f32,
        ratios: FaultRatios,
    ) -> Result<Self, SpeedError> {
        Self::new(cfg, env_fs_hz, ratios)
    }

    /// [`SpeedSearch::push`].
    #[inline(never)]
    pub(crate) fn feed(&mut self, e: f32) {
        self.push(e);
    }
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

    /// One internal-rate sample. Not inlined: `push` is, at every envelope sample, and
    /// this runs once per decimation (one copy in flash, out of the hot loop).
    #[inline(never)]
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
