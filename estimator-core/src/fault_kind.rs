//! Fault-kind decision from the envelope spectrum (Goertzel bins).
//!
//! The full-rate envelope is box-car decimated by `D` (chosen so that the decimated rate is
//! at least 4× the highest bin), its running mean is removed, and blocks of
//! `≈ 4 / f_shaft` seconds (bin spacing `f_shaft/4`, capped at [`MAX_BLOCK`] samples) are
//! Hann-windowed into Goertzel bins at
//!
//! * outer: `h·BPFO`, `h = 1..=3` (3 lines);
//! * inner: `h·BPFI + s·f_shaft`, `h = 1..=3`, `s ∈ {−1, 0, +1}` (9 lines);
//! * noise: every line centre (`h·BPFO`, `h·BPFI`) `± 0.5` and `± 1.5 f_shaft` (24 bins,
//!   between the shaft-rate sidebands), combined by their **median** so that a few bins that
//!   happen to land on another line do not raise the floor.
//!
//! Powers are summed over blocks, older blocks fading (a horizon of [`HORIZON_BLOCKS`]
//! blocks). `SNR_kind = 10 log10(mean line power / median noise
//! power)`, in dB. Decision: the kind with the larger SNR if it exceeds the threshold
//! (default [`DEFAULT_SNR_THRESHOLD_DB`]), else no fault found.
//!
//! Cost: 36 Goertzel updates per *decimated* sample (≈ 3 flops each) plus the window.

use crate::goertzel::{Goertzel, GoertzelError, Window};
use crate::kinematics::Frequencies;
use crate::stats::median_mad_n;
use core::fmt;

/// Harmonics of each fault frequency used.
pub const HARMONICS: usize = 3;
/// Noise-bin offsets from each line centre, in units of the shaft frequency.
pub const NOISE_OFFSETS: [f32; 4] = [-1.5, -0.5, 0.5, 1.5];
/// Largest block, decimated samples.
pub const MAX_BLOCK: u32 = 16_384;
/// The spectrum's horizon, blocks: each block's powers decay by `1 − 1/HORIZON_BLOCKS` with
/// every later block (about 64 revolutions: 21 s at 3 Hz), so the verdict is the recent
/// past's, not the lifetime's.
pub const HORIZON_BLOCKS: f32 = 16.0;
/// A block whose noise power exceeds this many times the recent blocks' mean is scaled down
/// to it, line powers alike (a knock on the machine 1000× the impacts for 10 ms made the
/// verdict `no_fault_found` for the whole horizon).
pub const BLOCK_WEIGHT_CAP: f32 = 4.0;
/// Default decision threshold, dB.
pub const DEFAULT_SNR_THRESHOLD_DB: f32 = 6.0;
/// A speed change that moves every line by at most this fraction of a bin over one block
/// leaves the tuning (and the running block) as it is: a tachometer reading every second
/// with a little jitter would otherwise restart the block every time, and at low speed,
/// where a block lasts 4 revolutions, no block would ever complete.
pub const RETUNE_DRIFT_BINS: f32 = 0.125;
/// A retune that moves a line by at most this many bins from the previous tuning keeps the
/// accumulated evidence (the line is still inside the Hann window's main lobe, ±2 bins); so
/// does one that stays within the caller's relative tolerance of the speed the evidence was
/// gathered at ([`FaultAnalyzer::set_frequencies`]: a tachometer's jitter, whose readings of
/// one speed differ by up to twice it: ±0.5 % moves NU1007's third BPFI harmonic by up to
/// 1.3 bins between two readings, and cleared the kind two or three times a minute with a
/// reading every 0.1 s, issue 34). A larger change clears it.
pub const RETUNE_CLEAR_BINS: f32 = 1.0;

const OUTER_BINS: usize = HARMONICS;
const INNER_BINS: usize = 3 * HARMONICS;
const NOISE_BINS: usize = 2 * HARMONICS * NOISE_OFFSETS.len();

