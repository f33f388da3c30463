//! Fault-pulse detection on the envelope: the noise floor, the trigger and the capture.
//!
//! [`PulseDetector`] estimates the noise floor of the envelope from its **lower
//! quartile** `q` (a multiplicative stochastic-quantile tracker: `q·(1 + g·a/4)` when the
//! envelope is at or above `q`, `q·(1 − 3·g·a/4)` below, which settles where a quarter of
//! the samples lie below `q`). The envelope of band-limited Gaussian noise of power `σ²`
//! is Rayleigh: lower quartile `0.7585σ`, mean `1.2533σ`, mean absolute deviation
//! `0.5270σ`. So `σ = q/0.7585`, and the detector reports `level = 1.2533σ`,
//! `spread = 0.5270σ` and triggers when the envelope exceeds `level + k·spread` — for noise
//! alone the same threshold as a mean + k·(mean absolute deviation) rule, but unaffected by
//! the pulses as long as they (with their ringing) occupy less than ~3/4 of the time. A
//! mean/deviation tracker (even Huber-clipped) is not: at a high fault rate with long
//! ringing (MFPT outer race, BPFO 81 Hz, 1–2.8 kHz band) it converges to the
//! pulse-contaminated mean 0.46 and deviation 0.29, putting the threshold (2.78) above
//! every pulse peak (median 1.70) while the lower quartile stays at the floor. The trigger
//! then holds off for a refractory period (e.g. `0.5 / BPF`) and captures `W` envelope
//! samples around each trigger (`W/4` before it, from a ring buffer that always holds the
//! last `W` samples). Cost: a compare and a multiply per sample for the tracker; the copy
//! is per pulse.

use core::fmt;

/// Lower quartile of a Rayleigh envelope, in units of the underlying noise σ
/// (`√(−2·ln 0.75)`).
pub const RAYLEIGH_Q25: f32 = 0.758_5;
/// Mean of a Rayleigh envelope, in σ (`√(π/2)`).
pub const RAYLEIGH_MEAN: f32 = 1.253_3;
/// Mean absolute deviation of a Rayleigh envelope from its mean, in σ.
pub const RAYLEIGH_MEAN_ABS_DEV: f32 = 0.527_0;
/// Gain of the quartile tracker relative to `1/adapt_s`: the tracker's log moves by
/// `gain/(adapt_s·fs)·(P(e ≥ q) − 3/4)`-ish per sample, so a factor-2 error decays within
/// about `adapt_s`.
pub const QUARTILE_GAIN: f32 = 4.0;

/// Why a detector could not be configured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum DetectorError {
    /// The [`DetectorConfig`] field named (`fs_hz`, `threshold_k`, `refractory_s` or
    /// `adapt_s`) is NaN, infinite, zero or negative.
    BadParameter(&'static str),
    /// The capture length `W` is below 16 samples.
    WindowTooShort,
}

impl fmt::Display for DetectorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadParameter(name) => {
                write!(f, "pulse detector `{name}` must be finite and positive")
            }
            Self::WindowTooShort => f.write_str("pulse capture window must be at least 16 samples"),
        }
    }
}

impl core::error::Error for DetectorError {}

/// Pulse detector settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorConfig {
    /// Envelope sample rate, Hz.
    pub fs_hz: f32,
    /// Trigger at `level + threshold_k · spread` (spread ≈ mean absolute deviation).
    pub threshold_k: f32,
    /// Minimum time between two triggers, s (e.g. `0.5 / BPF`).
    pub refractory_s: f32,
    /// Time constant of the level and spread trackers, s; also the warm-up time.
    pub adapt_s: f32,
}

impl DetectorConfig {
    /// Defaults for fault rate `bpf_hz`: `k = 8`, refractory `0.5/BPF`, adaptation `0.5 s`.
    pub fn new(fs_hz: f32, bpf_hz: f32) -> Self {
        Self {
            fs_hz,
            threshold_k: 8.0,
            refractory_s: 0.5 / bpf_hz,
            adapt_s: 0.5,
        }
    }
}

/// A completed capture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PulseEvent {
    /// Sample index (since start) of the first sample of the capture window.
    pub start_index: u64,
    /// Sample index of the trigger (threshold crossing).
    pub trigger_index: u64,
    /// Largest envelope value in the capture.
    pub peak: f32,
    /// Threshold at the trigger.
    pub threshold: f32,
}

