//! Turning a simulated trace into the signal a sensor would give: resampling to the output
//! rate, white noise at a stated SNR, and the dominant frequency of a spectrum.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// Resample a uniformly stepped signal (`step_s`) at `fs_hz` by linear interpolation: a
/// record spanning `D` seconds gives `round(D · fs)` samples at `k / fs`.
pub fn resample(x: &[f64], step_s: f64, fs_hz: f64) -> Vec<f64> {
    if x.is_empty() {
        return Vec::new();
    }
    let span = (x.len() - 1) as f64 * step_s;
    let n = ((span * fs_hz).round() as usize).max(1);
    (0..n)
        .map(|k| {
            let pos = k as f64 / fs_hz / step_s;
            let i = pos.floor() as usize;
            let frac = pos - i as f64;
            match (x.get(i), x.get(i + 1)) {
                (Some(a), Some(b)) => a + frac * (b - a),
                (Some(a), None) => *a,
                _ => 0.0,
            }
        })
        .collect()
}

/// Add white Gaussian noise so that signal power / noise power = `snr_db` (signal power is the
/// mean square of `x` over the whole record). Deterministic for a given `seed`.
pub fn add_noise(x: &mut [f64], snr_db: f64, seed: u64) {
    if x.is_empty() {
        return;
    }
    let power = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
    let sigma = (power / 10f64.powf(snr_db / 10.0)).sqrt();
    let Ok(normal) = Normal::new(0.0, sigma) else {
        return;
    };
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    for v in x.iter_mut() {
        *v += normal.sample(&mut rng);
    }
}

/// Amplitude spectrum of `x` sampled at `fs_hz`: `(frequency_hz, amplitude)` pairs up to the
/// Nyquist frequency, a sinusoid of amplitude A reading A (m/s² peak for an acceleration); see
/// [`spallgauge_plot::amplitude_spectrum`] for the window and the scaling. Empty for fewer than
/// four samples.
pub fn spectrum(x: &[f64], fs_hz: f64) -> Vec<(f64, f64)> {
    if x.len() < 4 {
        return Vec::new();
    }
    spallgauge_plot::amplitude_spectrum(x, fs_hz)
}

/// Frequency of the largest spectral peak above `min_hz`, refined by parabolic interpolation
/// of the log magnitude, Hz.
pub fn dominant_frequency_hz(x: &[f64], fs_hz: f64, min_hz: f64) -> Option<f64> {
    let s = spectrum(x, fs_hz);
    let (k, _) = s
        .iter()
        .enumerate()
        .filter(|(_, (f, _))| *f >= min_hz)
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))?;
    let df = fs_hz / x.len() as f64;
    let mag = |i: usize| s.get(i).map(|p| p.1.max(1e-300).ln());
    let offset = match (k.checked_sub(1).and_then(mag), mag(k), mag(k + 1)) {
        (Some(a), Some(b), Some(c)) if (a - 2.0 * b + c).abs() > 0.0 => {
            0.5 * (a - c) / (a - 2.0 * b + c)
        }
        _ => 0.0,
    };
    Some((k as f64 + offset.clamp(-0.5, 0.5)) * df)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominant_frequency_of_a_sine() {
        let fs = 20_000.0;
        let x: Vec<f64> = (0..4000)
            .map(|i| (2.0 * std::f64::consts::PI * 2812.0 * i as f64 / fs).sin())
            .collect();
        let f = dominant_frequency_hz(&x, fs, 10.0).unwrap();
        assert!((f - 2812.0).abs() < 2.0, "{f}");
    }

    #[test]
    fn spectrum_reads_the_peak_amplitude() {
        // 3 m/s² peak at 1 kHz, on a bin of 2000 samples at 20 kHz.
        let fs = 20_000.0;
        let x: Vec<f64> = (0..2000)
            .map(|i| 3.0 * (2.0 * std::f64::consts::PI * 1000.0 * i as f64 / fs).sin())
            .collect();
        let s = spectrum(&x, fs);
        let (f, a) = s
            .iter()
            .copied()
            .max_by(|p, q| p.1.total_cmp(&q.1))
            .unwrap();
        assert_eq!(f, 1000.0);
        assert!((a - 3.0).abs() < 3e-3, "{a} m/s² peak for 3");
        assert!(spectrum(&x[..3], fs).is_empty());
    }

    #[test]
    fn resample_keeps_a_line() {
        let x: Vec<f64> = (0..101).map(|i| i as f64 * 1e-5).collect();
        let y = resample(&x, 1e-5, 20_000.0);
        assert_eq!(y.len(), 20);
        for (k, v) in y.iter().enumerate() {
            assert!((v - k as f64 / 20_000.0).abs() < 1e-12);
        }
    }

    #[test]
    fn noise_has_the_stated_snr() {
        let mut x: Vec<f64> = (0..100_000).map(|i| (i as f64 * 0.1).sin()).collect();
        let clean = x.clone();
        add_noise(&mut x, 0.0, 7);
        let noise: f64 = x
            .iter()
            .zip(&clean)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / x.len() as f64;
        assert!((noise / 0.5 - 1.0).abs() < 0.03, "{noise}");
    }
}