/// Why the fault analyser could not be configured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FaultError {
    /// Sample rate or a frequency is not finite and positive.
    BadFrequency,
    /// The highest bin is at or above the envelope's Nyquist frequency.
    SampleRateTooLow,
    /// A bin could not be set up.
    Bin(GoertzelError),
}

impl fmt::Display for FaultError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadFrequency => f.write_str("sample rate and fault frequencies must be positive"),
            Self::SampleRateTooLow => f.write_str("sample rate too low for the fault harmonics"),
            Self::Bin(_) => f.write_str("an envelope-spectrum bin cannot be set up"),
        }
    }
}

impl core::error::Error for FaultError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Bin(e) => Some(e),
            _ => None,
        }
    }
}

impl From<GoertzelError> for FaultError {
    fn from(e: GoertzelError) -> Self {
        Self::Bin(e)
    }
}

/// Which fault the envelope spectrum points to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum Verdict {
    /// Outer-race lines dominate and exceed the threshold.
    Outer,
    /// Inner-race lines (with shaft sidebands) dominate and exceed the threshold.
    Inner,
    /// Neither kind exceeds the threshold.
    NoFault,
}

/// Envelope-spectrum evidence.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Evidence {
    /// Outer-race SNR, dB (`None` before the first complete block).
    pub outer_snr_db: Option<f32>,
    /// Inner-race SNR, dB.
    pub inner_snr_db: Option<f32>,
    /// Complete blocks accumulated.
    pub blocks: u32,
}

/// A checked tuning of a [`FaultAnalyzer`] ([`FaultAnalyzer::plan`]): what it takes to
/// (re)configure one in place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    fs_hz: f32,
    decimation: u32,
    window: Window,
    outer: [f32; OUTER_BINS],
    inner: [f32; INNER_BINS],
    noise: [f32; NOISE_BINS],
    tuned_hz: [f32; 3],
}

/// Streaming envelope-spectrum analyser.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultAnalyzer {
    fs_hz: f32,
    decimation: u16,
    threshold_db: f32,
    dec_sum: f32,
    dec_n: u16,
    mean: f32,
    mean_alpha: f32,
    window: Window,
    outer: [Goertzel; OUTER_BINS],
    inner: [Goertzel; INNER_BINS],
    noise: [Goertzel; NOISE_BINS],
    outer_acc: f32,
    inner_acc: f32,
    noise_acc: f32,
    blocks: u32,
    /// Shaft frequency, BPFO and BPFI the bins are tuned to, Hz (zeros before the first).
    tuned_hz: [f32; 3],
    /// The shaft frequency the bins are retuned to at the end of the running block, Hz (0:
    /// none): a block is analysed at one tuning.
    pending_hz: f32,
    /// The shaft frequency the accumulated evidence is referenced to (the tuning at its last
    /// clear), Hz, and the relative change from it the pending retune keeps the evidence
    /// within ([`FaultAnalyzer::set_frequencies`]).
    evidence_hz: f32,
    pending_keep: f32,
}

impl FaultAnalyzer {
    /// An analyser not yet tuned to any bearing (a `const` for estimators built in place);
    /// [`FaultAnalyzer::new`] gives a working one.
    pub const IDLE: Self = Self {
        fs_hz: 0.0,
        decimation: 1,
        threshold_db: DEFAULT_SNR_THRESHOLD_DB,
        dec_sum: 0.0,
        dec_n: 0,
        mean: 0.0,
        mean_alpha: 0.0,
        window: Window::IDLE,
        outer: [Goertzel::IDLE; OUTER_BINS],
        inner: [Goertzel::IDLE; INNER_BINS],
        noise: [Goertzel::IDLE; NOISE_BINS],
        outer_acc: 0.0,
        inner_acc: 0.0,
        noise_acc: 0.0,
        blocks: 0,
        tuned_hz: [0.0; 3],
        pending_hz: 0.0,
        evidence_hz: 0.0,
        pending_keep: 0.0,
    };

