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

/// A capture is added only if nothing before its impact exceeds this multiple of it.
pub const LARGEST_BEFORE: f32 = 2.0;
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

mod entry;
use entry::Cells;
pub use entry::{
    entry_near, Entry, EntrySearch, AMBIGUITY_RATIO, ENTRY_SIGNIFICANCE, LOSS_ON_TAIL,
    MIN_ENTRY_PROMINENCE, RISE_FROM_FLOOR,
};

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
