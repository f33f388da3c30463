//! Robust aggregation of measured intervals: a fixed-capacity history (oldest dropped when
//! full), median, MAD and outlier rejection beyond `k·MAD`.
//!
//! Sorting copies the history into a fixed array and insertion-sorts it (O(N²) on ≤ 64
//! items): this runs per pulse, never per sample.

use heapless::Vec;

/// Scale factor from MAD to a Gaussian standard deviation (`1 / Φ⁻¹(3/4)`).
pub const MAD_TO_SIGMA: f32 = 1.482_6;

/// Median, spread and count after outlier rejection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Median of the kept values.
    pub median: f32,
    /// Median absolute deviation of the kept values from their median (unscaled).
    pub mad: f32,
    /// Values kept after rejection.
    pub used: usize,
    /// Values rejected as outliers.
    pub rejected: usize,
}

/// The last `N` finite values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct History<const N: usize> {
    values: Vec<f32, N>,
}

impl<const N: usize> History<N> {
    /// An empty history.
    pub const fn new() -> Self {
        Self { values: Vec::new() }
    }

    /// Add a value, dropping the oldest when full. Non-finite values are ignored.
    pub fn push(&mut self, v: f32) {
        if !v.is_finite() || N == 0 {
            return;
        }
        if self.values.is_full() {
            self.values.remove(0);
        }
        // Cannot fail: there is room now.
        let _ = self.values.push(v);
    }

    /// Multiply every value by `k` (e.g. speed-normalised intervals after a speed
    /// correction); a non-finite or non-positive `k` changes nothing.
    pub fn scale(&mut self, k: f32) {
        if k.is_finite() && k > 0.0 {
            for v in self.values.iter_mut() {
                *v *= k;
            }
        }
    }

    /// Keep only the values for which `keep` is true (order kept).
    pub fn retain(&mut self, keep: impl FnMut(&f32) -> bool) {
        self.values.retain(keep);
    }

    /// Forget everything.
    pub fn clear(&mut self) {
        self.values.clear();
    }

    /// Number of values held.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True if no value is held.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The values, oldest first.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// Median of the values.
    pub fn median(&self) -> Option<f32> {
        let mut buf = [0.0f32; N];
        let s = sorted_copy(&self.values, &mut buf);
        median_sorted(s)
    }

    /// Median and MAD without rejection.
    pub fn median_mad(&self) -> Option<(f32, f32)> {
        median_mad_n::<N>(&self.values)
    }

    /// Median and MAD after rejecting values farther than `k·MAD` from the median (one pass;
    /// if the MAD is zero only values equal to the median are kept).
    pub fn robust(&self, k: f32) -> Option<Summary> {
        // One sort: the values kept (`|v − m| ≤ k·MAD`) are a run of the sorted values, and
        // the deviations of sorted values are two sorted runs (falling below the median,
        // rising above it), merged rather than sorted again.
        let (mut buf, mut dev) = ([0.0f32; N], [0.0f32; N]);
        let s = sorted_copy(&self.values, &mut buf);
        let (m, mad) = median_mad_sorted(s, &mut dev)?;
        let keep = |v: f32| (v - m).abs() <= k * mad;
        let start = s.iter().position(|&v| keep(v))?;
        let kept = s.get(start..).unwrap_or_default();
        let used = kept.iter().position(|&v| !keep(v)).unwrap_or(kept.len());
        let (median, mad) = median_mad_sorted(kept.get(..used)?, &mut dev)?;
        Some(Summary {
            median,
            mad,
            used,
            rejected: self.values.len() - used,
        })
    }
}

/// Copy `src` into `buf` (up to its length) and insertion-sort; returns the sorted prefix.
pub fn sorted_copy<'b>(src: &[f32], buf: &'b mut [f32]) -> &'b mut [f32] {
    let n = src.len().min(buf.len());
    let s = buf.get_mut(..n).unwrap_or_default();
    for (d, &v) in s.iter_mut().zip(src) {
        *d = v;
    }
    for i in 1..s.len() {
        let mut j = i;
        while j > 0 {
            match (s.get(j - 1).copied(), s.get(j).copied()) {
                (Some(a), Some(b)) if a > b => s.swap(j - 1, j),
                _ => break,
            }
            j -= 1;
        }
    }
    s
}

/// Median of sorted values.
pub fn median_sorted(s: &[f32]) -> Option<f32> {
    let n = s.len();
    if n == 0 {
        return None;
    }
    if n % 2 == 1 {
        s.get(n / 2).copied()
    } else {
        Some(0.5 * (s.get(n / 2 - 1)? + s.get(n / 2)?))
    }
}