    /// Analyser for a full-rate envelope at `fs_hz` and the bearing's frequencies.
    pub fn new(fs_hz: f32, freqs: &Frequencies, threshold_db: f32) -> Result<Self, FaultError> {
        let mut a = Self::IDLE;
        a.configure(&Self::plan(fs_hz, freqs)?, threshold_db);
        Ok(a)
    }

    /// Check `fs_hz` and `freqs` and work out the tuning [`FaultAnalyzer::configure`]
    /// applies: the decimation, block and every bin's coefficient (≈ 180 bytes, where a whole
    /// analyser is 516).
    pub fn plan(fs_hz: f32, freqs: &Frequencies) -> Result<Tuning, FaultError> {
        let fr = freqs.shaft_hz as f32;
        let (bpfo, bpfi) = (freqs.bpfo_hz as f32, freqs.bpfi_hz as f32);
        let ok = |x: f32| x.is_finite() && x > 0.0;
        if !(ok(fs_hz) && ok(fr) && ok(bpfo) && ok(bpfi)) {
            return Err(FaultError::BadFrequency);
        }
        let f_max = HARMONICS as f32 * bpfo.max(bpfi) + 1.5 * fr;
        if f_max >= 0.5 * fs_hz {
            return Err(FaultError::SampleRateTooLow);
        }
        let decimation = libm::floorf(fs_hz / (4.0 * f_max)).clamp(1.0, 4096.0) as u32;
        let fs_dec = fs_hz / decimation as f32;
        let block = libm::ceilf(4.0 * fs_dec / fr).clamp(16.0, MAX_BLOCK as f32) as u32;
        let mut t = Tuning {
            fs_hz,
            decimation,
            window: Window::new(block, true)?,
            outer: [0.0; OUTER_BINS],
            inner: [0.0; INNER_BINS],
            noise: [0.0; NOISE_BINS],
            tuned_hz: [fr, bpfo, bpfi],
        };
        for (h, c) in t.outer.iter_mut().enumerate() {
            *c = Goertzel::coefficient(fs_dec, (h + 1) as f32 * bpfo)?;
        }
        for (i, c) in t.inner.iter_mut().enumerate() {
            let (h, s) = (i / 3 + 1, i % 3);
            *c = Goertzel::coefficient(fs_dec, h as f32 * bpfi + (s as f32 - 1.0) * fr)?;
        }
        let n_off = NOISE_OFFSETS.len();
        for (i, c) in t.noise.iter_mut().enumerate() {
            let line = i / n_off;
            let off = NOISE_OFFSETS.get(i % n_off).copied().unwrap_or(0.5);
            let (h, base) = if line < HARMONICS {
                (line + 1, bpfo)
            } else {
                (line - HARMONICS + 1, bpfi)
            };
            *c = Goertzel::coefficient(fs_dec, h as f32 * base + off * fr)?;
        }
        Ok(t)
    }

    /// Become, in place, the analyser [`FaultAnalyzer::new`] would build from the same
    /// inputs (`plan` from [`FaultAnalyzer::plan`]).
    pub fn configure(&mut self, plan: &Tuning, threshold_db: f32) {
        self.threshold_db = threshold_db;
        self.mean = 0.0;
        self.retune(plan);
    }

    /// Apply a tuning; the accumulated evidence and the current block are cleared.
    fn retune(&mut self, t: &Tuning) {
        self.tune(t);
        self.clear();
    }

