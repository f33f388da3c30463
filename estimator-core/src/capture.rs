//! The recent history of the band-passed signal, from which the estimator computes envelopes
//! on demand: every few samples to detect pulses, and sample by sample over each captured
//! pulse (see [`crate::envelope::HilbertTaps`]).
//!
//! Why a history of the *band-passed signal* rather than of the envelope: the envelope is
//! the costly part of the chain (a 63-tap dot product and a square root per sample), but
//! pulse detection needs it only at a rate set by the band's width, and dual-impulse timing
//! needs it at the full rate only inside the few captured pulses. Keeping the signal lets
//! the estimator compute exactly those envelope samples, after the fact.
//!
//! [`SignalRing<W>`] holds the last `2·W` samples (`W` = the pulse capture length): enough
//! for a capture of `W` envelope samples (which needs `W + N − 1` signal samples for an
//! `N`-tap envelope) completed up to `W − N + 1` samples late, so the estimator can file a
//! block of samples first and time the captures that completed inside it afterwards.

/// `N` consecutive samples of a [`SignalRing`] (oldest first), as the ring holds them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Window<'s, const N: usize> {
    /// In one piece.
    Whole(&'s [f32; N]),
    /// Across the ring's wrap: the older piece, then the newer (lengths add up to `N`).
    Wrapped(&'s [f32], &'s [f32]),
}

impl<const N: usize> Window<'_, N> {
    /// The samples as one array.
    pub fn to_array(&self) -> [f32; N] {
        core::array::from_fn(|j| self.at(j))
    }

    /// Sample `j` of the window (`0.0` beyond it).
    #[inline(always)]
    pub fn at(&self, j: usize) -> f32 {
        match self {
            Window::Whole(w) => w.get(j).copied().unwrap_or(0.0),
            Window::Wrapped(a, b) => match j.checked_sub(a.len()) {
                None => a.get(j).copied().unwrap_or(0.0),
                Some(k) => b.get(k).copied().unwrap_or(0.0),
            },
        }
    }
}

/// A ring of the last `2·W` samples, addressed by absolute sample index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignalRing<const W: usize> {
    /// Flattened, `2·W` slots; slots never written hold `0.0` (the signal before the start).
    buf: [[f32; W]; 2],
    /// Slot of the next sample.
    head: usize,
    /// Samples stored so far.
    count: u64,
}

impl<const W: usize> Default for SignalRing<W> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const W: usize> SignalRing<W> {
    /// Samples held.
    pub const LEN: usize = 2 * W;

    /// An empty ring (the signal before the first sample reads as zero).
    pub const fn new() -> Self {
        Self {
            buf: [[0.0; W]; 2],
            head: 0,
            count: 0,
        }
    }

    /// Empty the ring, in place (as [`SignalRing::new`]).
    pub fn clear(&mut self) {
        self.buf.iter_mut().for_each(|half| half.fill(0.0));
        self.head = 0;
        self.count = 0;
    }

    /// Samples stored so far; the next one gets this index.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Append samples (oldest first).
    pub fn extend(&mut self, xs: &[f32]) {
        // Only the last `LEN` samples can be kept.
        let skip = xs.len().saturating_sub(Self::LEN);
        self.count += skip as u64;
        let xs = xs.get(skip..).unwrap_or_default();
        let (a, b) = self.append(xs.len());
        let (xa, xb) = xs.split_at_checked(a.len()).unwrap_or((xs, &[]));
        crate::num::copy(a, xa);
        crate::num::copy(b, xb);
    }

    /// Make room for the next `n` samples (at most [`SignalRing::LEN`]; more are refused as
    /// `(&mut [], &mut [])`) and count them as held: the slots to write them in, oldest
    /// first, as the piece before the ring's wrap and the piece after it (often empty).
    /// The caller writes every slot (they still hold the samples `LEN` older).
    pub fn append(&mut self, n: usize) -> (&mut [f32], &mut [f32]) {
        let len = Self::LEN;
        if n > len {
            return (&mut [], &mut []);
        }
        let head = self.head.min(len);
        let flat = self.buf.as_flattened_mut();
        let Some((before, from_head)) = flat.split_at_mut_checked(head) else {
            return (&mut [], &mut []);
        };
        let first = n.min(from_head.len());
        let a = from_head.get_mut(..first).unwrap_or_default();
        let b = before.get_mut(..n - first).unwrap_or_default();
        self.count += n as u64;
        self.head = (head + n).checked_rem(len).unwrap_or(0);
        (a, b)
    }

    /// Slot of absolute index `i`, if it is still held (`i < count`, `count − i ≤ LEN`).
    fn slot(&self, i: u64) -> Option<usize> {
        let back = self.count.checked_sub(i).filter(|&b| b >= 1)?;
        let back = usize::try_from(back).ok().filter(|&b| b <= Self::LEN)?;
        Some((self.head + Self::LEN - back) % Self::LEN)
    }