/// The adaptive threshold and refractory period of pulse detection, without a capture:
/// fed one envelope sample at a time (at any rate: [`DetectorConfig::fs_hz`] is the rate it
/// is fed at), it reports when the envelope crosses the threshold. [`PulseDetector`] adds
/// the capture; the estimator feeds it a decimated envelope and captures the pulse from its
/// own signal history (see `estimator`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trigger {
    cfg: DetectorConfig,
    warmup: u32,
    refractory: u32,
    /// Running mean during the warm-up, then the lower-quartile estimate.
    quartile: f32,
    /// Multipliers of the quartile tracker (envelope at/above, below `quartile`).
    up: f32,
    down: f32,
    /// `threshold = max(quartile · thr_scale, floor)`.
    thr_scale: f32,
    floor: f32,
    hold: u32,
    seen: u32,
}

impl Trigger {
    /// A trigger not yet configured (a `const` for estimators built in place): it waits in
    /// its warm-up forever. [`Trigger::new`] gives a working one.
    pub const IDLE: Self = Self {
        cfg: DetectorConfig {
            fs_hz: 0.0,
            threshold_k: 8.0,
            refractory_s: 0.0,
            adapt_s: 0.0,
        },
        warmup: u32::MAX,
        refractory: 1,
        quartile: 0.0,
        up: 1.0,
        down: 1.0,
        thr_scale: 1.0,
        floor: 0.0,
        hold: 0,
        seen: 0,
    };

    /// A trigger with the given settings.
    pub fn new(cfg: DetectorConfig) -> Result<Self, DetectorError> {
        let ok = |x: f32| x.is_finite() && x > 0.0;
        for (x, name) in [
            (cfg.fs_hz, "fs_hz"),
            (cfg.threshold_k, "threshold_k"),
            (cfg.refractory_s, "refractory_s"),
            (cfg.adapt_s, "adapt_s"),
        ] {
            if !ok(x) {
                return Err(DetectorError::BadParameter(name));
            }
        }
        let warm = (cfg.adapt_s * cfg.fs_hz).clamp(1.0, 1e9);
        let a = (QUARTILE_GAIN / warm).min(0.5);
        Ok(Self {
            cfg,
            warmup: warm as u32,
            refractory: (cfg.refractory_s * cfg.fs_hz).clamp(1.0, 1e9) as u32,
            quartile: 0.0,
            up: 1.0 + 0.25 * a,
            down: 1.0 - 0.75 * a,
            thr_scale: (RAYLEIGH_MEAN + cfg.threshold_k * RAYLEIGH_MEAN_ABS_DEV) / RAYLEIGH_Q25,
            floor: 0.0,
            hold: 0,
            seen: 0,
        })
    }

    /// The settings.
    pub fn config(&self) -> DetectorConfig {
        self.cfg
    }

    /// Change the refractory period (e.g. after a speed change), s.
    pub fn set_refractory_s(&mut self, refractory_s: f32) {
        if refractory_s.is_finite() && refractory_s > 0.0 {
            self.cfg.refractory_s = refractory_s;
            self.refractory = (refractory_s * self.cfg.fs_hz).clamp(1.0, 1e9) as u32;
        }
    }

    /// Current level and spread of the envelope's noise floor (Rayleigh mean and mean
    /// absolute deviation implied by the tracked lower quartile; during the warm-up the
    /// running mean and 0).
    pub fn level_spread(&self) -> (f32, f32) {
        if self.seen < self.warmup {
            return (self.quartile, 0.0);
        }
        let sigma = self.quartile / RAYLEIGH_Q25;
        (RAYLEIGH_MEAN * sigma, RAYLEIGH_MEAN_ABS_DEV * sigma)
    }

    /// Current trigger threshold: `level + k·spread`.
    pub fn threshold(&self) -> f32 {
        crate::num::max_of(self.floor, self.quartile * self.thr_scale)
    }

    /// Never trigger below `floor` (e.g. a fraction of the pulses already seen: on a very
    /// quiet channel the noise threshold is far below the fault's impulses and events a
    /// hundred times weaker would otherwise occupy the trigger). Non-finite or negative
    /// values reset it to 0.
    pub fn set_floor(&mut self, floor: f32) {
        self.floor = if floor.is_finite() && floor > 0.0 {
            floor
        } else {
            0.0
        };
    }

    /// Push one envelope sample (non-finite samples are ignored). Returns the threshold when
    /// `e` crosses it, the trigger is `armed` (the caller is not busy capturing), warmed up
    /// and out of its refractory period; the refractory period then starts.
    #[inline]
    pub fn process(&mut self, e: f32, armed: bool) -> Option<f32> {
        if !e.is_finite() {
            return None;
        }
        self.track(e);
        self.hold = self.hold.saturating_sub(1);
        if armed && self.seen >= self.warmup && self.hold == 0 {
            let thr = self.threshold();
            if e > thr {
                self.hold = self.refractory;
                return Some(thr);
            }
        }
        None
    }

