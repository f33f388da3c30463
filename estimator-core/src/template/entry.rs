//! The search for the entry event in the impact-aligned average
//! ([`ImpactTemplate::entry`](super::ImpactTemplate::entry)) and the timing of one capture's
//! entry near it ([`entry_near`]): the search's thresholds, its settings and its answer
//! ([`Entry`]). The average itself, and why the entry is searched there: the parent module.

/// The smallest prominence of an entry in the template relative to the impact (which is 1):
/// an entry bump below 2 % of the impact is not told from the impact's own skirt.
pub const MIN_ENTRY_PROMINENCE: f32 = 0.02;
/// An entry's prominence must exceed this many noise-σ of the template's floor.
pub const ENTRY_SIGNIFICANCE: f32 = 5.0;
/// A second candidate with at least this fraction of the best one's prominence, at a
/// different distance, makes the template ambiguous.
pub const AMBIGUITY_RATIO: f32 = 0.7;
/// Before an entry candidate (over as far back as it is from the impact) the template must
/// come down to within this fraction of the candidate's height above the floor.
pub const RISE_FROM_FLOOR: f32 = 0.5;
/// An event on the tail of the most prominent entry candidate, between it and the impact,
/// with at least this fraction of its prominence is the loss of compression, and the
/// candidate the element's entering the spall.
pub const LOSS_ON_TAIL: f32 = 0.5;
/// Candidates kept by [`ImpactTemplate::entry`](super::ImpactTemplate::entry).
const TOP: usize = 6;

/// The entry search settings, in samples at the capture rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntrySearch {
    /// Smallest admissible gap between entry and impact, samples.
    pub min_gap: f32,
    /// Largest admissible gap, samples.
    pub max_gap: f32,
    /// Captures needed before the template is searched.
    pub min_count: u32,
    /// Two candidates closer than this (samples) are the same event.
    pub resolution: f32,
}

/// What the template says about the entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Entry {
    /// Fewer than [`EntrySearch::min_count`] captures so far.
    NotReady,
    /// No maximum before the impact stands out of the template's noise floor.
    NotFound,
    /// Two candidates of similar prominence at different gaps (samples).
    Ambiguous {
        /// Gap of the most prominent candidate, samples.
        best: f32,
        /// Gap of the runner-up, samples.
        second: f32,
    },
    /// The entry, `gap` samples before the impact.
    Found {
        /// Impact time − entry time, samples (refined to a fraction of a sample).
        gap: f32,
        /// Prominence relative to the impact.
        prominence: f32,
        /// Prominence over the template's noise σ.
        snr: f32,
    },
}

/// The entry of one capture near where the template puts it: the largest local maximum of
/// `env` at a gap in `gap ± window` samples before the impact at `impact`, at or above
/// `min_amp`, with the envelope dipping between it and the impact to at most `max_valley` of
/// its height. Returns its index and height.
pub fn entry_near(
    env: &[f32],
    impact: usize,
    gap: f32,
    window: f32,
    min_amp: f32,
    max_valley: f32,
) -> Option<(usize, f32)> {
    let at = |k: usize| env.get(k).copied().unwrap_or(0.0);
    let lo = libm::floorf(gap - window).max(1.0) as usize;
    let hi = libm::ceilf(gap + window).max(1.0) as usize;
    let mut best: Option<(usize, f32)> = None;
    // Walk from the impact back, keeping the valley as a running minimum.
    let mut valley = at(impact);
    for g in 1..=hi {
        let Some(k) = impact.checked_sub(g) else {
            break;
        };
        if k == 0 {
            break;
        }
        let v = at(k);
        valley = crate::num::min_of(valley, v);
        if g < lo {
            continue;
        }
        let is_max = v > at(k - 1) && v >= at(k + 1);
        if is_max && v >= min_amp && valley <= max_valley * v && best.is_none_or(|(_, b)| v > b) {
            best = Some((k, v));
        }
    }
    best
}

/// The template's cells, whatever its capacity `N`: the entry search is written over them,
/// not over [`ImpactTemplate<N>`](super::ImpactTemplate), so it is compiled once, in this crate (a firmware build
/// optimises it for size: it runs once per pulse), and never inlined.
pub(super) struct Cells<'t> {
    pub(super) sum: &'t [f32],
    pub(super) len: usize,
    pub(super) stride: usize,
    pub(super) count: u32,
}

/// Where in the template the entry is searched, and the template's floor there.
struct Span {
    /// The impact's cell, and its height (the captures' total weight).
    p: usize,
    peak: f32,
    /// Capture samples per cell, and a cell's centre offset `(st − 1)/2`, samples.
    st: f32,
    centre: f32,
    /// The window of candidate maxima (cells `w0..=w1`) and the resolution in cells.
    w0: usize,
    w1: usize,
    res: usize,
    /// The floor's mean before the window's end (the entry bump and the impact's skirt
    /// clipped out).
    floor_mean: f32,
}

