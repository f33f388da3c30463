//! The band for timing: once half the intervals a size needs are in, the estimator checks that the
//! band in use times the entry ([`MIN_BAND_CYCLES`]); where it does not and a higher band
//! fits below `0.45·fs`, it moves once to the band that starts at `1.05 · MIN_BAND_CYCLES /
//! t_off` and is as many octaves wide as the learnt one (up to `0.45·fs`), and starts the
//! pulse evidence over there ([`BandReason::Timing`]). The learnt band's width is kept: the
//! kurtogram chose it against what lies around it (on the HIT-SM table's model a seat mode
//! at 18 kHz rings without pause, and a band reaching it has a flat envelope).
//!
//! A move is on probation: the band is kept once it gives intervals, else the estimator goes
//! back to the learnt band ([`Estimator::check_moved_band`]). The fault kind decided before
//! a move stands until the spectrum, restarted with the band, decides it again.
//!
//! Why not a second learning window: the band bank chooses by envelope kurtosis, which
//! favours the band where the impacts carry most of their energy (on the ball tables' model
//! recordings with noise, the seat mode's); the entry is timed without bias only in a band
//! whose lowest frequency is fast against the element's unloading, and the widest such band
//! has the finest time resolution the signal allows. The fault's own reading gives the unloading time
//! `t_off = L/v − T`, so the band follows from the physics, not from a second statistic.

use super::*;

/// Revolutions a moved band has to give half of `min_pulses` intervals before the estimator
/// goes back to the learnt band: three times what an inner fault (one load-zone passage a
/// revolution) needs at the default `min_pulses`.
pub const MOVED_BAND_REVS: u32 = 40;

/// A move to the band for timing, on probation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Moved {
    /// The learnt band, Hz.
    pub(super) from_hz: (f32, f32),
    /// The revolution of the move.
    pub(super) at_revolution: u32,
    /// Whether the new band has timed an interval yet (until then the learnt band's
    /// intervals stand).
    pub(super) timed: bool,
}

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE>
{
    /// Once the template shows the entry and the history of the fault kind in use holds half
    /// of `min_pulses` intervals (enough for `t_off` to 10 %): if the
    /// automatically chosen band does not time the entry of the fault they read, move to
    /// the band that does (once per estimator; a kind not yet decided waits). Cold: once.
    #[cold]
    #[inline(never)]
    pub(super) fn check_timing_band(&mut self) {
        // The template must show the entry: before it does every admissible gap is timed.
        let (Ok(kind), Entry::Found { .. }) = (self.kind(), self.entry) else {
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
        self.moved = Some(Moved {
            from_hz: (low_hz, high_hz),
            at_revolution: self.revolution,
            timed: false,
        });
        self.kind_hint = self.spectrum.verdict();
        self.restart_in_band(new_low, new_high, c);
        self.band_reason = BandReason::Timing;
    }

    /// Once per revolution after a move: the new band is kept once it has given half of
    /// `min_pulses` intervals; if it has not within [`MOVED_BAND_REVS`] revolutions (the
    /// fault's impulses are too weak up there), the estimator goes back to the learnt band
    /// for good ([`BandReason::Kurtosis`]; the status will say `band_limited`). Cold: a few
    /// times per estimator.
    #[cold]
    #[inline(never)]
    pub(super) fn check_moved_band(&mut self) {
        let Some(m) = self.moved else {
            return;
        };
        if m.timed && self.outer.len().max(self.inner.len()) >= self.cfg.min_pulses.div_ceil(2) {
            self.moved = None;
        } else if self.revolution.wrapping_sub(m.at_revolution) >= MOVED_BAND_REVS {
            let (low_hz, high_hz) = m.from_hz;
            if let Ok(c) = butterworth_bandpass4(self.cfg.fs_hz, low_hz, high_hz) {
                if m.timed {
                    // The learnt band's intervals are gone: measure there again.
                    self.first_in_moved_band();
                }
                self.restart_in_band(low_hz, high_hz, c);
            }
            self.band_reason = BandReason::Kurtosis;
            self.moved = None;
        }
    }

    /// The moved band's first interval: the learnt band's intervals, which stood until now,
    /// give way to the new band's.
    #[cold]
    #[inline(never)]
    pub(super) fn first_in_moved_band(&mut self) {
        self.outer.clear();
        self.inner.clear();
        self.rev_best = None;
        if let Some(m) = self.moved.as_mut() {
            m.timed = true;
        }
    }

    /// Demodulate `[low_hz, high_hz]` with band-pass `c` from now on: every piece of state
    /// that depends on the band starts over (the signal ring, the pending capture, the
    /// template and its entry, the impact level, the rise offset, the detection rate, the
    /// trigger and the envelope spectrum); the counters and the interval histories go on
    /// (the learnt band's stand until the new band times its first interval,
    /// [`Estimator::first_in_moved_band`]).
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
        self.set_detection_rate(low_hz, high_hz);
    }
}