    #[inline]
    fn track(&mut self, e: f32) {
        if self.seen < self.warmup {
            // Running mean to start; at the end it seeds the quartile (Rayleigh ratio).
            self.seen += 1;
            self.quartile += (e - self.quartile) * (1.0 / self.seen as f32);
            if self.seen == self.warmup {
                self.quartile *= RAYLEIGH_Q25 / RAYLEIGH_MEAN;
                if !(self.quartile > 0.0 && self.quartile.is_finite()) {
                    // A silent (all-zero) start: keep warming up until there is a floor.
                    self.quartile = 0.0;
                    self.seen = 0;
                }
            }
            return;
        }
        self.quartile *= if e < self.quartile {
            self.down
        } else {
            self.up
        };
        if !(self.quartile > f32::MIN_POSITIVE && self.quartile.is_finite()) {
            self.quartile = 0.0;
            self.seen = 0;
        }
    }
}

/// Adaptive-threshold pulse detector ([`Trigger`]) with a `W`-sample capture of the
/// envelope it is fed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PulseDetector<const W: usize> {
    trigger: Trigger,
    history: [f32; W],
    pos: usize,
    capture: [f32; W],
    index: u64,
    countdown: Option<(u32, u64, f32)>,
}

impl<const W: usize> PulseDetector<W> {
    /// Samples kept before the trigger (`W/4`).
    pub const PRE: usize = W / 4;

    /// A detector with the given settings.
    pub fn new(cfg: DetectorConfig) -> Result<Self, DetectorError> {
        if W < 16 {
            return Err(DetectorError::WindowTooShort);
        }
        Ok(Self {
            trigger: Trigger::new(cfg)?,
            history: [0.0; W],
            pos: 0,
            capture: [0.0; W],
            index: 0,
            countdown: None,
        })
    }

    /// The settings.
    pub fn config(&self) -> DetectorConfig {
        self.trigger.config()
    }

    /// Change the refractory period (e.g. after a speed change), s.
    pub fn set_refractory_s(&mut self, refractory_s: f32) {
        self.trigger.set_refractory_s(refractory_s);
    }

    /// Current level and spread of the envelope's noise floor ([`Trigger::level_spread`]).
    pub fn level_spread(&self) -> (f32, f32) {
        self.trigger.level_spread()
    }

    /// Current trigger threshold: `level + k·spread`.
    pub fn threshold(&self) -> f32 {
        self.trigger.threshold()
    }

    /// Samples processed so far (non-finite samples are not counted).
    pub fn samples(&self) -> u64 {
        self.index
    }

    /// The last completed capture, oldest sample first.
    pub fn capture(&self) -> &[f32; W] {
        &self.capture
    }

    /// Push one envelope sample; returns an event when a capture has just completed (then
    /// [`PulseDetector::capture`] holds it until the next one).
    #[inline]
    pub fn process(&mut self, e: f32) -> Option<PulseEvent> {
        if !e.is_finite() {
            return None;
        }
        self.pos = if self.pos + 1 >= W { 0 } else { self.pos + 1 };
        if let Some(slot) = self.history.get_mut(self.pos) {
            *slot = e;
        }
        let idx = self.index;
        self.index += 1;
        let fired = self.trigger.process(e, self.countdown.is_none());
        if let Some((left, trig, thr)) = self.countdown {
            if left <= 1 {
                self.countdown = None;
                return Some(self.finish(trig, thr));
            }
            self.countdown = Some((left - 1, trig, thr));
        } else if let Some(thr) = fired {
            self.countdown = Some(((W - Self::PRE - 1) as u32, idx, thr));
        }
        None
    }