    /// The `N` samples ending at absolute index `end` (oldest first), where the ring holds
    /// them: one view, or the two pieces on either side of the ring's wrap (no copy).
    /// `None` if they are not all held (or `N > LEN`); indices before the first sample
    /// read as zero.
    #[inline]
    pub fn window<const N: usize>(&self, end: u64) -> Option<Window<'_, N>> {
        let back = usize::try_from(self.count.checked_sub(end)?).ok()?;
        if N == 0 || back == 0 || back - 1 + N > Self::LEN {
            return None;
        }
        let last = self.slot(end)?;
        let flat = self.buf.as_flattened();
        if last + 1 >= N {
            return Some(Window::Whole(
                flat.get(last + 1 - N..=last)?.try_into().ok()?,
            ));
        }
        // Wraps: the tail of the flat buffer, then its head.
        let tail_len = N - (last + 1);
        Some(Window::Wrapped(
            flat.get(Self::LEN - tail_len..)?,
            flat.get(..=last)?,
        ))
    }

    /// The absolute index of the oldest sample held (0 until the ring has wrapped).
    pub fn oldest(&self) -> u64 {
        self.count.saturating_sub(Self::LEN as u64)
    }

    /// The `len` samples ending at absolute index `end` as one slice (oldest first); where
    /// they wrap around the ring, after rotating it in place so that they do not (`O(LEN)`,
    /// at most once per capture).
    /// `None` if they are not all held.
    pub fn stretch(&mut self, end: u64, len: usize) -> Option<&[f32]> {
        self.stretch_mut(end, len).map(|s| &*s)
    }

    /// [`SignalRing::stretch`], writable (the caller may filter the samples in place).
    pub fn stretch_mut(&mut self, end: u64, len: usize) -> Option<&mut [f32]> {
        if len == 0 || len > Self::LEN {
            return None;
        }
        let back_end = usize::try_from(self.count.checked_sub(end)?).ok()?;
        if back_end == 0 || back_end - 1 + len > Self::LEN {
            return None;
        }
        // The slot after the last sample; the samples are contiguous unless they wrap.
        let stop = self.slot(end)? + 1;
        if stop < len {
            self.buf
                .as_flattened_mut()
                .rotate_left(self.head.min(Self::LEN));
            self.head = 0;
            // Oldest sample at slot 0, newest at LEN − 1.
            let stop = Self::LEN + 1 - back_end;
            return self.buf.as_flattened_mut().get_mut(stop - len..stop);
        }
        self.buf.as_flattened_mut().get_mut(stop - len..stop)
    }
}

/// Samples a [`TimingRing`] filters before a capture's first one when it starts its band-pass
/// afresh: the 4th-order Butterworth's transient (its slowest pole, at the band's lower edge,
/// decays within a few periods of it) has died out by the capture.
pub const TIMING_PREROLL: usize = 64;

/// The raw samples of the last `2·W`, band-passed into the *timing band* only where a
/// capture needs them: pulses are detected in one band (the kurtogram's, decimated), and each
/// captured passage is timed in another, wider and higher one that resolves the interval
/// (docs/design.md, "Detection and timing apart").
///
/// The band-pass runs lazily and in place: when a capture ending at sample `end` is taken,
/// the samples from where the filter stopped (or [`TIMING_PREROLL`] before the capture,
/// starting from rest, if that is further back or no longer held) up to `end` are filtered,
/// and the ring then holds the timing-band signal up to `end` and raw samples after it. So
/// each sample is filtered at most once, a capture costs its own length (plus the preroll
/// after a pause), and the per-sample path only copies the sample in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingRing<const W: usize> {
    ring: SignalRing<W>,
    bandpass: crate::biquad::Cascade<4>,
    /// The first sample not yet filtered (every held sample before it is filtered).
    filtered_to: u64,
    /// The first sample filtered in the current band ([`TimingRing::rebase`]): a capture
    /// reaching back before it would mix two bands.
    clean_from: u64,
}

impl<const W: usize> TimingRing<W> {
    /// An empty ring with an identity band-pass.
    pub const fn new() -> Self {
        Self {
            ring: SignalRing::new(),
            bandpass: crate::biquad::Cascade::IDENTITY,
            filtered_to: 0,
            clean_from: 0,
        }
    }

    /// Empty the ring and set its band-pass (`None`: the identity), in place.
    pub fn reset(&mut self, bandpass: Option<[crate::biquad::Coeffs; 4]>) {
        self.ring.clear();
        self.bandpass = match bandpass {
            Some(c) => crate::biquad::Cascade::new(c),
            None => crate::biquad::Cascade::IDENTITY,
        };
        self.filtered_to = 0;
        self.clean_from = 0;
    }

