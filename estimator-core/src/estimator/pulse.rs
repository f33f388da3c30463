//! Per captured pulse, once its full-rate envelope is in the capture memory
//! ([`super::stream`]): the impact, the impact-aligned template and what it says about the
//! entry, this capture's dual-impulse interval, and the interval histories it goes into.

use super::*;

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize, const TIMING: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE, TIMING>
{
    /// Per-pulse work: find the impact, add the capture to the impact-aligned template,
    /// ask the template where the entry is, and time this capture's entry near there
    /// ([`crate::template`]). The entry must stand above the noise floor (`level + 3·spread`
    /// of the trigger) and the envelope must dip between it and the impact; otherwise, or
    /// while the template does not show an entry, the capture counts as unpaired.
    /// `end` is the capture's last sample (signal-history index).
    pub(super) fn on_pulse(&mut self, end: u64) {
        self.counters.pulses = self.counters.pulses.saturating_add(1);
        if !matches!(self.work, Work::Capture(_)) {
            return;
        }
        let Some((p, peak)) = self.add_to_template() else {
            self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
            return;
        };
        if self.timing_band_hz.is_some()
            && self.template.count() == 2 * self.cfg.min_pulses as u32
            && self.template.floor_ratio() > MAX_TIMING_FLOOR
        {
            self.drop_timing_band();
            return;
        }
        // The trigger ignores events below a tenth of the typical impact (a running mean
        // over about 8 accepted captures, halved while none is: `relax_floor`).
        self.impact_level += (peak - self.impact_level) * 0.125;
        self.floor_rev = self.revolution;
        self.trigger.set_floor(IMPACT_FLOOR * self.impact_level);
        let Some((gap, window)) = self.entry_window() else {
            self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
            return;
        };
        let Some(g) = self.time_pair(p, gap, window) else {
            self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
            self.missed_entry();
            return;
        };
        if let Entry::Found { .. } = self.entry {
            self.template.timed();
        }
        self.push_interval(end, peak, g);
        if TIMING >= PULSE
            && self.cfg.timing_band == TimingBand::Auto
            && !self.timing_dropped
            && self.template.count().is_multiple_of(ENTRY_EVERY)
        {
            self.consider_timing_band();
        }
    }

    /// The capture's impact (the largest maximum within the anchor's uncertainty,
    /// [`Estimator::impact_reach`]), in capture samples, and its height; the capture is added
    /// to the template. `None` where it has no impact or the template refuses it.
    fn add_to_template(&mut self) -> Option<(usize, f32)> {
        let Work::Capture(buf) = &self.work else {
            return None;
        };
        let capture = buf.get(..self.capture_len).unwrap_or_default();
        let d = self.impact_reach();
        let anchor = self.capture_pre;
        let (lo, hi) = (
            anchor.saturating_sub(d + 1),
            (anchor + d + 1).min(capture.len()),
        );
        let (p, peak) = capture
            .get(lo..hi)
            .unwrap_or_default()
            .iter()
            .enumerate()
            .fold(None, |best: Option<(usize, f32)>, (k, &v)| match best {
                Some((_, bv)) if bv >= v => best,
                _ => Some((lo + k, v)),
            })?;
        self.template.add(capture, p).then_some((p, peak))
    }

    /// Where this capture's entry is looked for, in capture samples before the impact: the
    /// template's gap and a window around it (every admissible gap until the template is
    /// ready; `None` where it shows no entry, or two). The template is searched again here
    /// (every [`ENTRY_EVERY`]-th capture once settled), and where its entry moved, the
    /// intervals away from it are dropped.
    fn entry_window(&mut self) -> Option<(f32, f32)> {
        let fs = self.capture_rate_hz();
        let band = self.timed_band_hz().map_or(fs, |(a, b)| b - a);
        let resolution = (1.5 * fs / band).max(3.0);
        let search = EntrySearch {
            // Down to what the band resolves: where the loss of compression is closer to
            // the impact than `min_gap_s` the entering would be taken for it.
            min_gap: (self.timing.min_gap_s * fs).min(resolution),
            max_gap: self.timing.max_gap_s * fs,
            min_count: self.cfg.min_pulses as u32,
            resolution,
        };
        // The search reads an average of many pulses: once it is settled it is repeated
        // every ENTRY_EVERY-th capture only, and at most every ENTRY_EVERY_S (it costs ~26 k
        // instructions, a pulse ~50 k: at a high pulse rate the search would outweigh the
        // rest; the average of ~HORIZON captures moves little over ENTRY_EVERY_S).
        let n = self.template.count();
        let min = search.min_count.max(1);
        let now = self.counters.samples;
        let span = (ENTRY_EVERY_S * self.cfg.fs_hz) as u64;
        // The time limit holds while the entry is found: a template without one (a new
        // fault, the template restarted) is searched at every ENTRY_EVERY-th capture.
        let found = matches!(self.entry, Entry::Found { .. });
        let due = n.is_multiple_of(ENTRY_EVERY)
            && (!found || now.saturating_sub(self.entry_searched_at) >= span);
        if n <= 2 * min || due || self.entry == Entry::NotReady {
            self.entry = self.template.entry(&search);
            self.entry_searched_at = now;
        }
        let (gap, window) = match self.entry {
            Entry::Found { gap, .. } => (gap, (0.1 * gap).max(resolution)),
            // Until the template is ready every admissible entry is timed; what disagrees
            // with the template once it is ready is dropped below.
            Entry::NotReady => {
                let (a, b) = (search.min_gap, search.max_gap);
                (0.5 * (a + b), 0.5 * (b - a))
            }
            Entry::NotFound | Entry::Ambiguous { .. } => return None,
        };
        if let Entry::Found { .. } = self.entry {
            if (gap - self.hist_gap).abs() > window {
                let to_norm = self.cfg.shaft_hz / fs;
                keep_near(
                    [&mut self.outer, &mut self.inner],
                    &mut self.rev_best,
                    (gap - window) * to_norm,
                    (gap + window) * to_norm,
                );
                self.hist_gap = gap;
            }
        }
        Some((gap, window))
    }

    /// This capture's dual-impulse interval, speed-normalised (`T·f_shaft`): its entry near
    /// `gap ± window` samples before the impact at `p`, above the trigger's noise floor and
    /// with a dip before the impact, both events timed as [`Config::locate`] says.
    fn time_pair(&mut self, p: usize, gap: f32, window: f32) -> Option<f32> {
        let Work::Capture(buf) = &self.work else {
            return None;
        };
        let capture = buf.get(..self.capture_len).unwrap_or_default();
        let (level, spread) = self.trigger.level_spread();
        let min_amp = level + 3.0 * spread;
        let (k_entry, _) = entry_near(capture, p, gap, window, min_amp, self.timing.max_valley)?;
        let (t_entry, t_impact) = match self.timing.locate {
            Locate::Peak => (
                refine_log_parabolic(capture, k_entry),
                refine_log_parabolic(capture, p),
            ),
            Locate::Rise { fraction } => rises(capture, k_entry, p, fraction),
            Locate::PeakLessRise { fraction } => {
                let (peak_e, peak_i) = (
                    refine_log_parabolic(capture, k_entry),
                    refine_log_parabolic(capture, p),
                );
                let (rise_e, rise_i) = rises(capture, k_entry, p, fraction);
                self.rise_offset.push((peak_i - rise_i) - (peak_e - rise_e));
                (peak_e, peak_i)
            }
        };
        Some((t_impact - t_entry) / self.capture_rate_hz() * self.cfg.shaft_hz)
    }

    /// A timed interval `g` (speed-normalised) of the capture ending at `end` with impact
    /// height `peak`: into the outer history (every pulse), and the inner one by way of the
    /// revolution's strongest pulse (the load zone is passed once a revolution).
    fn push_interval(&mut self, end: u64, peak: f32, g: f32) {
        self.outer.push(g);
        self.timed_at = Some(end);
        match self.rev_best {
            Some((rev, best, _)) if rev == self.revolution => {
                if peak > best {
                    self.rev_best = Some((rev, peak, g));
                }
            }
            Some((_, _, best_g)) => {
                self.inner.push(best_g);
                self.rev_best = Some((self.revolution, peak, g));
            }
            None => self.rev_best = Some((self.revolution, peak, g)),
        }
    }

    /// How far from the capture's anchor its impact may lie, capture samples: the anchor is
    /// known to the detection decimation, and a timing band apart from the demodulation band
    /// delays the impact's envelope peak by less than the narrower band does (a 4th-order
    /// Butterworth band-pass delays by about `0.45/B`): up to half an inverse width of the
    /// demodulation band earlier.
    pub(super) fn impact_reach(&self) -> usize {
        if self.long.is_on() {
            return 1;
        }
        let d = self.decimation.max(1) as usize;
        match (self.timing_band_hz, self.band_hz) {
            (Some(_), Some((low_hz, high_hz))) => {
                d + libm::ceilf(0.5 * self.cfg.fs_hz / (high_hz - low_hz)) as usize
            }
            _ => d,
        }
    }
}

