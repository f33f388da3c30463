//! Band selection by envelope kurtosis: a fixed-memory kurtogram.
//!
//! A bank of `B` overlapping band-pass bands spans `[low_hz, high_hz]` on a geometric grid:
//! with `r = (high/low)^(1/(B+1))`, band `i` is `[low·rⁱ, low·rⁱ⁺²]` (each band is `r²` wide
//! and overlaps its neighbours by half, so a resonance is never only at a band edge).
//! Every band runs a 4th-order Butterworth band-pass (2 HP + 2 LP sections) and a square-law
//! envelope (power low-pass at half the band's lower edge). Over a learning window the bank
//! accumulates the first two moments of the squared envelope `p = e²` (no buffers; block
//! sums of [`MOMENT_BLOCK`] samples folded into running means keep `f32` precise) and
//! reports the band with the largest envelope kurtosis `E[e⁴]/E[e²]² = E[p²]/E[p]²`
//! (scale-free: a stationary tone scores ≈ 1, Gaussian noise ≈ 1–2, repetitive impulses far
//! more).
//!
//! Cost while learning: `B` × 5 biquads + a few flops per sample; after the
//! window closes the bank does nothing and can be dropped from the per-sample path.

use crate::biquad::{butterworth_bandpass4, Cascade, Coeffs, DesignError};
use crate::envelope::{EnvelopeError, SquareLawEnvelope};
use core::fmt;

/// Samples summed in `f32` before being folded into the running means.
pub const MOMENT_BLOCK: u32 = 256;

/// Why a band bank could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum BankError {
    /// `B` is zero.
    NoBands,
    /// The learning window is empty.
    NoLearning,
    /// A band filter could not be designed (range above Nyquist, non-finite, …).
    Design(DesignError),
}

impl fmt::Display for BankError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoBands => f.write_str("band bank needs at least one band"),
            Self::NoLearning => f.write_str("band selection needs a non-empty learning window"),
            Self::Design(_) => f.write_str("a band filter cannot be designed"),
        }
    }
}

impl core::error::Error for BankError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Design(e) => Some(e),
            _ => None,
        }
    }
}

impl From<DesignError> for BankError {
    fn from(e: DesignError) -> Self {
        Self::Design(e)
    }
}

impl From<EnvelopeError> for BankError {
    fn from(e: EnvelopeError) -> Self {
        match e {
            EnvelopeError::Design(d) => Self::Design(d),
            EnvelopeError::BadLength => Self::Design(DesignError::NonPositive),
        }
    }
}

/// Streaming raw moments `E[p]`, `E[p²]` of a non-negative quantity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Moments {
    block_p: f32,
    block_p2: f32,
    block_n: u32,
    mean_p: f32,
    mean_p2: f32,
    blocks: u32,
}

impl Moments {
    /// No values yet (what [`Default`] gives, as a `const`).
    pub const ZERO: Self = Self {
        block_p: 0.0,
        block_p2: 0.0,
        block_n: 0,
        mean_p: 0.0,
        mean_p2: 0.0,
        blocks: 0,
    };

    /// Add one value (non-finite values are ignored).
    #[inline]
    pub fn push(&mut self, p: f32) {
        if p.is_finite() {
            self.push_finite(p);
        }
    }

    /// [`Moments::push`] for a value the caller has already checked to be finite.
    #[inline]
    fn push_finite(&mut self, p: f32) {
        self.block_p += p;
        self.block_p2 += p * p;
        self.block_n += 1;
        if self.block_n >= MOMENT_BLOCK {
            self.close_block();
        }
    }

    fn close_block(&mut self) {
        let n = MOMENT_BLOCK as f32;
        self.blocks += 1;
        let k = 1.0 / self.blocks as f32;
        self.mean_p += (self.block_p / n - self.mean_p) * k;
        self.mean_p2 += (self.block_p2 / n - self.mean_p2) * k;
        self.block_p = 0.0;
        self.block_p2 = 0.0;
        self.block_n = 0;
    }