    /// Set the bins, the block and the decimation of tuning `t`.
    fn tune(&mut self, t: &Tuning) {
        self.fs_hz = t.fs_hz;
        // At most 4096 (`plan`).
        self.decimation = t.decimation.min(u32::from(u16::MAX)) as u16;
        self.window = t.window;
        self.mean_alpha = 1.0 / t.window.len() as f32;
        for (g, &c) in self.outer.iter_mut().zip(&t.outer) {
            g.set_coefficient(c);
        }
        for (g, &c) in self.inner.iter_mut().zip(&t.inner) {
            g.set_coefficient(c);
        }
        for (g, &c) in self.noise.iter_mut().zip(&t.noise) {
            g.set_coefficient(c);
        }
        self.tuned_hz = t.tuned_hz;
        self.pending_hz = 0.0;
        self.restart_block();
    }

    /// Start the running block over: the bins' state, the window, the decimation.
    fn restart_block(&mut self) {
        self.outer.iter_mut().for_each(Goertzel::reset);
        self.inner.iter_mut().for_each(Goertzel::reset);
        self.noise.iter_mut().for_each(Goertzel::reset);
        self.window.reset();
        self.dec_sum = 0.0;
        self.dec_n = 0;
    }

    /// The largest line shift between tuning `plan` and the bins', in bins of the block.
    fn shift_bins(&self, plan: &Tuning) -> f32 {
        let ([fr, bpfo, bpfi], [fr0, bpfo0, bpfi0]) = (plan.tuned_hz, self.tuned_hz);
        let shift_hz = HARMONICS as f32 * (bpfo - bpfo0).abs().max((bpfi - bpfi0).abs())
            + 1.5 * (fr - fr0).abs();
        let block_s = self.window.len() as f32 * f32::from(self.decimation) / self.fs_hz;
        shift_hz * block_s
    }

    /// Retune to new frequencies (a speed change, a tachometer reading). A change within
    /// [`RETUNE_DRIFT_BINS`] of the tuned frequencies is ignored; a larger one is applied at
    /// the end of the running block (a block is analysed at one tuning), keeping the
    /// accumulated evidence if no line moves more than [`RETUNE_CLEAR_BINS`] or the shaft
    /// frequency is within `keep_rel` (relative) of the one the evidence was gathered at,
    /// else clearing it: each block is analysed at the speed known at its time, so a reading
    /// that only jitters around the same speed leaves the evidence as valid as it was.
    /// Frequencies are taken as proportional to the shaft's (as a bearing's are). On error
    /// the analyser is left unchanged.
    pub fn set_frequencies(
        &mut self,
        freqs: &Frequencies,
        keep_rel: f32,
    ) -> Result<(), FaultError> {
        let plan = Self::plan(self.fs_hz, freqs)?;
        if self.tuned_hz[0] <= 0.0 {
            self.retune(&plan);
        } else if self.shift_bins(&plan) <= RETUNE_DRIFT_BINS {
            self.pending_hz = 0.0;
        } else {
            self.pending_hz = plan.tuned_hz[0];
            self.pending_keep = keep_rel;
        }
        Ok(())
    }

    /// Apply the pending retune now and clear the evidence (the tuning it was gathered at is
    /// known to be wrong: a refined speed).
    #[cold]
    pub fn retune_now(&mut self) {
        let pending = self.pending_hz;
        self.apply_pending();
        if pending > 0.0 {
            self.clear();
        }
    }

    /// At a block's end: the pending retune, if any (see [`FaultAnalyzer::set_frequencies`]).
    #[inline(never)]
    fn apply_pending(&mut self) {
        let [fr0, bpfo0, bpfi0] = self.tuned_hz;
        let fr = self.pending_hz;
        if !(fr > 0.0 && fr0 > 0.0) {
            return;
        }
        let k = f64::from(fr / fr0);
        let freqs = Frequencies {
            shaft_hz: f64::from(fr),
            ftf_hz: 0.0,
            bpfo_hz: f64::from(bpfo0) * k,
            bpfi_hz: f64::from(bpfi0) * k,
            bsf_hz: 0.0,
        };
        let near = libm::fabsf(fr / self.evidence_hz - 1.0) <= self.pending_keep;
        match Self::plan(self.fs_hz, &freqs) {
            Ok(plan) if near || self.shift_bins(&plan) <= RETUNE_CLEAR_BINS => self.tune(&plan),
            Ok(plan) => self.retune(&plan),
            Err(_) => self.pending_hz = 0.0,
        }
    }