/// Median and MAD of at most 64 values (`None` if empty; values past 64 are ignored).
pub fn median_mad(values: &[f32]) -> Option<(f32, f32)> {
    median_mad_n::<64>(values)
}

/// Median and MAD of values `s` sorted ascending, the deviations written into `dev` (at
/// least as long): the same as sorting the deviations, by merging their two sorted runs
/// (`O(n)`).
fn median_mad_sorted(s: &[f32], dev: &mut [f32]) -> Option<(f32, f32)> {
    let m = median_sorted(s)?;
    let split = s.partition_point(|&v| v < m);
    let (below, above) = s.split_at_checked(split)?;
    // Below the median the deviations fall with the index: read that run backwards.
    let mut low = below.iter().rev().map(|&v| (v - m).abs()).peekable();
    let mut high = above.iter().map(|&v| (v - m).abs()).peekable();
    let d = dev.get_mut(..s.len())?;
    for slot in d.iter_mut() {
        let from_low = match (low.peek(), high.peek()) {
            (Some(a), Some(b)) => a <= b,
            (a, _) => a.is_some(),
        };
        let next = if from_low { low.next() } else { high.next() };
        *slot = next.unwrap_or(0.0);
    }
    Some((m, median_sorted(d)?))
}

/// Median and MAD of at most `N` values, with `N`-element scratch arrays on the stack.
pub fn median_mad_n<const N: usize>(values: &[f32]) -> Option<(f32, f32)> {
    let mut buf = [0.0f32; N];
    let s = sorted_copy(values, &mut buf);
    let m = median_sorted(s)?;
    for v in s.iter_mut() {
        *v = (*v - m).abs();
    }
    let mut buf2 = [0.0f32; N];
    let d = sorted_copy(s, &mut buf2);
    Some((m, median_sorted(d)?))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    /// `robust` (one sort, merged deviations, the kept run) gives the bits of sorting the
    /// deviations and the kept values anew, with ties, any length and any `k`.
    #[test]
    fn robust_matches_sorting_again() {
        let reference = |values: &[f32], k: f32| {
            let (m, mad) = median_mad_n::<64>(values)?;
            let mut kept = [0.0f32; 64];
            let mut used = 0;
            for &v in values.iter().filter(|&&v| (v - m).abs() <= k * mad) {
                kept[used] = v;
                used += 1;
            }
            let (median, mad) = median_mad_n::<64>(&kept[..used])?;
            Some((median.to_bits(), mad.to_bits(), used))
        };
        let mut rng = crate::testing::Lcg(9);
        for trial in 0..3000 {
            let n = 1 + trial % 64;
            let levels = [3.0, 17.0, 1e6][trial % 3];
            let mut h = History::<64>::new();
            for _ in 0..n {
                let v = (rng.gauss() * levels).round() as f32 * 0.013 + 0.9;
                h.push(if trial % 7 == 0 { v * 40.0 } else { v });
            }
            for k in [0.0, 0.5, 1.0, 3.0] {
                let got = h
                    .robust(k)
                    .map(|s| (s.median.to_bits(), s.mad.to_bits(), s.used));
                assert_eq!(got, reference(h.values(), k), "trial {trial}, k {k}");
            }
        }
    }

    #[test]
    fn median_mad_and_rejection() {
        let mut h = History::<16>::new();
        assert_eq!(h.median(), None);
        assert_eq!(h.robust(3.0), None);
        for v in [1.0, 1.1, 0.9, 1.05, 0.95, 10.0, f32::NAN, 1.0] {
            h.push(v);
        }
        assert_eq!(h.len(), 7);
        assert_eq!(h.median(), Some(1.0));
        let (m, mad) = h.median_mad().unwrap();
        assert_eq!(m, 1.0);
        assert!((mad - 0.05).abs() < 1e-6);
        let s = h.robust(3.0).unwrap();
        assert_eq!((s.used, s.rejected), (6, 1));
        assert!((s.median - 1.0).abs() < 1e-6);
        // Oldest values drop out when full.
        for i in 0..20 {
            h.push(i as f32);
        }
        assert_eq!(h.len(), 16);
        assert_eq!(h.values()[0], 4.0);
        assert_eq!(h.median(), Some(11.5));
        h.clear();
        assert!(h.is_empty());
    }

    #[test]
    fn sorting() {
        let mut buf = [0.0f32; 8];
        let s = sorted_copy(&[3.0, -1.0, 2.0, 2.0, 0.5], &mut buf);
        assert_eq!(s, &[-1.0, 0.5, 2.0, 2.0, 3.0]);
        assert_eq!(median_sorted(&[1.0, 2.0]), Some(1.5));
    }
}