    /// `E[p²]/E[p]²` over the complete blocks so far (`None` before the first block or if
    /// the mean is zero).
    pub fn kurtosis(&self) -> Option<f32> {
        let k = self.mean_p2 / (self.mean_p * self.mean_p);
        (self.blocks > 0 && self.mean_p > 0.0 && k.is_finite()).then_some(k)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Band {
    filter: Cascade<4>,
    env: SquareLawEnvelope,
    low_hz: f32,
    high_hz: f32,
    moments: Moments,
}

/// `B` candidate bands with streaming kurtosis over a learning window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandBank<const B: usize> {
    bands: [Band; B],
    remaining: u32,
    /// The learning window, samples.
    learning: u32,
    selected: Option<usize>,
}

/// The outcome of band selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Selection {
    /// Index of the band in the bank.
    pub index: usize,
    /// Band lower edge, Hz.
    pub low_hz: f32,
    /// Band upper edge, Hz.
    pub high_hz: f32,
    /// Its envelope kurtosis `E[e⁴]/E[e²]²`.
    pub kurtosis: f32,
}

impl<const B: usize> BandBank<B> {
    /// A bank with identity bands that is not learning (a `const`, for estimators built in
    /// place; [`BandBank::configure`] sets it up).
    pub const IDLE: Self = Self {
        bands: [Band {
            filter: Cascade::IDENTITY,
            env: SquareLawEnvelope::with_lowpass(Coeffs::IDENTITY),
            low_hz: 0.0,
            high_hz: 0.0,
            moments: Moments::ZERO,
        }; B],
        remaining: 0,
        learning: 0,
        selected: None,
    };

    /// A bank spanning `[low_hz, high_hz]` at `fs_hz` that learns for `learning_samples`.
    pub fn new(
        fs_hz: f32,
        low_hz: f32,
        high_hz: f32,
        learning_samples: u32,
    ) -> Result<Self, BankError> {
        let mut bank = Self::IDLE;
        bank.configure(fs_hz, low_hz, high_hz, learning_samples)?;
        Ok(bank)
    }

    /// Become, in place, the bank [`BandBank::new`] would build from the same inputs (on
    /// error the bank is left as it was).
    pub fn configure(
        &mut self,
        fs_hz: f32,
        low_hz: f32,
        high_hz: f32,
        learning_samples: u32,
    ) -> Result<(), BankError> {
        if B == 0 {
            return Err(BankError::NoBands);
        }
        if learning_samples == 0 {
            return Err(BankError::NoLearning);
        }
        // Validates finiteness, ordering and Nyquist for the whole span.
        butterworth_bandpass4(fs_hz, low_hz, high_hz)?;
        let band = |i: usize| {
            let (lo, hi) = bank_band_hz(low_hz, high_hz, B, i);
            Ok::<_, BankError>(Band {
                filter: Cascade::new(butterworth_bandpass4(fs_hz, lo, hi)?),
                env: SquareLawEnvelope::new(fs_hz, 0.5 * lo)?,
                low_hz: lo,
                high_hz: hi,
                moments: Moments::ZERO,
            })
        };
        // Every band is designed once to check it, then again into its place.
        for i in 0..B {
            band(i)?;
        }
        for (i, b) in self.bands.iter_mut().enumerate() {
            *b = band(i)?;
        }
        self.remaining = learning_samples;
        self.learning = learning_samples;
        self.selected = None;
        Ok(())
    }

    /// Feed one sample. Returns the selection once, on the sample that closes the learning
    /// window; afterwards the bank ignores its input. Non-finite samples are ignored.
    #[inline]
    pub fn process(&mut self, x: f32) -> Option<Selection> {
        if self.remaining == 0 || !x.is_finite() {
            return None;
        }
        // `x` is finite, so only the filter outputs need checking (the `_finite` variants),
        // and `power_finite` returns a finite, non-negative value.
        for b in self.bands.iter_mut() {
            let y = b.filter.process_finite(x);
            b.moments.push_finite(b.env.power_finite(y));
        }
        self.remaining -= 1;
        if self.remaining == 0 {
            self.selected = self.best();
            return self.selection();
        }
        None
    }

