//! Dual-impulse timing inside a captured pulse.
//!
//! [`dual_impulse`] (one capture on its own; the estimator instead times each pulse near
//! where the average of many shows the entry, [`crate::template`]) finds, inside a capture,
//! the largest envelope maximum and the
//! largest other maximum at least `min_gap_s` (and at most `max_gap_s`) away from it, and
//! refines each to a fraction of a sample (see [`Refine`]). The interval is their separation;
//! the envelope's group delay is common to both and cancels. [`Locate::Rise`] times the
//! rising edges instead.
//!
//! **Accuracy on model recordings** (`tests/tests/estimator_e2e.rs`: NU1007 model, 16 cases,
//! off-grid size/load/speed, a softer and more damped seat, noise to 0 dB in band), envelope
//! interval − event interval (δ sign changes, what the table stores):
//!
//! | method | long intervals (> 1.5 ms) | short intervals (0.55–1.3 ms) | size MAE |
//! |---|---|---|---|
//! | [`Locate::Peak`] (default) | −11 … +1 µs | −25 … +24 µs | 0.99 % |
//! | [`Locate::Rise`] 50 % | −30 … −9 µs | −32 … +0.5 µs | 1.19 % |
//! | [`Locate::Rise`] 30 % / 70 % | −36 … −18 / −26 … −3 µs | −41 … −8 / −33 … +6 µs | 1.42 / 1.11 % |
//!
//! The rising edges of the two impulses differ in shape (losing and regaining compression
//! are not mirror images once filtered), so the rise method carries a bias of its own even
//! without overlap; the peaks do not. For short intervals the two ringing responses overlap
//! and interfere with a phase `ω·T` that is the same in every pulse, so the bias does not
//! average out (it depends on the rig's resonance, hence is not subtracted). The estimator
//! carries it as a systematic timing tolerance in its size bounds.

use core::f32::consts::PI;
use core::fmt;

/// Sub-sample refinement of an envelope maximum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refine {
    /// Parabola through the 3 samples around the maximum.
    Parabolic,
    /// Parabola through the logarithm of the 3 samples (exact for a Gaussian peak).
    LogParabolic,
    /// Maximum of the band-limited interpolation of the squared envelope `e²` (which is
    /// band-limited to the band's width when `e` is an analytic envelope), found by golden
    /// section search over ±1 sample on a windowed-sinc kernel of ±[`SINC_HALF`] samples.
    Sinc,
}

/// Half-length of the interpolation kernel of [`Refine::Sinc`], samples.
pub const SINC_HALF: usize = 8;

/// Default [`TimingConfig::max_valley`].
pub const DEFAULT_MAX_VALLEY: f32 = 0.7;

/// Dual-impulse search settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingConfig {
    /// Envelope sample rate, Hz.
    pub fs_hz: f32,
    /// The two maxima must be more than this apart, s (docs/model.md §6: 0.15 ms).
    pub min_gap_s: f32,
    /// … and at most this apart, s.
    pub max_gap_s: f32,
    /// Refinement method of the maxima.
    pub refine: Refine,
    /// Which feature of each impulse is timed.
    pub locate: Locate,
    /// The envelope must dip between the two maxima to at most this fraction of the smaller
    /// one (a prominence test: ripple on one impulse's decay is not a second impulse).
    /// `1.0` disables the test.
    pub max_valley: f32,
}

/// Which feature of each impulse's envelope is timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Locate {
    /// The envelope maximum (docs/model.md §6), refined by [`TimingConfig::refine`].
    Peak,
    /// The rising edge: the last crossing before the maximum of
    /// `base + fraction·(peak − base)`, linearly interpolated. `base` is the envelope minimum
    /// before the impulse (for the later impulse: between the two maxima; for the earlier one:
    /// over `min_gap_s` before it).
    Rise {
        /// Fraction of the rise, in `(0, 1)`.
        fraction: f32,
    },
    /// The maximum, less the event's rise time from `fraction` of its height to the peak
    /// (as for [`Locate::Rise`]): in one capture the same interval as [`Locate::Rise`]; the
    /// streaming estimator subtracts the running mean of the two rise times' difference
    /// over the last captures instead of each capture's own, so the intervals scatter as
    /// little as the peaks' while their mean is the rising edges' (docs/design.md,
    /// "Timing in any band").
    PeakLessRise {
        /// Fraction of the rise, in `(0, 1)`.
        fraction: f32,
    },
}