    /// Band-pass in `bandpass` from the first sample not yet filtered on, keeping what is
    /// held: the samples before it are in the old band, so no capture reaching back before
    /// it is served (with no band before, none is filtered and every held sample serves).
    pub fn rebase(&mut self, bandpass: [crate::biquad::Coeffs; 4]) {
        self.bandpass = crate::biquad::Cascade::new(bandpass);
        self.clean_from = self.filtered_to;
    }

    /// Append finite raw samples (oldest first).
    #[inline]
    pub fn extend(&mut self, xs: &[f32]) {
        self.ring.extend(xs);
    }

    /// Samples appended so far.
    pub fn count(&self) -> u64 {
        self.ring.count()
    }

    /// The timing-band signal of the `len` samples ending at absolute index `end`, oldest
    /// first, filtering what is not yet (`None` if they are no longer all held).
    pub fn banded(&mut self, end: u64, len: usize) -> Option<&[f32]> {
        let first = (end + 1).checked_sub(len as u64)?;
        if first < self.ring.oldest().max(self.clean_from) || end >= self.ring.count() {
            return None;
        }
        let oldest = self.ring.oldest().max(self.clean_from);
        let continues = self.filtered_to + TIMING_PREROLL as u64 >= first
            && self.filtered_to >= oldest
            && self.filtered_to <= end + 1;
        let from = if continues {
            self.filtered_to
        } else {
            // Too far back, or no longer held: the filter starts from rest.
            self.bandpass.reset();
            first.saturating_sub(TIMING_PREROLL as u64).max(oldest)
        };
        let fresh = usize::try_from(end + 1 - from.min(end + 1)).ok()?;
        if fresh > 0 {
            let s = self.ring.stretch_mut(end, fresh)?;
            self.bandpass.process_block(s);
        }
        self.filtered_to = self.filtered_to.max(end + 1);
        self.ring.stretch(end, len)
    }
}

