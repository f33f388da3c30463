//! The band for timing: once half the intervals a size needs are in, the estimator checks that the
//! band in use times the entry ([`MIN_BAND_CYCLES`]); where it does not and a higher band
//! fits below `0.45·fs`, it moves once to the band that starts at `1.05 · MIN_BAND_CYCLES /
//! t_off` and is as many octaves wide as the learnt one (up to `0.45·fs`), and starts the
//! pulse evidence over there ([`BandReason::Timing`]). The learnt band's width is kept: the
//! kurtogram chose it against what lies around it (on the HIT-SM table's model a seat mode
//! at 18 kHz rings without pause, and a band reaching it has a flat envelope).
//!
//! Why not a second learning window: the band bank chooses by envelope kurtosis, which
//! favours the band where the impacts carry most of their energy (on the ball tables' model
//! recordings with noise, the seat mode's); the entry is timed without bias only in a band
//! whose lowest frequency is fast against the element's unloading, and the widest such band
//! has the finest time resolution the signal allows. The fault's own reading gives the unloading time
//! `t_off = L/v − T`, so the band follows from the physics, not from a second statistic.

use super::*;

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE>
{
    /// Once the history of the fault kind in use holds half of `min_pulses` intervals (enough
    /// for `t_off` to 10 %, and half the evidence to start over): if the
    /// automatically chosen band does not time the entry of the fault they read, move to
    /// the band that does (once per estimator; a kind not yet decided waits). Cold: once.
    #[cold]
    #[inline(never)]
    pub(super) fn check_timing_band(&mut self) {
        let Ok(kind) = self.kind() else {
            return;
        };
        let hist = match kind {
            FaultKind::Outer => &self.outer,
            FaultKind::Inner => &self.inner,
        };
        if hist.len() < self.cfg.min_pulses.div_ceil(2) {
            return;
        }
        self.band_reason = BandReason::Kurtosis;
        let (Some((low_hz, high_hz)), Some(summary)) =
            (self.band_hz, hist.robust(self.cfg.outlier_k))
        else {
            return;
        };
        let t = summary.median / self.cfg.shaft_hz;
        let Ok(s) = sizing::here(&self.table, &self.cfg, kind).and_then(|h| h.size_m(t)) else {
            return;
        };
        let v = self
            .table
            .geometry()
            .surface_speed_m_s(f64::from(self.cfg.shaft_hz)) as f32;
        let t_off = s.size_m / v - t;
        let fs = self.cfg.fs_hz;
        let new_low = 1.05 * MIN_BAND_CYCLES / t_off;
        let new_high = (new_low * high_hz / low_hz).min(0.45 * fs);
        if !(t_off > 0.0 && new_low > low_hz && 1.5 * new_low < new_high) {
            return;
        }
        let Ok(c) = butterworth_bandpass4(fs, new_low, new_high) else {
            return;
        };
        self.restart_in_band(new_low, new_high, c);
        self.band_reason = BandReason::Timing;
    }

    /// Demodulate `[low_hz, high_hz]` with band-pass `c` from now on: every piece of state
    /// that depends on the band starts over (the signal ring, the pending capture, the
    /// template and its entry, the impact level, the rise offset, the interval histories and
    /// their age, the detection rate, the trigger and the envelope spectrum); the counters
    /// go on.
    fn restart_in_band(&mut self, low_hz: f32, high_hz: f32, c: [Coeffs; 4]) {
        self.bandpass = Cascade::new(c);
        self.band_hz = Some((low_hz, high_hz));
        self.ring.clear();
        self.pending = None;
        self.template.clear();
        self.entry = Entry::NotReady;
        self.hist_gap = 0.0;
        self.impact_level = 0.0;
        self.rise_offset = RunningMean::EMPTY;
        self.outer.clear();
        self.inner.clear();
        self.rev_best = None;
        self.timed_at = None;
        self.set_detection_rate(low_hz, high_hz);
    }
}