    /// Forget the accumulated evidence and the current block.
    pub fn clear(&mut self) {
        self.restart_block();
        self.evidence_hz = self.tuned_hz[0];
        self.outer_acc = 0.0;
        self.inner_acc = 0.0;
        self.noise_acc = 0.0;
        self.blocks = 0;
    }

    /// Decimation factor from the full-rate envelope.
    pub fn decimation(&self) -> u32 {
        u32::from(self.decimation)
    }

    /// Block length, decimated samples.
    pub fn block_len(&self) -> u32 {
        self.window.len()
    }

    /// Push one full-rate envelope sample (non-finite samples are ignored).
    #[inline]
    pub fn push(&mut self, e: f32) {
        if !e.is_finite() {
            return;
        }
        self.dec_sum += e;
        // Below `decimation` (≤ 4096) here: reset at every decimated sample.
        self.dec_n += 1;
        if self.dec_n < self.decimation {
            return;
        }
        let x = self.dec_sum / self.dec_n as f32;
        self.dec_sum = 0.0;
        self.dec_n = 0;
        if self.blocks == 0 && self.window.position() == 0 && self.mean == 0.0 {
            self.mean = x;
        }
        self.mean += self.mean_alpha * (x - self.mean);
        let (w, last) = self.window.advance();
        let v = w * (x - self.mean);
        // `v` is finite (`e` and the mean are): one plain loop per bank of bins, unchecked
        // (a bin that overflows within the block gives that block no power, and every bin
        // is read and reset at the block's end).
        for bins in [
            &mut self.outer[..],
            &mut self.inner[..],
            &mut self.noise[..],
        ] {
            for g in bins.iter_mut() {
                g.push_unchecked(v);
            }
        }
        if last {
            self.close_block();
        }
    }

    /// The block's end: its powers, the evidence, the verdict (once per block: not inlined
    /// into the per-sample `push`).
    #[inline(never)]
    fn close_block(&mut self) {
        let sum = |gs: &mut [Goertzel]| {
            gs.iter_mut().fold(0.0f32, |acc, g| {
                let p = g.power();
                g.reset();
                acc + p
            })
        };
        let mut noise = [0.0f32; NOISE_BINS];
        for (n, g) in noise.iter_mut().zip(self.noise.iter_mut()) {
            *n = g.power();
            g.reset();
        }
        let (mut o, mut i) = (
            sum(&mut self.outer) / OUTER_BINS as f32,
            sum(&mut self.inner) / INNER_BINS as f32,
        );
        let mut n = median_mad_n::<NOISE_BINS>(&noise).map_or(0.0, |(m, _)| m);
        // A block far louder than the recent ones (a knock: broadband power) weighs as
        // BLOCK_WEIGHT_CAP of them, its three powers scaled alike: a gain step keeps its
        // line-to-noise ratio, a transient cannot outweigh the horizon.
        let recent = self.noise_acc / (self.blocks.min(HORIZON_BLOCKS as u32)).max(1) as f32;
        if self.blocks >= 2 && n > BLOCK_WEIGHT_CAP * recent {
            let k = BLOCK_WEIGHT_CAP * recent / n;
            (o, i, n) = (o * k, i * k, n * k);
        }
        // Older blocks fade: the powers are those of about the last HORIZON_BLOCKS blocks.
        let keep = 1.0 - 1.0 / HORIZON_BLOCKS;
        self.outer_acc = self.outer_acc * keep + o;
        self.inner_acc = self.inner_acc * keep + i;
        self.noise_acc = self.noise_acc * keep + n;
        self.blocks = self.blocks.saturating_add(1);
        self.apply_pending();
    }