impl<const W: usize> Default for TimingRing<W> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    /// Windows and stretches read back exactly the samples pushed, whatever the block
    /// sizes and wherever the ring wraps; what is no longer held is refused.
    #[test]
    fn reads_back_what_was_pushed() {
        let mut r = SignalRing::<24>::new();
        let signal: [f32; 500] = core::array::from_fn(|i| i as f32 + 1.0);
        let mut pushed = 0usize;
        for (k, len) in [1usize, 5, 13, 47, 2, 100, 31, 64, 3]
            .iter()
            .cycle()
            .enumerate()
        {
            let len = (*len).min(signal.len() - pushed);
            if len == 0 {
                break;
            }
            r.extend(&signal[pushed..pushed + len]);
            pushed += len;
            assert_eq!(r.count(), pushed as u64);
            for end in pushed.saturating_sub(48)..pushed {
                let w = r.window::<7>(end as u64).map(|w| w.to_array());
                let want: [f32; 7] = core::array::from_fn(|j| {
                    (end + j + 1).checked_sub(7).map_or(0.0, |i| signal[i])
                });
                if end + 1 + 41 >= pushed {
                    assert_eq!(w, Some(want), "window ending at {end} after {pushed}");
                } else {
                    assert_eq!(
                        w, None,
                        "window ending at {end} after {pushed}: overwritten"
                    );
                }
            }
            assert_eq!(r.window::<7>(pushed as u64), None, "future");
            if pushed > 48 {
                assert_eq!(r.window::<7>((pushed - 49) as u64), None, "gone");
            }
            if k % 2 == 0 && pushed >= 20 {
                let end = pushed - 1 - k % 5;
                let s = r.stretch(end as u64, 20).unwrap().to_vec();
                assert_eq!(s, signal[end - 19..=end].to_vec(), "stretch to {end}");
                assert_eq!(r.stretch(end as u64, 49), None);
            }
        }
        assert_eq!(pushed, 500);
        assert_eq!(r.window::<49>(499), None, "longer than the ring");
    }

    /// The detection envelope of a window across the ring's wrap has the bits of the same
    /// window copied out in one piece.
    #[test]
    fn envelope_across_the_wrap_matches_a_copy() {
        let taps = crate::envelope::HilbertTaps::<63>::new().unwrap();
        let mut rng = crate::testing::Lcg(11);
        let mut r = SignalRing::<64>::new();
        let (mut whole, mut wrapped) = (0, 0);
        for _ in 0..20 {
            let block: [f32; 29] = core::array::from_fn(|_| rng.gauss() as f32);
            r.extend(&block);
            for end in r.count().saturating_sub(60)..r.count() {
                let Some(w) = r.window::<63>(end) else {
                    continue;
                };
                match w {
                    Window::Whole(_) => whole += 1,
                    Window::Wrapped(..) => wrapped += 1,
                }
                let copy = w.to_array();
                assert_eq!(taps.at_window(&w).to_bits(), taps.at(&copy).to_bits());
            }
        }
        assert!(
            whole > 100 && wrapped > 100,
            "{whole} whole, {wrapped} wrapped"
        );
    }

    /// The timing ring's lazily filtered captures are the band-passed signal: bit for bit a
    /// continuous band-pass where captures follow each other within the preroll (or
    /// overlap), and a band-pass started from rest [`TIMING_PREROLL`] samples before the
    /// capture where they do not; what is no longer held is refused.
    #[test]
    fn timing_ring_captures_are_the_band_passed_signal() {
        let c = crate::biquad::butterworth_bandpass4(48_000.0, 7_000.0, 21_000.0).unwrap();
        let mut rng = crate::testing::Lcg(5);
        let x: [f32; 4000] = core::array::from_fn(|_| rng.gauss() as f32);
        // The reference: one continuous band-pass over everything.
        let mut cont = crate::biquad::Cascade::new(c);
        let mut y = x;
        cont.process_block(&mut y);
        let mut r = TimingRing::<256>::new();
        r.reset(Some(c));
        let mut pushed = 0usize;
        let push = |r: &mut TimingRing<256>, pushed: &mut usize, to: usize| {
            r.extend(&x[*pushed..to]);
            *pushed = to;
        };
        // A first capture within the preroll of the stream's start: filtered from sample 0.
        push(&mut r, &mut pushed, 300);
        let got = r.banded(299, 250).unwrap().to_vec();
        assert_eq!(got, y[50..300].to_vec());
        // Overlapping and contiguous captures continue the same filter.
        push(&mut r, &mut pushed, 420);
        assert_eq!(r.banded(409, 250).unwrap(), &y[160..410]);
        push(&mut r, &mut pushed, 500);
        assert_eq!(r.banded(499, 100).unwrap(), &y[400..500]);
        // A pause longer than the preroll: a fresh band-pass from rest, PREROLL before.
        push(&mut r, &mut pushed, 1200);
        let got = r.banded(1199, 150).unwrap().to_vec();
        let mut fresh = crate::biquad::Cascade::new(c);
        let mut z = x[1050 - TIMING_PREROLL..1200].to_vec();
        fresh.process_block(&mut z);
        assert_eq!(got, z[TIMING_PREROLL..].to_vec());
        // After its preroll a restarted filter is within 1e-3 of the continuous one.
        let worst = got
            .iter()
            .zip(&y[1050..1200])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-3, "{worst}");
        // Gone from the ring, or not yet arrived: refused.
        assert_eq!(r.banded(600, 100), None);
        assert_eq!(r.banded(1200, 10), None);
    }

    /// A band chosen mid-stream ([`TimingRing::rebase`]) serves raw history that was never
    /// filtered, and refuses a capture reaching back into what the old band filtered.
    #[test]
    fn timing_ring_rebased_mid_stream_serves_raw_history_and_never_mixes_bands() {
        let a = crate::biquad::butterworth_bandpass4(48_000.0, 2_000.0, 6_000.0).unwrap();
        let b = crate::biquad::butterworth_bandpass4(48_000.0, 7_000.0, 21_000.0).unwrap();
        let mut rng = crate::testing::Lcg(9);
        let x: [f32; 1000] = core::array::from_fn(|_| rng.gauss() as f32);
        let filtered = |c, range: core::ops::Range<usize>| {
            let mut f = crate::biquad::Cascade::new(c);
            let mut z = x[range].to_vec();
            f.process_block(&mut z);
            z
        };
        // No band yet (the demodulation band times): the ring holds raw samples only.
        let mut r = TimingRing::<256>::new();
        r.reset(None);
        r.extend(&x[..400]);
        r.rebase(a);
        let got = r.banded(399, 100).unwrap().to_vec();
        assert_eq!(
            got,
            filtered(a, 300 - TIMING_PREROLL..400)[TIMING_PREROLL..].to_vec()
        );
        // Another band from sample 400 on: what band `a` filtered is never served again.
        r.extend(&x[400..700]);
        r.rebase(b);
        assert_eq!(r.banded(449, 100), None);
        let got = r.banded(699, 100).unwrap().to_vec();
        assert_eq!(
            got,
            filtered(b, 600 - TIMING_PREROLL..700)[TIMING_PREROLL..].to_vec()
        );
    }

    #[test]
    fn start_reads_as_zero() {
        let mut r = SignalRing::<16>::new();
        r.extend(&[5.0, 6.0]);
        let w = r.window::<4>(1).map(|w| w.to_array());
        assert_eq!(w, Some([0.0, 0.0, 5.0, 6.0]));
        assert_eq!(r.stretch(1, 3), Some(&[0.0, 5.0, 6.0][..]));
        assert_eq!(r.stretch(2, 3), None);
    }
}
