//! The impact-aligned average of the captured pulses and the search for the entry event in it.
//!
//! On real rigs the two events of a spall crossing differ: the exit **impact** (the element
//! striking the exit edge and regaining compression) is sharp and strong, the **entry** (the
//! element dropping in and losing compression) is often a weak, slow bump, and the impact's
//! ringing makes strong peaks *after* it that a largest-two-peaks search pairs with it (HIT-SM
//! outer 3.28 mm: 0.23 ms pairs instead of 4.6 ms). One pulse does not show the entry reliably;
//! many do. So:
//!
//! * [`ImpactTemplate`] sums the envelope of every capture over the `len` samples up to and
//!   including its impact (the capture's largest maximum), each capture normalised by its
//!   impact's height, aligned on the impact sample, the older ones decaying with a horizon
//!   of [`HORIZON`] captures. Noise and the previous pulse's ringing average out (`1/√n`);
//!   the entry, at a fixed distance before the impact, adds up.
//! * [`ImpactTemplate::entry`] looks for the entry only *before* the impact, between
//!   `min_gap` and `max_gap` samples (the table's smallest and largest intervals at this
//!   speed), as the most *prominent* maximum (height above the deeper of the two valleys
//!   around it), significant against the template's own noise floor. A second candidate
//!   almost as prominent at another distance makes the result [`Entry::Ambiguous`]: the
//!   evidence does not say which is the entry, and no size must be given.
//! * [`entry_near`] then times each capture's entry inside a window around the template's
//!   gap, so the per-pulse intervals (and their scatter) still come from individual pulses.
//!
//! RAM: `N` `f32` (the sum). Cost: one addition per capture sample before the impact per
//! captured pulse; per [`ImpactTemplate::entry`] call (once per pulse in the estimator)
//! four passes over the `len` cells plus, for each local maximum in the window, a pass over
//! as many cells as it is from the impact (the valley before it): `O(len²)` at worst, a few
//! thousand operations for a smooth average.

/// The smallest prominence of an entry in the template relative to the impact (which is 1):
/// an entry bump below 2 % of the impact is not told from the impact's own skirt.
pub const MIN_ENTRY_PROMINENCE: f32 = 0.02;
/// An entry's prominence must exceed this many noise-σ of the template's floor.
pub const ENTRY_SIGNIFICANCE: f32 = 5.0;
/// A second candidate with at least this fraction of the best one's prominence, at a
/// different distance, makes the template ambiguous.
pub const AMBIGUITY_RATIO: f32 = 0.7;
/// A capture is added only if nothing before its impact exceeds this multiple of it.
pub const LARGEST_BEFORE: f32 = 2.0;
/// Before an entry candidate (over as far back as it is from the impact) the template must
/// come down to within this fraction of the candidate's height above the floor.
pub const RISE_FROM_FLOOR: f32 = 0.5;
/// An event on the tail of the most prominent entry candidate, between it and the impact,
/// with at least this fraction of its prominence is the loss of compression, and the
/// candidate the element's entering the spall.
pub const LOSS_ON_TAIL: f32 = 0.5;
/// The template's horizon, captures: each capture's weight decays by `1 − 1/HORIZON` with
/// every later one, so the average is that of about the last `HORIZON` captures (the entry
/// follows a spall that grows, or a speed within the capture's shape; the sum stays below
/// `HORIZON`, where an `f32` still adds a capture's cells).
pub const HORIZON: f32 = 256.0;
/// The miss rate ([`ImpactTemplate::missed`]) is a mean over about this many captures.
pub const MISS_SPAN: u32 = 64;
/// A run of captures without an entry near the template's whose chance, at the recent miss
/// rate, falls below this says the entry has moved ([`ImpactTemplate::missed`]).
pub const MOVED_CHANCE: f32 = 1e-4;
/// The miss rate a run's chance is computed with is at least this: five misses in a row
/// on a stream where nearly every capture is timed (0.1⁵ < [`MOVED_CHANCE`]).
pub const MIN_MISS_RATE: f32 = 0.1;
/// Candidates kept by [`ImpactTemplate::entry`].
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

