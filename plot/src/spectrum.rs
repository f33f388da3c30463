//! The one-sided amplitude spectrum every figure and every dominant-frequency search uses.
//!
//! # Amplitude convention
//!
//! A sinusoid `A·sin(2π f t)` reads `A` at `f`: the value is a *peak* amplitude in the units
//! of the input (m/s² peak for an acceleration, envelope units peak for an envelope). Two
//! factors make that so, and both are in the scale `4 / n`:
//!
//! * the spectrum is one-sided: the power of the negative frequencies is folded onto the
//!   positive ones, ×2;
//! * the Hann window's coherent gain (its mean) is 1/2, so the windowed transform of a tone
//!   is half the unwindowed one, ×2.
//!
//! For a tone exactly on a bin the reading is `A·(n − 1)/n` (the mean of this symmetric Hann
//! window is `(n − 1)/(2n)`); halfway between two bins the window's scalloping loss lowers it
//! to about 0.85·A. The mean is removed first, so the 0 Hz bin holds only leakage.

use rustfft::{num_complex::Complex, FftPlanner};

/// Hann-windowed (symmetric, `0.5 − 0.5·cos(2π i/(n − 1))`), mean-removed, one-sided amplitude
/// spectrum of `x` sampled at `fs_hz`: `(frequency Hz, amplitude in x's units, peak)` for the
/// bins `k = 0 ..= n/2`, at `k·fs/n`. Empty for fewer than two samples.
pub fn amplitude_spectrum(x: &[f64], fs_hz: f64) -> Vec<(f64, f64)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
            Complex::new((v - mean) * w, 0.0)
        })
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    // One-sided ×2, Hann coherent gain 1/2 → ×2: a tone of amplitude A reads A.
    let scale = 4.0 / n as f64;
    buf.iter()
        .take(n / 2 + 1)
        .enumerate()
        .map(|(k, c)| (k as f64 * fs_hz / n as f64, c.norm() * scale))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `amp·sin(2π f t) + offset`, `n` samples at `fs`.
    fn tone(amp: f64, f: f64, offset: f64, n: usize, fs: f64) -> Vec<f64> {
        (0..n)
            .map(|i| offset + amp * (std::f64::consts::TAU * f * i as f64 / fs).sin())
            .collect()
    }

    fn peak(s: &[(f64, f64)]) -> (f64, f64) {
        s.iter()
            .copied()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap()
    }

    #[test]
    fn a_tone_on_a_bin_reads_its_amplitude() {
        // 2.5 m/s² peak at 250 Hz (bin 50 of 4000 samples at 20 kHz), on a 7 m/s² offset.
        let (fs, n) = (20_000.0, 4000);
        let s = amplitude_spectrum(&tone(2.5, 250.0, 7.0, n, fs), fs);
        assert_eq!(s.len(), n / 2 + 1);
        let (f, a) = peak(&s);
        assert_eq!(f, 250.0);
        assert!((a - 2.5).abs() < 2.5 * 1e-3, "{a} m/s² peak for 2.5");
        // Without the mean removed the 0 Hz bin would read about 14 (twice the offset).
        assert!(s[0].1 < 1e-6, "the mean is removed: {}", s[0].1);
    }

    #[test]
    fn a_tone_between_bins_reads_within_the_scalloping_loss() {
        let (fs, n) = (1000.0, 1000);
        let s = amplitude_spectrum(&tone(1.0, 100.5, 0.0, n, fs), fs);
        let (f, a) = peak(&s);
        assert!((f - 100.5).abs() <= 0.5, "{f}");
        assert!((0.84..=1.0).contains(&a), "{a}");
    }

    #[test]
    fn too_short_is_empty() {
        assert!(amplitude_spectrum(&[], 1.0).is_empty());
        assert!(amplitude_spectrum(&[1.0], 1.0).is_empty());
        assert_eq!(amplitude_spectrum(&[1.0, 2.0], 1.0).len(), 2);
    }
}
