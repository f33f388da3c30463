//! Envelope detection for firmware.
//!
//! [`HilbertEnvelope`] is the estimator's detector: a windowed FIR Hilbert transformer of
//! odd length `N` (antisymmetric, every other tap zero, so only `(N+1)/4` multiplies per
//! sample) gives the quadrature signal, the in-phase branch is the input delayed by the
//! same `(N−1)/2` samples, and the envelope is `√(I² + Q²)`.
//!
//! Why this one (for impulses ringing in a 1.5–5 kHz band at 20–48 kHz): the analytic
//! envelope adds no smoothing of its own beyond the band-pass, its delay is an exact integer
//! constant (`(N−1)/2` samples, shared by every impulse so it cancels in an interval), and
//! its 2·f_c ripple is set by the FIR's passband ripple (< 1 % with the Hamming design used
//! here). A square-law detector (`x²` + low-pass, [`SquareLawEnvelope`]) needs a low-pass
//! well below 2·f_c to kill the carrier ripple, which smears each impulse over ~1/f_lp and
//! makes two impulses 0.4–1.5 ms apart merge; it is kept only as the cheap detector of the
//! band-selection bank, where timing does not matter.
//!
//! Choose `N` so that the band's lower edge is above ≈ 2.5·fs/N: `N = 63` covers 1.5 kHz
//! at 48 kHz and 0.8 kHz at 20 kHz.

use crate::biquad::{Biquad, Coeffs, DesignError, BUTTERWORTH2_Q};
use core::f64::consts::PI;
use core::fmt;

/// Why an envelope detector could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnvelopeError {
    /// The FIR length `N` must be odd and at least 7.
    BadLength,
    /// The smoothing filter of a square-law detector could not be designed.
    Design(DesignError),
}

impl fmt::Display for EnvelopeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadLength => f.write_str("Hilbert FIR length must be odd and at least 7"),
            Self::Design(e) => write!(f, "envelope smoothing filter: {e}"),
        }
    }
}

impl From<DesignError> for EnvelopeError {
    fn from(e: DesignError) -> Self {
        Self::Design(e)
    }
}

/// Analytic-signal envelope with an `N`-tap FIR Hilbert transformer (`N` odd, ≥ 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HilbertEnvelope<const N: usize> {
    /// `coeffs[i]` is the tap at offset `k = 2i + 1` from the centre; only `(N+1)/4` used.
    coeffs: [f32; N],
    /// Delay line written twice (`[0][pos]` and `[1][pos]`), so that the last `N` inputs
    /// are always one contiguous slice of the flattened array: no wrap-around per tap.
    buf: [[f32; N]; 2],
    pos: usize,
}

impl<const N: usize> HilbertEnvelope<N> {
    /// Design the Hamming-windowed Hilbert transformer.
    pub fn new() -> Result<Self, EnvelopeError> {
        if N < 7 || N % 2 == 0 {
            return Err(EnvelopeError::BadLength);
        }
        let m = (N - 1) / 2;
        let mut coeffs = [0.0f32; N];
        for (i, c) in coeffs.iter_mut().enumerate().take(Self::taps()) {
            let k = (2 * i + 1) as f64;
            let w = 0.54 + 0.46 * libm::cos(PI * k / (m as f64 + 1.0));
            *c = (2.0 / (PI * k) * w) as f32;
        }
        Ok(Self {
            coeffs,
            buf: [[0.0; N]; 2],
            pos: 0,
        })
    }

    /// Number of distinct non-zero taps (odd offsets `1, 3, … ≤ (N−1)/2`).
    const fn taps() -> usize {
        (N + 1) / 4
    }

    /// Delay of the envelope relative to the input, samples (`(N−1)/2`).
    pub const fn delay_samples() -> usize {
        (N - 1) / 2
    }

    /// Clear the delay line.
    pub fn reset(&mut self) {
        self.buf = [[0.0; N]; 2];
        self.pos = 0;
    }

    /// Magnitude response of the quadrature branch at `f_hz` for sample rate `fs_hz`
    /// (1.0 in the passband).
    pub fn quadrature_gain(&self, fs_hz: f32, f_hz: f32) -> f32 {
        let w = 2.0 * PI * f64::from(f_hz) / f64::from(fs_hz);
        let s: f64 = (0..Self::taps())
            .zip(self.coeffs.iter())
            .map(|(i, &c)| f64::from(c) * libm::sin(w * (2 * i + 1) as f64))
            .sum();
        (2.0 * s).abs() as f32
    }

    /// Push one sample; returns the envelope `(N−1)/2` samples back. A non-finite sample is
    /// not stored and returns `0.0`.
    #[inline]
    pub fn process(&mut self, x: f32) -> f32 {
        if !x.is_finite() {
            return 0.0;
        }
        let pos = self.pos;
        self.pos = if pos + 1 >= N { 0 } else { pos + 1 };
        let flat = self.buf.as_flattened_mut();
        if let Some(v) = flat.get_mut(pos) {
            *v = x;
        }
        if let Some(v) = flat.get_mut(pos + N) {
            *v = x;
        }
        // The last N inputs, oldest first: w[N−1] is `x`, w[m] the centre tap. As a
        // fixed-size array the constant-trip loop below needs no bounds checks.
        let Some(w) = flat
            .get(pos + 1..pos + 1 + N)
            .and_then(|w| <&[f32; N]>::try_from(w).ok())
        else {
            return 0.0;
        };
        let m = Self::delay_samples();
        let i = w.get(m).copied().unwrap_or(0.0);
        let mut q = 0.0f32;
        for j in 0..Self::taps() {
            let k = 2 * j + 1;
            let c = self.coeffs.get(j).copied().unwrap_or(0.0);
            let a = w.get(m.wrapping_sub(k)).copied().unwrap_or(0.0);
            let b = w.get(m + k).copied().unwrap_or(0.0);
            q += c * (a - b);
        }
        let e = libm::sqrtf(i * i + q * q);
        if e.is_finite() {
            e
        } else {
            self.reset();
            0.0
        }
    }
}

