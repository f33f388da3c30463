//! The band and the speed, set up from the stream: the band bank's learning and the band's
//! start, the timing band's choice and its drop, the detection rate, and the speed search's
//! start and result.

use super::*;

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize, const TIMING: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE, TIMING>
{
    /// Feed the band-selection bank while it learns; returns the samples left for the main
    /// path (all of them once the band is chosen, none while learning) and, when the
    /// learning window closes on a band, that band (for [`Estimator::start_band`], which the
    /// caller runs with this frame gone). Never inlined: its frame (the bank's per-band
    /// buffers) is not kept on the main path's stack, nor under the band's filter design.
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn learn<'x>(&mut self, xs: &'x [f32]) -> (&'x [f32], Option<Selection>) {
        let Some(bank) = self.bank.as_mut() else {
            return (xs, None);
        };
        let mut from = 0;
        let sel = loop {
            let rest = xs.get(from..).unwrap_or_default();
            let (used, chosen) = bank.process_block(rest);
            from += used;
            if !bank.is_done() {
                return (&[], None);
            }
            // The window closed. Without a usable band (no band had a kurtosis: a silent
            // start) learn again on what follows.
            match chosen {
                Some(found) => break found,
                None if used == 0 => return (&[], None),
                None => bank.restart(),
            }
        };
        (xs.get(from..).unwrap_or_default(), Some(sel))
    }

    /// The band is chosen: its band-pass is designed, the bank's memory is freed and the
    /// main path set up for it (a band that cannot be designed, which the bank's own check
    /// at configuration rules out, is learnt again). Apart (and never inlined): it runs
    /// once, and its frame (filter design, the spectrum's retuning) is not kept on the
    /// per-block path.
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn start_band(&mut self, sel: Selection) {
        let Ok(c) = butterworth_bandpass4(self.cfg.fs_hz, sel.low_hz, sel.high_hz) else {
            if let Some(bank) = self.bank.as_mut() {
                bank.restart();
            }
            return;
        };
        self.bank = None;
        self.bandpass = Cascade::new(c);
        self.band_hz = Some((sel.low_hz, sel.high_hz));
        self.set_detection_rate(sel.low_hz, sel.high_hz);
    }

    /// [`TimingBand::Auto`]: where the interval history would be read
    /// [`Status::BandLimited`] (the timing band's lower edge completes fewer than
    /// [`MIN_BAND_CYCLES`] over the unloading `L/v − T` of the size read), the captures are
    /// timed from now on in the lowest band of the bank's grid whose lower edge completes
    /// them over it (the unloading of the size read there, which reads the entry early: the
    /// least it can be), or the grid's highest band where none does, if it is above the band
    /// in use: the
    /// captures' own evidence chooses the timing band, and a fault the demodulation band
    /// times is never moved. What was timed in the old band starts over; a band whose average
    /// shows the impact too little above its floor is dropped ([`MAX_TIMING_FLOOR`]).
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn consider_timing_band(&mut self) {
        let e = self.assess();
        let (Status::BandLimited, Some(t), Some(kind), Some((low_hz, _))) =
            (e.status, e.interval_s, e.kind, self.timed_band_hz())
        else {
            return;
        };
        let here = sizing::here(&self.table, &self.cfg, kind);
        let Some(s) = here.ok().and_then(|h| h.size_m(t).ok()) else {
            return;
        };
        let v = self
            .table
            .geometry()
            .surface_speed_m_s(f64::from(self.cfg.shaft_hz)) as f32;
        let t_off = s.size_m / v - t;
        let need_hz = if t_off > 0.0 {
            MIN_BAND_CYCLES / t_off
        } else {
            f32::INFINITY
        };
        let fs = self.cfg.fs_hz;
        let grid = |i: usize| bank_band_hz(BANK_LOW_HZ, 0.45 * fs, BANK_BANDS, i);
        let mut higher = (0..BANK_BANDS).map(grid).filter(|b| b.0 > 1.01 * low_hz);
        let next = higher
            .clone()
            .find(|b| b.0 >= need_hz)
            .or(higher.next_back());
        let designed = next.and_then(|(lo, hi)| {
            butterworth_bandpass4(fs, lo, hi)
                .ok()
                .map(|c| ((lo, hi), c))
        });
        let Some((band, c)) = designed else {
            return;
        };
        self.timing_band_hz = Some(band);
        self.raw.rebase(c);
        self.restart_timing();
    }

    /// Choose the envelope decimation for the band and rebuild the trigger and the spectrum
    /// at that rate (kept at the full rate if either cannot be built there).
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn set_detection_rate(&mut self, low_hz: f32, high_hz: f32) {
        let fs = self.cfg.fs_hz;
        let d = libm::floorf(fs / (ENVELOPE_OVERSAMPLING * (high_hz - low_hz)));
        let d = if d.is_finite() {
            crate::num::clamp(d, 1.0, self.cfg.max_decimation.clamp(1, 4096) as f32) as u32
        } else {
            1
        };
        let fs_d = fs / d as f32;
        let freqs = self
            .table
            .geometry()
            .frequencies(f64::from(self.cfg.shaft_hz));
        if let (Ok(spectrum), Ok(trigger)) = (
            FaultAnalyzer::plan(fs_d, &freqs),
            detection_trigger(&self.cfg, fs_d, &freqs),
        ) {
            self.spectrum
                .configure(&spectrum, self.cfg.snr_threshold_db);
            self.trigger = trigger;
            self.decimation = d;
            self.dec_left = 0;
        }
        // The speed search runs on the same detection-rate envelope (once per estimator).
        if let (Some(span), None) = (self.cfg.speed_span, self.speed_fix) {
            self.start_speed_search(span, &freqs);
        }
        self.update_max_gap();
    }

    /// Start the speed search in the capture memory. Apart (and never inlined) because the
    /// search is built on the stack and moved in: only an estimator that searches pays for
    /// that frame (≈ 5 KB), once.
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn start_speed_search(&mut self, span: f32, freqs: &Frequencies) {
        let mut sc = SpeedConfig::new(self.cfg.shaft_hz);
        sc.span = span;
        let ratios = FaultRatios::from_frequencies(freqs);
        let fs = self.cfg.fs_hz / self.decimation as f32;
        if let Ok(search) = SpeedSearch::start(sc, fs, ratios) {
            self.work = Work::Speed(search);
            if self.pending.take().is_some() {
                // The capture memory is the search's now: the pending capture is lost.
                self.counters.pulses = self.counters.pulses.saturating_add(1);
                self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
            }
        }
    }

    /// The timing band's average shows the impact too little above its floor
    /// ([`MAX_TIMING_FLOOR`]): the captures are timed in the demodulation band from now on,
    /// and what was timed in the other band (the template, the intervals, the rise offset)
    /// starts over.
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn drop_timing_band(&mut self) {
        self.timing_band_hz = None;
        self.raw.reset(None);
        self.timing_dropped = true;
        self.restart_timing();
    }

    /// What was timed in one band (the template, the intervals, the rise offset) starts over
    /// in another.
    fn restart_timing(&mut self) {
        self.template.restart();
        self.entry = Entry::NotReady;
        self.hist_gap = 0.0;
        self.outer.clear();
        self.inner.clear();
        self.rev_best = None;
        self.timed_at = None;
        self.rise_offset = RunningMean::EMPTY;
    }

    /// Take the completed speed search's result: use the refined speed (the interval
    /// history, stored as `T·f`, is rescaled to it), and drop the search. Once per search:
    /// not inlined into the hot loop.
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn apply_speed_fix(&mut self) {
        let fix = match &self.work {
            Work::Speed(search) => search.fix(),
            Work::Capture(_) => return,
        };
        self.work.clear_capture();
        let Some(fix) = fix else {
            return;
        };
        let old = self.cfg.shaft_hz;
        let span = self.cfg.speed_span.unwrap_or(crate::speed::DEFAULT_SPAN);
        let moved = ((fix.shaft_hz - old) / old).abs() / span;
        // A fix far from the nominal speed needs more evidence: a healthy bearing's shaft
        // harmonics line up with a fault family at some speed inside a wide span (HIT-SM
        // healthy 600 rpm: the 4× shaft line is BPFO at +11 %).
        let fix = if fix.source != SpeedSource::Nominal
            && fix.strength_db < crate::speed::DEFAULT_MIN_STRENGTH_DB + FAR_FIX_DB * moved
        {
            SpeedFix {
                shaft_hz: old,
                source: SpeedSource::Nominal,
                kept: Some(crate::speed::KeptBecause::Weak),
                ..fix
            }
        } else {
            fix
        };
        self.speed_fix = Some(fix);
        if fix.source != SpeedSource::Nominal && self.set_speed_hz(fix.shaft_hz).is_ok() {
            // The spectrum so far was tuned to the nominal speed, now known to be off: it
            // starts over at the fix (a tachometer reading's retune keeps it).
            self.spectrum.retune_now();
            let k = self.cfg.shaft_hz / old;
            self.outer.scale(k);
            self.inner.scale(k);
            if let Some((rev, peak, g)) = self.rev_best {
                self.rev_best = Some((rev, peak, g * k));
            }
        }
    }
}