    /// Feed finite samples `xs` (the caller has checked them) a block at a time; the same
    /// as [`BandBank::process`] sample by sample (unless a filter overflows: then it is
    /// reset at the end of the block rather than at the sample), at about half the cost.
    /// Returns how many samples were used (fewer than `xs.len()` when the learning window
    /// closes inside the block) and the selection if it closed.
    pub fn process_block(&mut self, xs: &[f32]) -> (usize, Option<Selection>) {
        const BLOCK: usize = 32;
        let take = xs
            .len()
            .min(usize::try_from(self.remaining).unwrap_or(usize::MAX));
        let xs = xs.get(..take).unwrap_or_default();
        for part in xs.chunks(BLOCK) {
            let mut buf = [0.0f32; BLOCK];
            let Some(y) = buf.get_mut(..part.len()) else {
                continue;
            };
            for b in self.bands.iter_mut() {
                b.filter.process_into(part, (&mut *y, &mut []));
                for &v in y.iter() {
                    b.moments.push_finite(b.env.power_finite(v));
                }
            }
        }
        self.remaining -= u32::try_from(take).unwrap_or(self.remaining);
        if take > 0 && self.remaining == 0 {
            self.selected = self.best();
            return (take, self.selection());
        }
        (take, None)
    }

    /// Forget what was learnt and learn again for the same window (e.g. when the window
    /// closed without any band having a usable kurtosis: a silent start).
    pub fn restart(&mut self) {
        for b in self.bands.iter_mut() {
            b.filter.reset();
            b.env.reset();
            b.moments = Moments::default();
        }
        self.remaining = self.learning;
        self.selected = None;
    }

    fn best(&self) -> Option<usize> {
        let mut best: Option<(usize, f32)> = None;
        for (i, b) in self.bands.iter().enumerate() {
            if let Some(k) = b.moments.kurtosis() {
                if best.is_none_or(|(_, bk)| k > bk) {
                    best = Some((i, k));
                }
            }
        }
        best.map(|(i, _)| i)
    }

    /// True once the learning window is over.
    pub fn is_done(&self) -> bool {
        self.remaining == 0
    }

    /// The selected band (after the learning window, if any band had data).
    pub fn selection(&self) -> Option<Selection> {
        let i = self.selected?;
        let b = self.bands.get(i)?;
        Some(Selection {
            index: i,
            low_hz: b.low_hz,
            high_hz: b.high_hz,
            kurtosis: b.moments.kurtosis()?,
        })
    }

    /// Edges `(low_hz, high_hz)` of band `i`.
    pub fn band_hz(&self, i: usize) -> Option<(f32, f32)> {
        self.bands.get(i).map(|b| (b.low_hz, b.high_hz))
    }

    /// Envelope kurtosis of band `i` so far.
    pub fn kurtosis(&self, i: usize) -> Option<f32> {
        self.bands.get(i).and_then(|b| b.moments.kurtosis())
    }
}