/// Square-law envelope: `√(2 · LP(x²))` with a 2nd-order Butterworth low-pass. Cheap, but
/// it smooths impulses (see the module documentation); used for band selection only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquareLawEnvelope {
    lp: Biquad,
}

impl SquareLawEnvelope {
    /// Detector whose power low-pass has corner `smoothing_hz` at sample rate `fs_hz`.
    pub fn new(fs_hz: f32, smoothing_hz: f32) -> Result<Self, EnvelopeError> {
        Ok(Self {
            lp: Biquad::new(Coeffs::lowpass(fs_hz, smoothing_hz, BUTTERWORTH2_Q)?),
        })
    }

    /// Detector with a given power low-pass (e.g. [`Coeffs::IDENTITY`] for raw `x²`).
    pub const fn with_lowpass(c: Coeffs) -> Self {
        Self { lp: Biquad::new(c) }
    }

    /// Clear the state.
    pub fn reset(&mut self) {
        self.lp.reset();
    }

    /// Push one sample; returns the smoothed power `LP(x²)` (non-negative).
    #[inline]
    pub fn power(&mut self, x: f32) -> f32 {
        self.lp.process(x * x).max(0.0)
    }

    /// Push one sample; returns the envelope `√(2·LP(x²))`.
    #[inline]
    pub fn process(&mut self, x: f32) -> f32 {
        libm::sqrtf(2.0 * self.power(x))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn passband_is_flat() {
        let h = HilbertEnvelope::<63>::new().unwrap();
        for (fs, lo, hi) in [
            (20_000.0f32, 800.0f32, 9200.0f32),
            (48_000.0, 1500.0, 21_600.0),
        ] {
            let mut f = lo;
            while f <= hi {
                let g = h.quadrature_gain(fs, f);
                assert!((g - 1.0).abs() < 0.012, "fs {fs} f {f}: {g}");
                f += 50.0;
            }
        }
        assert_eq!(
            HilbertEnvelope::<8>::new().err(),
            Some(EnvelopeError::BadLength)
        );
        assert_eq!(
            HilbertEnvelope::<5>::new().err(),
            Some(EnvelopeError::BadLength)
        );
    }

    /// The envelope of `(1 + 0.5 cos 2π·40t)·sin 2π·3000t` at 20 kHz recovers the
    /// modulation, delayed by `(N−1)/2` samples, within 1.5 % of the carrier amplitude.
    #[test]
    fn recovers_am_modulation() {
        let fs = 20_000.0f64;
        let mut h = HilbertEnvelope::<63>::new().unwrap();
        let d = HilbertEnvelope::<63>::delay_samples();
        let m = |n: f64| 1.0 + 0.5 * libm::cos(2.0 * PI * 40.0 * n / fs);
        let mut worst = 0.0f64;
        for n in 0..20_000usize {
            let t = n as f64;
            let x = m(t) * libm::sin(2.0 * PI * 3000.0 * t / fs + 0.3);
            let e = f64::from(h.process(x as f32));
            if n > 2 * d {
                worst = worst.max((e - m(t - d as f64)).abs());
            }
        }
        assert!(worst < 0.015, "worst envelope error {worst}");

        // The square-law detector follows too, but only to within its carrier ripple.
        let mut s = SquareLawEnvelope::new(fs as f32, 500.0).unwrap();
        let mut worst_sq = 0.0f64;
        for n in 0..20_000usize {
            let t = n as f64;
            let x = m(t) * libm::sin(2.0 * PI * 3000.0 * t / fs);
            let e = f64::from(s.process(x as f32));
            if n > 1000 {
                let err = (0..40)
                    .map(|lag| (e - m(t - f64::from(lag))).abs())
                    .fold(f64::INFINITY, f64::min);
                worst_sq = worst_sq.max(err);
            }
        }
        assert!(worst_sq < 0.1, "square-law error {worst_sq}");
    }

    #[test]
    fn non_finite_is_skipped() {
        let mut a = HilbertEnvelope::<31>::new().unwrap();
        let mut b = a;
        for n in 0..200 {
            let x = libm::sinf(n as f32 * 0.9);
            assert_eq!(b.process(f32::NAN), 0.0);
            assert_eq!(a.process(x), b.process(x));
        }
        let mut s = SquareLawEnvelope::new(20_000.0, 500.0).unwrap();
        assert_eq!(s.process(f32::NEG_INFINITY), 0.0);
        assert!(SquareLawEnvelope::new(20_000.0, 15_000.0).is_err());
    }
}