impl Locate {
    /// The fraction of the rise this method times at, if any.
    pub const fn fraction(self) -> Option<f32> {
        match self {
            Locate::Peak => None,
            Locate::Rise { fraction } | Locate::PeakLessRise { fraction } => Some(fraction),
        }
    }
}

impl TimingConfig {
    /// Defaults at `fs_hz`: gap in `(0.15 ms, 2.5 ms]`, [`Refine::LogParabolic`] (as accurate
    /// as [`Refine::Sinc`] in the tests, and cheaper).
    pub const fn new(fs_hz: f32) -> Self {
        Self {
            fs_hz,
            min_gap_s: 0.15e-3,
            max_gap_s: 2.5e-3,
            refine: Refine::LogParabolic,
            locate: Locate::Peak,
            max_valley: DEFAULT_MAX_VALLEY,
        }
    }
}

/// Why no dual impulse was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimingError {
    /// The capture has no local maximum.
    NoPeak,
    /// No second maximum lies between `min_gap_s` and `max_gap_s` from the largest.
    NoSecondPeak,
    /// The [`TimingConfig`] field named (`fs_hz`, `min_gap_s`, `max_gap_s`, or `locate` for
    /// a rise fraction outside `(0, 1)`) is out of range.
    BadParameter(&'static str),
}

impl fmt::Display for TimingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoPeak => f.write_str("no envelope maximum in the capture"),
            Self::NoSecondPeak => {
                f.write_str("no second envelope maximum at an admissible distance")
            }
            Self::BadParameter(name) => write!(f, "timing `{name}` is out of range"),
        }
    }
}

impl core::error::Error for TimingError {}

/// Two impulses found in a capture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualImpulse {
    /// Time of the earlier maximum from the start of the capture, s.
    pub first_s: f32,
    /// Time of the later maximum from the start of the capture, s.
    pub second_s: f32,
    /// `second_s − first_s`, s.
    pub interval_s: f32,
    /// Envelope at the earlier maximum.
    pub first_amp: f32,
    /// Envelope at the later maximum.
    pub second_amp: f32,
}

/// Find and time the dual impulse in envelope capture `env`.
pub fn dual_impulse(env: &[f32], cfg: &TimingConfig) -> Result<DualImpulse, TimingError> {
    let ok = |x: f32| x.is_finite() && x > 0.0;
    if !ok(cfg.fs_hz) {
        return Err(TimingError::BadParameter("fs_hz"));
    }
    if !(cfg.min_gap_s.is_finite() && cfg.min_gap_s >= 0.0) {
        return Err(TimingError::BadParameter("min_gap_s"));
    }
    if !ok(cfg.max_gap_s) {
        return Err(TimingError::BadParameter("max_gap_s"));
    }
    let min_gap = cfg.min_gap_s * cfg.fs_hz;
    let max_gap = cfg.max_gap_s * cfg.fs_hz;
    let maxima = || {
        env.windows(3).enumerate().filter_map(|(i, w)| match *w {
            [a, b, c] if b > a && b >= c => Some((i + 1, b)),
            _ => None,
        })
    };
    let (p1, a1) = maxima()
        .fold(None, |best: Option<(usize, f32)>, (i, v)| match best {
            Some((_, bv)) if bv >= v => best,
            _ => Some((i, v)),
        })
        .ok_or(TimingError::NoPeak)?;
    // The largest other maximum at an admissible distance whose valley (the envelope minimum
    // between it and the first) is deep enough; ties go to the earlier one. The valley is a
    // running minimum walking outward from `p1`, so the search is linear in the capture.
    let gate = Gate {
        p1,
        a1,
        min_gap,
        max_gap,
        max_valley: cfg.max_valley,
    };
    let right = gate.best(env, p1 + 1..env.len(), None);
    let best = gate.best(env, (1..p1).rev(), right);
    let (p2, a2) = best.ok_or(TimingError::NoSecondPeak)?;
    let (t1, t2) = match cfg.locate {
        Locate::Peak => (refine(env, p1, cfg.refine), refine(env, p2, cfg.refine)),
        Locate::Rise { fraction } | Locate::PeakLessRise { fraction } => {
            if !(fraction > 0.0 && fraction < 1.0) {
                return Err(TimingError::BadParameter("locate"));
            }
            let (pa, pb) = (p1.min(p2), p1.max(p2));
            let before = pa.saturating_sub((min_gap as usize).max(4));
            let base_a = min_over(env, before, pa);
            let base_b = min_over(env, pa, pb);
            let ta = rise(env, pa, base_a, fraction);
            let tb = rise(env, pb, base_b, fraction);
            if p1 <= p2 {
                (ta, tb)
            } else {
                (tb, ta)
            }
        }
    };
    let ((ta, aa), (tb, ab)) = if t1 <= t2 {
        ((t1, a1), (t2, a2))
    } else {
        ((t2, a2), (t1, a1))
    };
    Ok(DualImpulse {
        first_s: ta / cfg.fs_hz,
        second_s: tb / cfg.fs_hz,
        interval_s: (tb - ta) / cfg.fs_hz,
        first_amp: aa,
        second_amp: ab,
    })
}