/// Band `i` of a bank of `bands` spanning `[low_hz, high_hz]` (see the module docs): `[low·rⁱ,
/// low·rⁱ⁺²]`, its upper edge at most `high_hz`, `r = (high/low)^(1/(bands+1))`, Hz.
pub fn bank_band_hz(low_hz: f32, high_hz: f32, bands: usize, i: usize) -> (f32, f32) {
    let r = libm::powf(high_hz / low_hz, 1.0 / (bands as f32 + 1.0));
    let lo = low_hz * libm::powf(r, i as f32);
    (lo, (lo * r * r).min(high_hz))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use core::f32::consts::PI;

    /// Uniform noise in [-0.5, 0.5) from the test kit's LCG, summed in `f32`.
    struct Lcg(crate::testing::Lcg);
    impl Lcg {
        fn next(&mut self) -> f32 {
            self.0.uniform() as f32
        }
        /// Roughly Gaussian (sum of 4 uniforms), unit variance.
        fn gauss(&mut self) -> f32 {
            (self.next() + self.next() + self.next() + self.next()) * 1.732
        }
    }

    #[test]
    fn picks_the_band_of_the_3_khz_ringing() {
        let fs = 20_000.0f32;
        let mut bank = BandBank::<6>::new(fs, 1000.0, 0.45 * fs, (2.0 * fs) as u32).unwrap();
        let mut rng = Lcg(crate::testing::Lcg(7));
        let period = (fs / 27.7) as usize;
        let mut sel = None;
        for n in 0..(2.0 * fs) as usize {
            let t = (n % period) as f32 / fs;
            let ring = 2.0 * libm::expf(-t / 0.6e-3) * libm::sinf(2.0 * PI * 3000.0 * t);
            // Broadband noise plus a strong stationary tone at 6.5 kHz (more energy than the
            // impulses, but no impulsiveness).
            let tone = 1.5 * libm::sinf(2.0 * PI * 6500.0 * n as f32 / fs);
            if let Some(s) = bank.process(ring + 0.5 * rng.gauss() + tone) {
                sel = Some(s);
            }
        }
        let s = sel.unwrap();
        assert!(bank.is_done());
        assert_eq!(bank.selection(), Some(s));
        assert!(s.low_hz < 3000.0 && s.high_hz > 3000.0, "{s:?}");
        for i in 0..6 {
            let (lo, hi) = bank.band_hz(i).unwrap();
            assert!(lo < hi);
            assert!(bank.kurtosis(i).unwrap() <= s.kurtosis);
        }
        // After learning the bank ignores input.
        assert_eq!(bank.process(1.0), None);
    }

    /// Block processing selects the same band with the same kurtosis as sample by sample,
    /// whatever the block sizes, and stops exactly at the end of the window; `restart`
    /// learns again from scratch.
    #[test]
    fn blocks_equal_samples() {
        let fs = 20_000.0f32;
        let n = 5_000u32;
        let mut a = BandBank::<5>::new(fs, 1000.0, 0.45 * fs, n).unwrap();
        let mut b = a;
        let mut rng = Lcg(crate::testing::Lcg(3));
        let x: [f32; 6_000] = core::array::from_fn(|_| rng.gauss());
        let mut want = None;
        for &v in &x {
            if let Some(s) = a.process(v) {
                want = Some(s);
            }
        }
        let (mut at, mut got, mut used_total) = (0usize, None, 0usize);
        for len in [1usize, 31, 7, 1000, 64].iter().cycle() {
            if at >= x.len() {
                break;
            }
            let part = &x[at..(at + len).min(x.len())];
            let (used, sel) = b.process_block(part);
            assert!(used <= part.len());
            used_total += used;
            if sel.is_some() {
                got = sel;
            }
            at += part.len();
        }
        assert_eq!(used_total, n as usize);
        assert_eq!(got, want);
        assert!(want.is_some());
        b.restart();
        assert!(!b.is_done());
        assert_eq!(b.selection(), None);
        let (used, sel) = b.process_block(&x[..n as usize]);
        assert_eq!((used, sel), (n as usize, want));
    }

    #[test]
    fn tone_and_noise_have_low_kurtosis() {
        let fs = 48_000.0f32;
        let mut bank = BandBank::<4>::new(fs, 1000.0, 0.45 * fs, 48_000).unwrap();
        let mut rng = Lcg(crate::testing::Lcg(3));
        for n in 0..48_000 {
            let x = libm::sinf(2.0 * PI * 2000.0 * n as f32 / fs) + 0.1 * rng.gauss();
            bank.process(x);
        }
        for i in 0..4 {
            let k = bank.kurtosis(i).unwrap();
            assert!(k < 2.5, "band {i}: {k}");
        }
    }

    #[test]
    fn errors() {
        assert_eq!(
            BandBank::<0>::new(20_000.0, 1000.0, 9000.0, 10).err(),
            Some(BankError::NoBands)
        );
        assert_eq!(
            BandBank::<4>::new(20_000.0, 1000.0, 9000.0, 0).err(),
            Some(BankError::NoLearning)
        );
        assert_eq!(
            BandBank::<4>::new(20_000.0, 1000.0, 11_000.0, 10).err(),
            Some(BankError::Design(DesignError::AboveNyquist))
        );
        let mut m = Moments::default();
        assert_eq!(m.kurtosis(), None);
        m.push(f32::NAN);
        for _ in 0..MOMENT_BLOCK {
            m.push(2.0);
        }
        assert!((m.kurtosis().unwrap() - 1.0).abs() < 1e-6);
    }
}