/// Sum of impact-aligned, impact-normalised envelope captures (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactTemplate<const N: usize> {
    sum: [f32; N],
    /// Cells in use (the impact's cell last) and capture samples per cell.
    len: usize,
    stride: usize,
    count: u32,
    /// Of the captures judged against a found entry ([`ImpactTemplate::missed`],
    /// [`ImpactTemplate::timed`]): the fraction without an entry near it (a mean over the
    /// first [`MISS_SPAN`], then an exponential one), how many were judged, and the chance
    /// of the current run of misses at that rate.
    miss_rate: f32,
    judged: u32,
    run_chance: f32,
}

impl<const N: usize> Default for ImpactTemplate<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> ImpactTemplate<N> {
    /// An empty template covering all `N` samples.
    pub const fn new() -> Self {
        Self {
            sum: [0.0; N],
            len: N,
            stride: 1,
            count: 0,
            miss_rate: 0.0,
            judged: 0,
            run_chance: 1.0,
        }
    }

    /// Empty the template, in place (as [`ImpactTemplate::new`]).
    pub fn clear(&mut self) {
        self.sum.fill(0.0);
        self.len = N;
        self.stride = 1;
        self.count = 0;
        self.miss_rate = 0.0;
        self.judged = 0;
        self.run_chance = 1.0;
    }

    /// Empty the template, keeping its shape (the evidence it held was measured at
    /// other conditions: a load change, a moved entry). The miss rate, a property of the
    /// stream, is kept.
    pub fn restart(&mut self) {
        self.sum.fill(0.0);
        self.count = 0;
        self.run_chance = 1.0;
    }

    /// A capture whose entry was timed near the template's found entry: the run of misses
    /// ends.
    pub fn timed(&mut self) {
        self.judge(0.0);
        self.run_chance = 1.0;
    }

    /// A capture with no entry near the template's found entry. Returns true when the run
    /// of such captures is too long to be chance: at the recent miss rate `q` (at least
    /// [`MIN_MISS_RATE`]; the run's own misses join it as they come; and only once
    /// [`MISS_SPAN`] captures were judged: with 16, HIT-SM inner 1.36 mm at 600 rpm, whose
    /// single pulses mostly miss its weak entry, was restarted by a run and read `measuring`
    /// instead of `unpaired`) a run of `k` has the chance `q^k`, and below [`MOVED_CHANCE`] the
    /// entry has moved (the fault changed: HIT-SM outer 3.28 → 2.05 mm at 900 rpm, where
    /// 86 % and 50 % of the captures are timed, put no entry near the old one in 54 of 56
    /// captures). The caller then restarts the template and what was timed against it.
    pub fn missed(&mut self) -> bool {
        self.run_chance *= self.miss_rate.max(MIN_MISS_RATE);
        self.judge(1.0);
        self.judged >= MISS_SPAN && self.run_chance < MOVED_CHANCE
    }

    /// Fold one judged capture (1: missed) into the miss rate.
    fn judge(&mut self, miss: f32) {
        self.judged = self.judged.saturating_add(1);
        self.miss_rate += (miss - self.miss_rate) / self.judged.min(MISS_SPAN) as f32;
    }

    /// Empty the template and cover `samples` capture samples up to the impact: in cells of
    /// `stride = ⌈samples / N⌉` samples (their mean; the impact's cell is the impact sample
    /// alone), so a template of `N` cells serves any capture length. The entry is only
    /// located to a cell by the template; each capture's own entry is then timed at the
    /// full rate ([`entry_near`]).
    pub fn reset(&mut self, samples: usize) {
        let samples = samples.max(1);
        let stride = samples.div_ceil(N.max(1)).max(1);
        self.sum.fill(0.0);
        self.stride = stride;
        self.len = (samples / stride).clamp(1, N);
        self.count = 0;
        self.run_chance = 1.0;
    }