/// The admission test of the second maximum of [`dual_impulse`].
struct Gate {
    p1: usize,
    a1: f32,
    min_gap: f32,
    max_gap: f32,
    max_valley: f32,
}

impl Gate {
    /// Walk outward from the first maximum over `ks` (all on one side, nearest first),
    /// keeping the valley as a running minimum, and return the best of `best` and the
    /// admissible maxima met (largest value; ties go to the earlier index).
    fn best(
        &self,
        env: &[f32],
        ks: impl Iterator<Item = usize>,
        mut best: Option<(usize, f32)>,
    ) -> Option<(usize, f32)> {
        let at = |k: usize| env.get(k).copied().unwrap_or(0.0);
        let mut valley = self.a1;
        for k in ks {
            let d = k.abs_diff(self.p1) as f32;
            if d > self.max_gap {
                break;
            }
            let v = at(k);
            valley = valley.min(v);
            let is_max = k >= 1 && k + 1 < env.len() && v > at(k - 1) && v >= at(k + 1);
            if d > self.min_gap && is_max && valley <= self.max_valley * v.min(self.a1) {
                match best {
                    Some((bi, bv)) if bv > v || (bv == v && bi < k) => {}
                    _ => best = Some((k, v)),
                }
            }
        }
        best
    }
}

/// Smallest envelope value in `env[from..=to]` (0 if empty).
pub(crate) fn min_over(env: &[f32], from: usize, to: usize) -> f32 {
    env.get(from..=to)
        .map_or(0.0, |w| {
            w.iter().copied().fold(f32::INFINITY, crate::num::min_of)
        })
        .min(env.get(to).copied().unwrap_or(0.0))
}

/// Last crossing (fractional sample) before maximum `p` of `base + fraction·(env[p] − base)`.
pub(crate) fn rise(env: &[f32], p: usize, base: f32, fraction: f32) -> f32 {
    let at = |k: usize| env.get(k).copied().unwrap_or(0.0);
    let level = base + fraction * (at(p) - base);
    let mut k = p;
    while k > 0 && at(k) > level {
        k -= 1;
    }
    let (a, b) = (at(k), at(k + 1));
    let frac = if b > a { (level - a) / (b - a) } else { 0.0 };
    k as f32 + frac.clamp(0.0, 1.0)
}