    /// The evidence so far.
    pub fn evidence(&self) -> Evidence {
        let snr = |acc: f32| {
            let db = 10.0 * libm::log10f(acc / self.noise_acc.max(f32::MIN_POSITIVE));
            (self.blocks > 0 && acc > 0.0 && db.is_finite()).then_some(db)
        };
        Evidence {
            outer_snr_db: snr(self.outer_acc),
            inner_snr_db: snr(self.inner_acc),
            blocks: self.blocks,
        }
    }

    /// The decision (`None` before the first complete block).
    pub fn verdict(&self) -> Option<Verdict> {
        let e = self.evidence();
        if e.blocks == 0 {
            return None;
        }
        let o = e.outer_snr_db.unwrap_or(f32::NEG_INFINITY);
        let i = e.inner_snr_db.unwrap_or(f32::NEG_INFINITY);
        Some(if o >= i && o > self.threshold_db {
            Verdict::Outer
        } else if i > o && i > self.threshold_db {
            Verdict::Inner
        } else {
            Verdict::NoFault
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::kinematics::Geometry;
    use core::f32::consts::PI;

    /// Synthetic envelope: exponential pulses at `rate_hz`, amplitude-modulated at the shaft
    /// rate by `1 + m cos(2π f_r t)`, on a noisy floor.
    fn run(rate_hz: f32, modulation: f32, pulse_amp: f32) -> (Option<Verdict>, Evidence) {
        run_with_tachometer(rate_hz, modulation, pulse_amp, |_| None)
    }

    /// [`run`], with `tach(n)` giving a new shaft speed (Hz) to retune to before sample `n`.
    fn run_with_tachometer(
        rate_hz: f32,
        modulation: f32,
        pulse_amp: f32,
        tach: impl Fn(usize) -> Option<f64>,
    ) -> (Option<Verdict>, Evidence) {
        let fs = 20_000.0f32;
        let g = Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap();
        let f = g.frequencies(4.0);
        let mut a = FaultAnalyzer::new(fs, &f, DEFAULT_SNR_THRESHOLD_DB).unwrap();
        let mut rng = crate::testing::Lcg(99);
        let period = fs / rate_hz;
        for n in 0..(4.0 * fs) as usize {
            if let Some(hz) = tach(n) {
                a.set_frequencies(&g.frequencies(hz), 0.0).unwrap();
            }
            let k = libm::floorf(n as f32 / period);
            let since = (n as f32 - k * period) / fs;
            let m = 1.0 + modulation * libm::cosf(2.0 * PI * 4.0 * k * period / fs);
            let pulse = pulse_amp * m * libm::expf(-since / 1e-3);
            a.push(1.0 + pulse + 0.3 * rng.uniform() as f32);
        }
        extern crate std;
        std::println!(
            "rate {rate_hz} mod {modulation} amp {pulse_amp}: {:?}",
            a.evidence()
        );
        (a.verdict(), a.evidence())
    }

    #[test]
    fn decides_outer_inner_and_none() {
        let g = Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap();
        let f = g.frequencies(4.0);
        let (v, e) = run(f.bpfo_hz as f32, 0.0, 0.5);
        assert_eq!(v, Some(Verdict::Outer), "{e:?}");
        assert!(e.outer_snr_db.unwrap() > 15.0, "{e:?}");
        let (v, e) = run(f.bpfi_hz as f32, 0.8, 0.5);
        assert_eq!(v, Some(Verdict::Inner), "{e:?}");
        let (v, e) = run(f.bpfo_hz as f32, 0.0, 0.0);
        assert_eq!(v, Some(Verdict::NoFault), "{e:?}");
        assert!(e.blocks >= 3);
    }

    /// Regression (firmware on an emulated M4F): a tachometer reading every 0.5 s, jittering
    /// by 0.05 %, retuned the bins and cleared the evidence each time; a block lasts 4
    /// revolutions (1 s at 4 Hz), so none ever completed and the kind stayed unknown.
    #[test]
    fn tachometer_jitter_does_not_restart_the_spectrum() {
        let g = Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap();
        let bpfo = g.frequencies(4.0).bpfo_hz as f32;
        let every = 10_000; // 0.5 s at 20 kHz
        let jitter = |n: usize| {
            n.is_multiple_of(every)
                .then(|| 4.0 + 0.002 * ((n / every) % 3) as f64 - 0.002)
        };
        let (v, e) = run_with_tachometer(bpfo, 0.0, 0.5, jitter);
        assert_eq!(v, Some(Verdict::Outer), "{e:?}");
        assert!(e.blocks >= 3, "{e:?}");
        // ±0.5 % every 0.1 s (the third BPFI harmonic moves up to 0.6 bins): retuned at
        // block ends, the evidence kept.
        let every = 2_000;
        let jitter = |n: usize| {
            n.is_multiple_of(every)
                .then(|| 4.0 * (1.0 + 0.005 * (((n / every) % 5) as f64 - 2.0) / 2.0))
        };
        let (v, e) = run_with_tachometer(bpfo, 0.0, 0.5, jitter);
        assert_eq!(v, Some(Verdict::Outer), "{e:?}");
        assert!(e.blocks >= 3, "{e:?}");
        // Issue 34: ±0.5 % readings every 0.1 s that swing from one end to the other (1 %
        // apart, the third BPFI harmonic 1.3 bins): beyond RETUNE_CLEAR_BINS, so without a
        // tolerance every block's end cleared the evidence; within twice a 0.5 % speed
        // tolerance of the speed it was gathered at, it is kept.
        let swing = |n: usize| {
            n.is_multiple_of(every).then(|| {
                4.0 * (1.0
                    + 0.005
                        * if (n / every).is_multiple_of(2) {
                            1.0
                        } else {
                            -1.0
                        })
            })
        };
        let with_keep = |keep_rel: f32| {
            let fs = 20_000.0f32;
            let mut a =
                FaultAnalyzer::new(fs, &g.frequencies(4.0), DEFAULT_SNR_THRESHOLD_DB).unwrap();
            let period = fs / bpfo;
            for n in 0..(4.0 * fs) as usize {
                if let Some(hz) = swing(n) {
                    a.set_frequencies(&g.frequencies(hz), keep_rel).unwrap();
                }
                let since = (n as f32 % period) / fs;
                a.push(1.0 + 0.5 * libm::expf(-since / 1e-3));
            }
            a.evidence()
        };
        assert!(with_keep(0.0).blocks <= 1, "{:?}", with_keep(0.0));
        assert!(with_keep(0.01).blocks >= 3, "{:?}", with_keep(0.01));
        // A real speed change (4 → 4.4 Hz, 10 %) at 2.5 s retunes at the end of the running
        // block (3 s) and starts over: one block (3–4 s) of evidence at the end.
        let step = |n: usize| (n == 50_000).then_some(4.4);
        let (_, e) = run_with_tachometer(bpfo, 0.0, 0.5, step);
        assert_eq!(e.blocks, 1, "{e:?}");
    }

    #[test]
    fn errors() {
        let g = Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap();
        assert_eq!(
            FaultAnalyzer::new(20_000.0, &g.frequencies(0.0), 6.0).err(),
            Some(FaultError::BadFrequency)
        );
        assert_eq!(
            FaultAnalyzer::new(200.0, &g.frequencies(10.0), 6.0).err(),
            Some(FaultError::SampleRateTooLow)
        );
        let mut a = FaultAnalyzer::new(20_000.0, &g.frequencies(4.0), 6.0).unwrap();
        assert_eq!(a.verdict(), None);
        a.push(f32::NAN);
        assert!(a.set_frequencies(&g.frequencies(f64::NAN), 0.01).is_err());
        assert!(a.set_frequencies(&g.frequencies(30.0), 0.01).is_ok());
    }
}