impl Cells<'_> {
    /// Cell `k` (0 beyond the template).
    fn at(&self, k: usize) -> f32 {
        self.sum.get(k).copied().unwrap_or(0.0)
    }

    /// Whether cell `c` is a local maximum.
    fn is_max(&self, c: usize) -> bool {
        c >= 1 && self.at(c) > self.at(c - 1) && self.at(c) >= self.at(c + 1)
    }

    /// [`ImpactTemplate::entry`](super::ImpactTemplate::entry): the most prominent candidate, the loss on its tail in
    /// its place where there is one, and a runner-up that would make it ambiguous.
    #[inline(never)]
    pub(super) fn entry(&self, cfg: &EntrySearch) -> Entry {
        if self.count < cfg.min_count.max(1) {
            return Entry::NotReady;
        }
        let Some(span) = self.span(cfg) else {
            return Entry::NotFound;
        };
        let sigma = self.noise_sigma(cfg, &span);
        let top = self.candidates(&span);
        let first = top.first().copied().filter(|&(_, p)| p.is_finite());
        let later = first.and_then(|best| self.loss_on_tail(&span, best));
        let best = later.or(first);
        // The runner-up: the most prominent other candidate that is a different event, i.e.
        // separated from the best by a valley below half its height above the floor (not
        // the entering the later event was preferred to).
        let second = best.and_then(|(bc, _)| {
            top.iter()
                .copied()
                .filter(|&(_, p)| p.is_finite())
                .filter(|&(c, _)| later.is_none() || first.is_none_or(|(fc, _)| fc != c))
                .find(|&(c, _)| c.abs_diff(bc) > span.res && self.distinct(&span, bc, c))
        });
        let Some((c, prom)) = best else {
            return Entry::NotFound;
        };
        let snr = if sigma > 0.0 {
            prom / sigma
        } else {
            f32::INFINITY
        };
        if prom < MIN_ENTRY_PROMINENCE || snr < ENTRY_SIGNIFICANCE {
            return Entry::NotFound;
        }
        if let Some((s, sp)) = second {
            if sp >= AMBIGUITY_RATIO * prom
                && sp / sigma.max(f32::MIN_POSITIVE) >= ENTRY_SIGNIFICANCE
            {
                return Entry::Ambiguous {
                    best: self.gap_of(&span, c),
                    second: self.gap_of(&span, s),
                };
            }
        }
        Entry::Found {
            gap: self.gap_of(&span, c),
            prominence: prom,
            snr,
        }
    }

    /// The search window for `cfg` (gaps in cells: a cell `j < p` is centred
    /// `(p − j)·st + (st − 1)/2` samples before the impact) and the floor before its end
    /// (the mean of the span, then again over the values within 3 mean absolute deviations:
    /// the entry bump and the impact's skirt do not raise it). `None` without an impact.
    fn span(&self, cfg: &EntrySearch) -> Option<Span> {
        let p = self.len - 1;
        let peak = self.at(p);
        if !(peak.is_finite() && peak > 0.0) {
            return None;
        }
        let st = self.stride as f32;
        let centre = 0.5 * (st - 1.0);
        let to_cells = |samples: f32| (samples - centre) / st;
        let hi_gap = crate::num::clamp(to_cells(cfg.max_gap), 1.0, (self.len - 1) as f32) as usize;
        let lo_gap = (libm::ceilf(to_cells(cfg.min_gap)).max(1.0) as usize).min(hi_gap);
        // Window of candidate maxima: gaps lo_gap..=hi_gap, i.e. indices p−hi..=p−lo.
        let (w0, w1) = (p - hi_gap, p - lo_gap);
        let floor = |clip: f32| {
            let (mut s, mut n) = (0.0f32, 0u32);
            for k in 0..=w1 {
                let v = self.at(k);
                if v <= clip {
                    s += v;
                    n += 1;
                }
            }
            let m = if n > 0 { s / n as f32 } else { 0.0 };
            let (mut d, mut n2) = (0.0f32, 0u32);
            for k in 0..=w1 {
                let v = self.at(k);
                if v <= clip {
                    d += (v - m).abs();
                    n2 += 1;
                }
            }
            (m, if n2 > 0 { d / n2 as f32 } else { 0.0 })
        };
        let (m0, d0) = floor(f32::INFINITY);
        let (floor_mean, _) = floor(m0 + 3.0 * d0);
        let res = (cfg.resolution / st).max(1.0) as usize;
        Some(Span {
            p,
            peak,
            st,
            centre,
            w0,
            w1,
            res,
            floor_mean,
        })
    }

    /// The template's noise σ relative to the impact, from its differences at the
    /// envelope's correlation length (`resolution`): slow bumps barely change over that
    /// lag, the residual noise of the average does (σ_diff = √2·σ; mean |diff| = 0.798·σ_diff).
    fn noise_sigma(&self, cfg: &EntrySearch, span: &Span) -> f32 {
        let w1 = span.w1;
        let lag = ((cfg.resolution / span.st).max(1.0) as usize).min(w1.max(1));
        let (mut dsum, mut dn) = (0.0f32, 0u32);
        for k in lag..=w1.saturating_sub(lag) {
            dsum += (self.at(k) - self.at(k - lag)).abs();
            dn += 1;
        }
        if dn > 0 {
            dsum / dn as f32 / (0.798 * core::f32::consts::SQRT_2) / span.peak
        } else {
            0.0
        }
    }

    /// The [`TOP`] candidates, most prominent first: local maxima in the window, by
    /// prominence, the height above the higher of two valleys, the one towards the impact
    /// (a running minimum, walking back from the impact) and the one before the candidate,
    /// over as far back as the candidate is from the impact (at least `res` cells). The
    /// entry rises from the floor: the element was rolling on the intact raceway before it.
    /// A maximum on a ringing or beating stretch that never returns to the floor (CWRU
    /// 48 kHz outer 0.18 mm: bumps every 0.22 ms before the largest peak) is no entry.
    fn candidates(&self, span: &Span) -> [(usize, f32); TOP] {
        let Span {
            p,
            peak,
            w0,
            w1,
            res,
            floor_mean,
            ..
        } = *span;
        let mut top = [(0usize, f32::NEG_INFINITY); TOP];
        let mut right = peak;
        for c in (w0.max(1)..p).rev() {
            let v = self.at(c);
            right = right.min(v);
            if c > w1 || !self.is_max(c) {
                continue;
            }
            let back = (p - c).max(res);
            let left = (c.saturating_sub(back)..c)
                .map(|k| self.at(k))
                .fold(f32::INFINITY, f32::min);
            if left - floor_mean > RISE_FROM_FLOOR * (v - floor_mean) {
                continue;
            }
            let prom = (v - right.max(left).max(floor_mean)) / peak;
            if let Some(slot) = top.iter().position(|&(_, tp)| prom > tp) {
                // Shift the weaker ones down one place (slot < TOP, so the range is valid).
                for i in (slot + 1..TOP).rev() {
                    if let Some(&prev) = top.get(i - 1) {
                        if let Some(dst) = top.get_mut(i) {
                            *dst = prev;
                        }
                    }
                }
                if let Some(dst) = top.get_mut(slot) {
                    *dst = (c, prom);
                }
            }
        }
        top
    }

    /// Between losing and regaining compression the element is in free flight: nothing
    /// happens. The unloading before it is one smooth event from the element's entering
    /// the spall (its path's curvature changes at the leading edge, `(L/v + T)/2` before
    /// the impact) to the loss, its sharp end. So an event between the most prominent
    /// candidate `(bc, bp)` and the impact, on the candidate's tail (not
    /// [`Cells::distinct`] from it) and at least [`LOSS_ON_TAIL`] as prominent above the
    /// valleys around it, is the loss, and the candidate the entering (6203 inner 0.5 mm at
    /// 200 N, 64 kHz: entering 17 samples before the impact, the loss 10 samples before it,
    /// never back at the floor).
    fn loss_on_tail(&self, span: &Span, (bc, bp): (usize, f32)) -> Option<(usize, f32)> {
        let mut found: Option<(usize, f32)> = None;
        let mut right = span.peak;
        for c in (bc + span.res + 1..=span.w1).rev() {
            let v = self.at(c);
            right = right.min(v);
            if !self.is_max(c) {
                continue;
            }
            let left = (bc..c).map(|k| self.at(k)).fold(f32::INFINITY, f32::min);
            let prom = (v - right.max(left).max(span.floor_mean)) / span.peak;
            if prom >= LOSS_ON_TAIL * bp
                && !self.distinct(span, bc, c)
                && found.is_none_or(|(_, f)| prom > f)
            {
                found = Some((c, prom));
            }
        }
        found
    }

    /// Whether cells `a` and `b` are different events: the valley between them comes down
    /// below half the lower one's height above the floor.
    fn distinct(&self, span: &Span, a: usize, b: usize) -> bool {
        let (x, y) = (a.min(b), a.max(b));
        let valley = (x..=y).map(|k| self.at(k)).fold(f32::INFINITY, f32::min);
        let lower = self.at(a).min(self.at(b));
        valley - span.floor_mean <= 0.5 * (lower - span.floor_mean)
    }

    /// The gap of candidate cell `c`, samples before the impact, refined parabolically to a
    /// fraction of a cell.
    fn gap_of(&self, span: &Span, c: usize) -> f32 {
        let (a, b, d) = (self.at(c - 1), self.at(c), self.at(c + 1));
        let den = a - 2.0 * b + d;
        let off = if den < 0.0 { 0.5 * (a - d) / den } else { 0.0 };
        ((span.p as f32) - (c as f32 + off.clamp(-0.5, 0.5))) * span.st + span.centre
    }
}