/// Vertex offset of the parabola through `(−1, a), (0, b), (1, c)`, clamped to ±0.5.
fn vertex(a: f32, b: f32, c: f32) -> f32 {
    let den = a - 2.0 * b + c;
    let d = if den < 0.0 { 0.5 * (a - c) / den } else { 0.0 };
    if d.is_finite() {
        d.clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

/// [`refine`] by [`Refine::LogParabolic`], the streaming estimator's method, on its own:
/// the estimator links neither the other methods nor their interpolation.
#[inline(never)]
pub(crate) fn refine_log_parabolic(env: &[f32], i: usize) -> f32 {
    let at = |k: usize| env.get(k).copied().unwrap_or(0.0);
    let (a, b, c) = (at(i.wrapping_sub(1)), at(i), at(i + 1));
    let x = i as f32;
    if a > 0.0 && b > 0.0 && c > 0.0 {
        x + vertex(libm::logf(a), libm::logf(b), libm::logf(c))
    } else {
        x + vertex(a, b, c)
    }
}

/// Refined position (in samples) of the local maximum of `env` at `i`.
pub fn refine(env: &[f32], i: usize, how: Refine) -> f32 {
    let at = |k: usize| env.get(k).copied().unwrap_or(0.0);
    let (a, b, c) = (at(i.wrapping_sub(1)), at(i), at(i + 1));
    let x = i as f32;
    match how {
        Refine::Parabolic => x + vertex(a, b, c),
        Refine::LogParabolic if a > 0.0 && b > 0.0 && c > 0.0 => {
            x + vertex(libm::logf(a), libm::logf(b), libm::logf(c))
        }
        Refine::LogParabolic => x + vertex(a, b, c),
        Refine::Sinc => {
            // Golden-section search for the maximum of the interpolated e² on [x−1, x+1].
            let f = |t: f32| interpolate_sq(env, t);
            let g = 0.618_034f32;
            let (mut lo, mut hi) = (x - 1.0, x + 1.0);
            let mut m1 = hi - g * (hi - lo);
            let mut m2 = lo + g * (hi - lo);
            let (mut f1, mut f2) = (f(m1), f(m2));
            for _ in 0..24 {
                if f1 < f2 {
                    lo = m1;
                    m1 = m2;
                    f1 = f2;
                    m2 = lo + g * (hi - lo);
                    f2 = f(m2);
                } else {
                    hi = m2;
                    m2 = m1;
                    f2 = f1;
                    m1 = hi - g * (hi - lo);
                    f1 = f(m1);
                }
            }
            0.5 * (lo + hi)
        }
    }
}

/// Band-limited interpolation of `env²` at fractional sample position `t`
/// (sinc × `(1 − (d/H)²)²` window, `H = SINC_HALF + 1`, samples outside `env` taken as 0).
pub fn interpolate_sq(env: &[f32], t: f32) -> f32 {
    let base = libm::floorf(t);
    let frac = t - base;
    let h = (SINC_HALF + 1) as f32;
    // sin(π(t − k)) = ±sin(π·frac), sign alternating with k.
    let s = libm::sinf(PI * frac);
    let mut acc = 0.0f32;
    let centre = base as i64;
    for j in -(SINC_HALF as i64 - 1)..=(SINC_HALF as i64) {
        let k = centre + j;
        let v = usize::try_from(k)
            .ok()
            .and_then(|k| env.get(k))
            .copied()
            .unwrap_or(0.0);
        let d = t - k as f32;
        let sinc = if d.abs() < 1e-6 {
            1.0
        } else {
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            sign * s / (PI * d)
        };
        let w = 1.0 - (d / h) * (d / h);
        acc += v * v * sinc * w * w;
    }
    acc
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    extern crate std;
    use super::*;
    use crate::biquad::{butterworth_bandpass4, Cascade};
    use crate::envelope::HilbertEnvelope;
    use crate::testing::ring;

    const FS: f32 = 20_000.0;
    const TAU: f64 = 0.2e-3;

    /// Frequency of the test resonance, Hz.
    const RING_HZ: f64 = 2800.0;

    /// Envelope (band-pass 1.5–5 kHz + Hilbert) of two impulses `interval_s` apart.
    fn envelope_of_pair(t0_s: f64, interval_s: f64, second_amp: f64) -> [f32; 256] {
        let mut bp = Cascade::new(butterworth_bandpass4(FS, 1500.0, 5000.0).unwrap());
        let mut h = HilbertEnvelope::<63>::new().unwrap();
        let mut out = [0.0f32; 256];
        let d = HilbertEnvelope::<63>::delay_samples();
        for n in 0..(256 + d) {
            let t = n as f64 / f64::from(FS);
            let x =
                ring(t, t0_s, RING_HZ, TAU) + second_amp * ring(t, t0_s + interval_s, RING_HZ, TAU);
            let e = h.process(bp.process(x as f32));
            if n >= d {
                out[n - d] = e;
            }
        }
        out
    }

    /// Worst |interval error| in samples, per refinement method, over 10 sub-sample
    /// offsets of the pair.
    fn worst_errors(interval_ms: f64) -> [f64; 3] {
        let mut worst = [0.0f64; 3];
        let methods = [Refine::Parabolic, Refine::LogParabolic, Refine::Sinc];
        for k in 0..10 {
            let t0 = 2e-3 + f64::from(k) * 0.1 / f64::from(FS);
            let env = envelope_of_pair(t0, interval_ms * 1e-3, 0.8);
            for (m, w) in methods.iter().zip(worst.iter_mut()) {
                let cfg = TimingConfig {
                    fs_hz: FS,
                    min_gap_s: 0.15e-3,
                    max_gap_s: 2e-3,
                    refine: *m,
                    locate: Locate::Peak,
                    max_valley: 1.0,
                };
                let d = dual_impulse(&env, &cfg).unwrap();
                let err = (f64::from(d.interval_s) - interval_ms * 1e-3) * f64::from(FS);
                *w = w.max(err.abs());
            }
        }
        std::println!(
            "interval {interval_ms} ms: worst error (samples) parabolic {:.3}, \
             log-parabolic {:.3}, sinc {:.3}",
            worst[0],
            worst[1],
            worst[2]
        );
        worst
    }

    /// Two damped 2.8 kHz sinusoids (τ = 0.2 ms, second at 0.8 amplitude) at 20 kHz, after
    /// the causal 1.5–5 kHz Butterworth band-pass and the 63-tap Hilbert envelope: once the
    /// two envelope responses no longer overlap (interval ≳ 1.2 ms) the interval is timed to
    /// better than 0.1 sample (5 µs); the group delay is common and cancels.
    #[test]
    fn dual_impulse_timed_to_a_tenth_of_a_sample() {
        for interval_ms in [1.2f64, 1.35, 1.5, 1.604] {
            let w = worst_errors(interval_ms);
            assert!(w[2] < 0.1 && w[1] < 0.12, "{interval_ms}: {w:?}");
        }
    }

    /// Documented limitation: closer pairs overlap inside the (causal) band-pass response and
    /// the magnitude-only peak positions are biased by the interference of the two
    /// responses (phase dependent). The table stores event intervals, so the estimator does
    /// not correct it; it is part of `Config::timing_tolerance_s` in the size bounds.
    #[test]
    fn overlapping_pairs_have_bounded_bias() {
        for (interval_ms, bound) in [
            (0.41f64, 1.3),
            (0.5, 0.3),
            (0.7337, 0.4),
            (0.906, 0.15),
            (1.013, 0.3),
        ] {
            let w = worst_errors(interval_ms);
            assert!(w[2] < bound, "{interval_ms}: {w:?}");
        }
    }

    /// Ripple on one impulse's decay (no dip between the maxima) is not a second impulse;
    /// a real second impulse (deep dip) is.
    #[test]
    fn second_maximum_needs_a_dip() {
        let mut env = [0.0f32; 128];
        for (i, v) in env.iter_mut().enumerate() {
            let t = i as f32;
            let decay = if t >= 20.0 {
                libm::expf(-(t - 20.0) / 15.0)
            } else {
                0.0
            };
            // 25 % ripple every 12 samples on the decay.
            *v = decay * (1.0 + 0.25 * libm::sinf(2.0 * PI * t / 12.0)) + 1e-3;
        }
        let cfg = TimingConfig {
            min_gap_s: 3.0 / FS,
            max_gap_s: 100.0 / FS,
            ..TimingConfig::new(FS)
        };
        assert_eq!(dual_impulse(&env, &cfg), Err(TimingError::NoSecondPeak));
        let lax = TimingConfig {
            max_valley: 1.0,
            ..cfg
        };
        assert!(dual_impulse(&env, &lax).is_ok());
        // A genuine pair 1.2 ms apart is admitted by the default, and timed by both methods.
        let env = envelope_of_pair(2e-3, 1.2e-3, 0.8);
        let d = dual_impulse(&env, &TimingConfig::new(FS)).unwrap();
        assert!((d.interval_s - 1.2e-3).abs() < 0.15 / FS, "{d:?}");
        let rise = TimingConfig {
            locate: Locate::Rise { fraction: 0.5 },
            ..TimingConfig::new(FS)
        };
        // The later rise sits on the earlier impulse's tail: ~1 sample early here.
        let d = dual_impulse(&env, &rise).unwrap();
        assert!((d.interval_s - 1.2e-3).abs() < 1.5 / FS, "{d:?}");
        let bad = TimingConfig {
            locate: Locate::Rise { fraction: 1.5 },
            ..rise
        };
        assert_eq!(
            dual_impulse(&env, &bad),
            Err(TimingError::BadParameter("locate"))
        );
    }

    #[test]
    fn timing_errors() {
        let cfg = TimingConfig {
            fs_hz: FS,
            min_gap_s: 0.15e-3,
            max_gap_s: 2e-3,
            refine: Refine::Sinc,
            locate: Locate::Peak,
            max_valley: 1.0,
        };
        assert_eq!(dual_impulse(&[1.0; 32], &cfg), Err(TimingError::NoPeak));
        let mut one = [0.0f32; 64];
        one[10] = 1.0;
        assert_eq!(dual_impulse(&one, &cfg), Err(TimingError::NoSecondPeak));
        let bad = TimingConfig {
            fs_hz: f32::NAN,
            ..cfg
        };
        assert_eq!(
            dual_impulse(&one, &bad),
            Err(TimingError::BadParameter("fs_hz"))
        );
    }
}