    /// Cells in use, the impact's last.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Capture samples per cell.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// True if no capture was added.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Captures added.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// The average so far, over about the last [`HORIZON`] captures (`values()[len − 1]` is
    /// the impact, 1 once a capture was added), written into `out` (its first `len`
    /// samples); returns the filled part.
    pub fn average<'o>(&self, out: &'o mut [f32]) -> &'o [f32] {
        let n = self.len.min(out.len());
        // The impact's cell holds the captures' total weight (each adds 1 there).
        let weight = self.sum.get(self.len - 1).copied().unwrap_or(0.0);
        let scale = if weight > 0.0 { 1.0 / weight } else { 0.0 };
        let (dst, _) = out.split_at_mut(n);
        for (d, s) in dst.iter_mut().zip(self.sum.iter()) {
            *d = s * scale;
        }
        dst
    }

    /// Add capture `env` whose impact is at index `impact`; returns false (nothing added)
    /// when the capture does not reach `len − 1` samples before the impact, the impact is
    /// not positive and finite, or something before it is more than [`LARGEST_BEFORE`]
    /// times larger (the capture holds the tail of a stronger pulse, or its anchor is not
    /// an impact: normalised by its own height such a capture would outweigh the others).
    pub fn add(&mut self, env: &[f32], impact: usize) -> bool {
        let st = self.stride;
        // Cell j < len − 1 holds the mean of the `st` samples ending `(len − 1 − j)·st`
        // before the impact... (cell len − 1: the impact itself).
        let reach = (self.len - 1) * st + (st - 1);
        let Some(start) = impact.checked_sub(reach) else {
            return false;
        };
        let Some(seg) = env.get(start..=impact) else {
            return false;
        };
        let peak = seg.last().copied().unwrap_or(0.0);
        let largest = seg.iter().copied().fold(0.0f32, crate::num::max_of);
        if !(peak.is_finite() && peak > 0.0 && largest <= LARGEST_BEFORE * peak) {
            return false;
        }
        let inv = 1.0 / peak;
        let keep = 1.0 - 1.0 / HORIZON;
        if st == 1 {
            for (s, &e) in self.sum.iter_mut().zip(seg) {
                *s = *s * keep + e * inv;
            }
        } else {
            // seg[0..] is the oldest; cell j covers seg[j·st .. j·st + st] for j < len − 1.
            let scale = inv / st as f32;
            for (s, chunk) in self.sum.iter_mut().zip(seg.chunks_exact(st.max(1))) {
                *s = *s * keep + chunk.iter().sum::<f32>() * scale;
            }
            if let Some(last) = self.sum.get_mut(self.len - 1) {
                // The last chunk (cell len − 1) was the st samples ending at the impact;
                // replace its mean by the impact itself.
                let tail = seg.get(seg.len() - st..).unwrap_or_default();
                *last += 1.0 - tail.iter().sum::<f32>() * scale;
            }
        }
        self.count = self.count.saturating_add(1);
        true
    }

    /// The template's floor relative to its impact: the mean of its first quarter of cells
    /// (the farthest from the impact, before any entry the table allows but the largest),
    /// over the impact's cell; 1 while empty.
    pub fn floor_ratio(&self) -> f32 {
        let q = (self.len / 4).max(1);
        let floor = self.sum.iter().take(q).sum::<f32>() / q as f32;
        let peak = self.sum.get(self.len - 1).copied().unwrap_or(0.0);
        if peak > 0.0 {
            floor / peak
        } else {
            1.0
        }
    }

    /// Search the template for the entry (see the module docs).
    pub fn entry(&self, cfg: &EntrySearch) -> Entry {
        Cells {
            sum: &self.sum,
            len: self.len,
            stride: self.stride,
            count: self.count,
        }
        .entry(cfg)
    }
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
/// not over [`ImpactTemplate<N>`], so it is compiled once, in this crate (a firmware build
/// optimises it for size: it runs once per pulse), and never inlined.
struct Cells<'t> {
    sum: &'t [f32],
    len: usize,
    stride: usize,
    count: u32,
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

    /// [`ImpactTemplate::entry`]: the most prominent candidate, the loss on its tail in
    /// its place where there is one, and a runner-up that would make it ambiguous.
    #[inline(never)]
    fn entry(&self, cfg: &EntrySearch) -> Entry {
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

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    use super::*;

    /// A capture of `n` samples: a Gaussian bump of height `entry` at `impact − gap`, an
    /// impact of height 1 at `impact`, its ringing after, and a floor with pseudo-noise.
    fn capture(n: usize, impact: usize, gap: f32, entry: f32, seed: u32) -> [f32; 600] {
        let mut out = [0.0f32; 600];
        let mut lcg = crate::testing::Lcg(seed.wrapping_mul(2_654_435_761).wrapping_add(1));
        for (k, o) in out.iter_mut().enumerate().take(n) {
            let noise = 0.05 + 0.04 * (lcg.uniform() + 0.5) as f32;
            let t = k as f32;
            let e = entry * libm::expf(-((t - (impact as f32 - gap)) / 6.0).powi(2));
            let i = libm::expf(-((t - impact as f32) / 2.0).powi(2));
            let ringing = if k > impact {
                0.8 * libm::expf(-(t - impact as f32) / 20.0)
                    * (0.5 + 0.5 * libm::cosf(0.6 * (t - impact as f32)))
            } else {
                0.0
            };
            *o = noise + e + i + ringing;
        }
        out
    }

    fn search() -> EntrySearch {
        EntrySearch {
            min_gap: 8.0,
            max_gap: 380.0,
            min_count: 8,
            resolution: 4.0,
        }
    }

    #[test]
    fn weak_entry_is_found_in_the_average_not_the_ringing() {
        let mut t = ImpactTemplate::<512>::new();
        t.reset(450);
        for seed in 0..40 {
            let c = capture(600, 500, 286.0, 0.12, seed);
            assert!(t.add(&c, 500));
        }
        match t.entry(&search()) {
            // The bump is 8 samples wide at 1/e and the floor is noisy: within 2.5 samples.
            Entry::Found { gap, .. } => assert!((gap - 286.0).abs() < 2.5, "{gap}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_long_capture_is_averaged_in_cells() {
        // 450 samples into 128 cells: 4 samples a cell; the entry is located to a cell.
        let mut t = ImpactTemplate::<128>::new();
        t.reset(450);
        assert_eq!((t.stride(), t.len()), (4, 112));
        for seed in 0..40 {
            let c = capture(600, 500, 286.0, 0.12, seed);
            assert!(t.add(&c, 500));
        }
        let mut avg = [0.0f32; 128];
        assert_eq!(t.average(&mut avg).last().copied(), Some(1.0));
        match t.entry(&search()) {
            Entry::Found { gap, .. } => assert!((gap - 286.0).abs() < 4.0, "{gap}"),
            other => panic!("{other:?}"),
        }
    }

    /// 6203 inner 0.5 mm at 200 N, 64 kHz: the element's entering the spall is the most
    /// prominent candidate; the loss of compression rides on its tail, never back at the
    /// floor. The event next to the impact is the loss. The capture is that template's
    /// shape (cells 12 … 0 before the impact, normalised to it), three samples a cell.
    #[test]
    fn loss_on_the_entering_tail_is_the_entry() {
        const SHAPE: [f32; 13] = [
            0.030, 0.092, 0.180, 0.296, 0.352, 0.365, 0.334, 0.410, 0.524, 0.396, 0.251, 0.132,
            0.366,
        ];
        let mut t = ImpactTemplate::<512>::new();
        t.reset(450);
        for seed in 0..40 {
            let mut c = capture(600, 500, 20.0, 0.0, seed);
            for (k, v) in c.iter_mut().enumerate() {
                // Linear interpolation of SHAPE at 3 samples a cell, ending a cell before
                // the impact.
                let x = (k as f32 - (500.0 - 3.0 - 36.0)) / 3.0;
                if (0.0..12.0).contains(&x) {
                    let i = x as usize;
                    let f = x - i as f32;
                    *v += SHAPE[i] * (1.0 - f) + SHAPE[i + 1] * f;
                }
            }
            assert!(t.add(&c, 500));
        }
        // The loss is cell 4 before the impact (15 samples), the entering cell 7 (24).
        match t.entry(&search()) {
            Entry::Found { gap, .. } => assert!((gap - 15.0).abs() < 1.5, "{gap}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn noise_alone_has_no_entry() {
        let mut t = ImpactTemplate::<512>::new();
        t.reset(450);
        for seed in 0..40 {
            let c = capture(600, 500, 100.0, 0.0, seed);
            t.add(&c, 500);
        }
        assert_eq!(t.entry(&search()), Entry::NotFound);
    }

    #[test]
    fn two_equal_candidates_are_ambiguous() {
        let mut t = ImpactTemplate::<512>::new();
        t.reset(450);
        for seed in 0..40 {
            let mut c = capture(600, 500, 100.0, 0.3, seed);
            let d = capture(600, 500, 300.0, 0.3, seed + 100);
            for (a, b) in c.iter_mut().zip(d.iter()) {
                *a = a.max(*b);
            }
            t.add(&c, 500);
        }
        assert!(matches!(t.entry(&search()), Entry::Ambiguous { .. }));
    }

    #[test]
    fn not_ready_before_min_count_and_short_captures_are_refused() {
        let mut t = ImpactTemplate::<512>::new();
        t.reset(450);
        let c = capture(600, 500, 100.0, 0.3, 1);
        assert!(!t.add(&c, 400), "reaches only 401 samples back");
        assert!(t.add(&c, 500));
        assert_eq!(t.entry(&search()), Entry::NotReady);
        assert!(!t.add(&[0.0; 600], 500), "zero impact");
        assert_eq!(t.count(), 1);
    }

    #[test]
    fn entry_near_times_one_capture() {
        let c = capture(600, 500, 120.0, 0.4, 7);
        let (pos, amp) = entry_near(&c, 500, 118.0, 15.0, 0.2, 0.7).unwrap();
        assert!((500.0 - pos as f32 - 120.0).abs() <= 1.0, "{pos}");
        assert!(amp > 0.4);
        assert!(
            entry_near(&c, 500, 118.0, 15.0, 0.9, 0.7).is_none(),
            "below min_amp"
        );
        assert!(
            entry_near(&c, 500, 250.0, 15.0, 0.2, 0.7).is_none(),
            "nothing there"
        );
    }

    /// Issue 34: a run of misses is a moved entry once its chance at the recent miss rate
    /// falls below MOVED_CHANCE: 5 in a row where nearly every capture is timed, about 14
    /// where half are; a hit ends the run; a restart keeps the rate.
    #[test]
    fn a_run_of_misses_too_long_for_the_miss_rate_says_the_entry_moved() {
        let run_to_move = |t: &mut ImpactTemplate<16>| (1..=100).find(|_| t.missed()).unwrap();
        let mut t = ImpactTemplate::<16>::new();
        for _ in 0..MISS_SPAN {
            t.timed();
        }
        assert_eq!(run_to_move(&mut t), 5);
        let mut t = ImpactTemplate::<16>::new();
        for k in 0..200 {
            if k % 2 == 0 {
                t.timed();
            } else {
                assert!(!t.missed(), "capture {k}");
            }
        }
        let k = run_to_move(&mut t);
        assert!((12..=16).contains(&k), "{k}");
        t.restart();
        // The run joined the rate (≈ 0.6 now): the next run must be longer.
        let k = run_to_move(&mut t);
        assert!((16..=30).contains(&k), "after a restart: {k}");
        // The rate is not known before MISS_SPAN judged captures: no run says moved.
        t.clear();
        assert!((0..100).all(|_| !t.missed()));
    }
}