/// Each event's rising edge at `fraction` of its rise, from the valley before it: for the
/// entry at `k_entry`, the lowest point over as far back as it is from the impact; for the
/// impact at `p`, the valley between the two (fractional samples).
#[inline(never)]
fn rises(capture: &[f32], k_entry: usize, p: usize, fraction: f32) -> (f32, f32) {
    let back = p - k_entry;
    let base_e = min_over(capture, k_entry.saturating_sub(back), k_entry);
    let base_i = min_over(capture, k_entry, p);
    (
        rise(capture, k_entry, base_e, fraction),
        rise(capture, p, base_i, fraction),
    )
}

/// The template settled on (or moved to) an event: keep only the intervals (speed-normalised)
/// within `[lo, hi]` in `histories`, and the revolution's strongest pulse if it is. Cold:
/// when the template moves.
#[cold]
#[inline(never)]
#[cfg_attr(feature = "optimize-size", optimize(size))]
fn keep_near<const HIST: usize>(
    histories: [&mut History<HIST>; 2],
    rev_best: &mut Option<(u32, f32, f32)>,
    lo: f32,
    hi: f32,
) {
    let near = |v: &f32| *v >= lo && *v <= hi;
    for h in histories {
        h.retain(near);
    }
    if rev_best.is_some_and(|(_, _, g)| !near(&g)) {
        *rev_best = None;
    }
}