    fn finish(&mut self, trigger_index: u64, threshold: f32) -> PulseEvent {
        // Oldest sample is the one after `pos` in the ring.
        let mut peak = 0.0f32;
        let (newer, older) = self.history.split_at(self.pos + 1);
        for (dst, &src) in self
            .capture
            .iter_mut()
            .zip(older.iter().chain(newer.iter()))
        {
            *dst = src;
            peak = peak.max(src);
        }
        PulseEvent {
            start_index: self.index.saturating_sub(W as u64),
            trigger_index,
            peak,
            threshold,
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::testing::Lcg;

    #[test]
    fn detector_fires_on_a_dense_ringing_train() {
        // MFPT-like: a pulse every 600 samples whose ringing decays over 150 samples, so the
        // envelope is above the floor for ~40 % of the time. A mean/deviation tracker
        // converges onto the pulses (threshold above every peak); the lower quartile stays
        // at the floor.
        let fs = 48_828.0f32;
        let bpf = 81.4f32;
        let mut det = PulseDetector::<256>::new(DetectorConfig::new(fs, bpf)).unwrap();
        let period = 600u64;
        let mut lcg = Lcg(7);
        let mut events = 0;
        for n in 0..(3.0 * fs) as u64 {
            let noise = 0.1 + 0.05 * (lcg.uniform() + 0.5) as f32;
            let ph = (n % period) as f32;
            let pulse = 1.5 * libm::expf(-ph / 150.0);
            if det.process(noise + pulse).is_some() {
                events += 1;
            }
        }
        let periods = ((3.0 - 0.5) * fs / period as f32) as i32;
        // The quartile starts from the (pulse-inflated) warm-up mean and needs ~0.25 s to
        // settle; from then on every pulse fires.
        assert!(events >= periods * 85 / 100, "{events} of {periods}");
        // Below the peaks (≈ 1.63); a mean + 8·deviation rule would sit near 3.7.
        assert!(det.threshold() < 1.5, "{}", det.threshold());
    }

    /// The adaptive threshold follows the envelope back after a knock (200× the pulses for
    /// 1 ms) and after gain steps of ×0.01 and ×100: in the last 1.5 s of each 4 s stretch
    /// every pulse fires once, on its rising edge, and nothing else does.
    #[test]
    fn threshold_recovers_from_a_knock_and_gain_steps() {
        let fs = 20_000.0f32;
        let bpf = 27.7f32;
        let mut trig = Trigger::new(DetectorConfig::new(fs, bpf)).unwrap();
        let period = (fs / bpf) as u64;
        let stretch = (4.0 * fs) as u64;
        let mut lcg = Lcg(3);
        // Knock (1 ms, 200×) at 0.5 s into the second stretch; gains per stretch.
        let gains = [1.0f32, 1.0, 0.01, 1.0, 100.0];
        let knock = stretch + (0.5 * fs) as u64;
        let mut fired = [0u32; 5];
        for n in 0..5 * stretch {
            let s = (n / stretch) as usize;
            let noise = 0.1 + 0.05 * (lcg.uniform() + 0.5) as f32;
            let ph = n % period;
            let mut e = noise + if (100..140).contains(&ph) { 1.0 } else { 0.0 };
            if (knock..knock + 20).contains(&n) {
                e = 200.0;
            }
            let late = n % stretch >= stretch - (1.5 * fs) as u64;
            if trig.process(gains[s] * e, true).is_some() && late {
                assert_eq!(ph, 100, "stretch {s}: fired off a pulse's edge");
                fired[s] += 1;
            }
        }
        let expected = (1.5 * bpf) as u32;
        for (s, &f) in fired.iter().enumerate() {
            assert!(f.abs_diff(expected) <= 1, "stretch {s}: {f} vs {expected}");
        }
    }

    #[test]
    fn detector_captures_each_pulse_once() {
        let fs = 20_000.0f32;
        let bpf = 27.7f32;
        let mut det = PulseDetector::<256>::new(DetectorConfig::new(fs, bpf)).unwrap();
        let period = (fs / bpf) as u64;
        let mut lcg = Lcg(1);
        let mut events = 0;
        for n in 0..(3.0 * fs) as u64 {
            let noise = 0.1 + 0.05 * (lcg.uniform() + 0.5) as f32;
            let ph = n % period;
            let pulse = if (100..140).contains(&ph) { 1.0 } else { 0.0 };
            if n % 5000 == 0 {
                assert_eq!(det.process(f32::NAN), None);
            }
            if let Some(ev) = det.process(noise + pulse) {
                events += 1;
                // The trigger sits at W/4 in the capture, on the pulse's rising edge.
                assert_eq!(ev.trigger_index - ev.start_index, 64);
                assert_eq!(ev.trigger_index % period, 100);
                assert!(det.capture()[64] > 1.0 && det.capture()[63] < 0.2);
                assert!(ev.peak > 1.0);
            }
        }
        // 3 s of pulses, minus the 0.5 s warm-up.
        let expected = ((3.0 - 0.5) * bpf) as i32;
        assert!((events - expected).abs() <= 1, "{events} vs {expected}");
        // The floor (uniform 0.10–0.15 here, not Rayleigh) is read through the Rayleigh
        // ratios: level ≈ 0.19, spread ≈ 0.08, threshold ≈ 0.8, below the pulses.
        let (level, spread) = det.level_spread();
        assert!(level < 0.2 && spread < 0.1, "{level} {spread}");
        assert!(det.threshold() < 1.0, "{}", det.threshold());
        assert_eq!(
            PulseDetector::<8>::new(DetectorConfig::new(fs, bpf)).err(),
            Some(DetectorError::WindowTooShort)
        );
        assert_eq!(
            PulseDetector::<256>::new(DetectorConfig::new(fs, 0.0)).err(),
            Some(DetectorError::BadParameter("refractory_s"))
        );
    }
}
