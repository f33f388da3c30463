//! [`Estimator::estimate`]: the fault kind, the median interval and its spread, the table
//! inversion and the size bounds (docs/model.md §7).

use super::*;
use crate::table::SizeCurve;

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize, const TIMING: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE, TIMING>
{
    /// The interval history of `kind`, oldest first, speed-normalised (`T·f_shaft`, in
    /// revolutions; divide by the shaft speed for seconds).
    pub fn interval_history(&self, kind: FaultKind) -> &[f32] {
        match kind {
            FaultKind::Outer => self.outer.values(),
            FaultKind::Inner => self.inner.values(),
        }
    }

    /// The envelope decimation of pulse detection and the envelope spectrum: the envelope
    /// is evaluated every this many samples (1 until the band is chosen; see
    /// [`ENVELOPE_OVERSAMPLING`]).
    pub fn envelope_decimation(&self) -> u32 {
        self.decimation
    }

    /// Longest dual-impulse interval that can be measured now, s: the table's largest size
    /// crossed at the current surface speed (+10 %), or what the capture holds before its
    /// impact, whichever is shorter. Where `PULSE` full-rate samples do not hold the
    /// former (e.g. `PULSE = 256` at 48 kHz holds 3.96 ms, while the NU1007 table's 1.3 mm
    /// at 1.5 Hz takes 9 ms) the capture is a long one, in cells of
    /// [`Estimator::capture_cell_samples`] samples ([`LONG_CAPTURE`]), and this is what it
    /// holds; only beyond cells of `LONG_CAPTURE` samples is it the shorter, and the status
    /// [`Status::CaptureTooShort`].
    pub fn max_interval_s(&self) -> f32 {
        self.timing.max_gap_s
    }

    /// The settings in force.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// What the impact-aligned template says about the entry so far.
    pub fn entry(&self) -> Entry {
        self.entry
    }

    /// The impact-aligned average envelope so far (impact last, normalised to 1), written
    /// into `out`; returns the filled part (see [`crate::template`]).
    pub fn template<'o>(&self, out: &'o mut [f32]) -> &'o [f32] {
        self.template.average(out)
    }

    /// The fault kind in use (selected, or decided so far).
    fn kind(&self) -> Result<FaultKind, Status> {
        match self.cfg.fault {
            FaultSelect::Outer => Ok(FaultKind::Outer),
            FaultSelect::Inner => Ok(FaultKind::Inner),
            FaultSelect::Auto => match self.spectrum.verdict() {
                None => Err(Status::Measuring),
                Some(Verdict::NoFault) => Err(Status::NoFaultFound),
                Some(Verdict::Outer) => Ok(FaultKind::Outer),
                Some(Verdict::Inner) => Ok(FaultKind::Inner),
            },
        }
    }

    /// The current estimate (median interval, its table inversion and the size bounds).
    pub fn estimate(&self) -> Estimate {
        let mut est = self.assess();
        // A kind is only reported with a status that rests on it: while still measuring
        // the spectrum's lean is not a decision (HIT-SM healthy 900 rpm read `inner`) until
        // the time domain corroborates it with `min_pulses` paired pulses (MFPT inner,
        // vload 3: 61 paired, too few intervals at the template's entry to size).
        let c = self.counters;
        let paired = c.pulses.saturating_sub(c.unpaired_pulses) as usize;
        if est.status == Status::Measuring
            && self.cfg.fault == FaultSelect::Auto
            && paired < self.cfg.min_pulses
        {
            est.kind = None;
        }
        est
    }

    /// [`Estimator::estimate`] before the kind is withheld while measuring, in the order a
    /// reading is refused: not configured, bad input, no kind, no pulse behind the kind,
    /// nothing to time, then the interval history's size ([`Estimator::size_history`]).
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn assess(&self) -> Estimate {
        let mut est = self.blank_estimate();
        if !self.is_configured() {
            est.status = Status::NotConfigured;
            return est;
        }
        if let Some(problem) = self.input_problem() {
            est.status = Status::InputProblem(problem);
            return est;
        }
        let kind = match self.kind() {
            Ok(k) => k,
            Err(s) => {
                est.status = s;
                return est;
            }
        };
        if self.no_pulse_behind(kind) {
            est.status = Status::NoFaultFound;
            return est;
        }
        est.kind = Some(kind);
        // The table at this load and speed, read by every lookup below.
        let here = sizing::here(&self.table, &self.cfg, kind);
        if let Some(status) = self.nothing_to_time(&here, &mut est) {
            est.status = status;
            return est;
        }
        self.size_history(kind, here, &mut est);
        est
    }

    /// The estimate's fields that hold whatever the status: `Measuring`, nothing sized.
    fn blank_estimate(&self) -> Estimate {
        Estimate {
            kind: None,
            interval_s: None,
            interval_spread_s: None,
            size_m: None,
            size_low_m: None,
            size_high_m: None,
            pulses_used: 0,
            status: Status::Measuring,
            evidence: self.spectrum.evidence(),
            band_hz: self.band_hz,
            timing_band_hz: self.timed_band_hz(),
            counters: self.counters,
            lookup_error: None,
            shaft_hz: self.cfg.shaft_hz,
            speed_fix: self.speed_fix,
            size_range_m: None,
            entry_prominence: match self.entry {
                Entry::Found { prominence, .. } => Some(prominence),
                _ => None,
            },
            evidence_age_s: self.evidence_age_s(),
            capture_cell_samples: self.long.cell(),
        }
    }

    /// What is wrong with the input over the input checks' window (the last 0.5–1 s: the
    /// previous bucket and the current one), if anything.
    fn input_problem(&self) -> Option<InputProblem> {
        let span = u64::from(health_span(self.cfg.fs_hz));
        let window = self
            .counters
            .samples
            .min(2 * span - u64::from(self.health_left).min(span));
        let n = window.max(1) as f32;
        let (now, prev) = (self.health_now, self.health_prev);
        if (now.nonfinite + prev.nonfinite) as f32 > INPUT_PROBLEM_FRACTION * n {
            return Some(InputProblem::NonFinite);
        }
        if (now.clipped + prev.clipped) as f32 > INPUT_PROBLEM_FRACTION * n {
            return Some(InputProblem::Clipping);
        }
        // `flat_run` counts repeats, so a run of `m` equal samples has `m − 1`.
        let silent = self
            .cfg
            .silent_s
            .is_some_and(|s| (self.counters.flat_run + 1) as f32 > s * self.cfg.fs_hz);
        silent.then_some(InputProblem::Silent)
    }

    /// The spectrum's verdict of `kind` needs the impulses it stands for: true where over
    /// 4·min_pulses fault periods not a single pulse stood above the noise (HIT-SM healthy
    /// 900 rpm: BPFI 6.7 dB, not one pulse in 2 s), so the lean is no fault.
    fn no_pulse_behind(&self, kind: FaultKind) -> bool {
        if self.cfg.fault != FaultSelect::Auto || self.counters.pulses != 0 {
            return false;
        }
        let freqs = self
            .table
            .geometry()
            .frequencies(f64::from(self.cfg.shaft_hz));
        let bpf = match kind {
            FaultKind::Outer => freqs.bpfo_hz,
            FaultKind::Inner => freqs.bpfi_hz,
        } as f32;
        let periods = self.armed_samples as f32 / self.cfg.fs_hz * bpf;
        periods >= 4.0 * self.cfg.min_pulses as f32
    }

    /// Why no interval can be read whatever the pulses show, if so: the load or speed is
    /// outside the table (said as such, with the lookup's error in `est`); no capture holds
    /// the table's largest interval at this speed, so something inside the spall would pass
    /// for the entry (model, 1.27 mm at 1.5 Hz in a 7.5 ms full-rate capture: an event
    /// 1.15 ms before the impact, −68 %; only where not even a long capture holds it,
    /// `update_max_gap`); or the averaged pulses show no entry, or two.
    fn nothing_to_time(
        &self,
        here: &Result<SizeCurve<'_, '_, f32>, LookupError>,
        est: &mut Estimate,
    ) -> Option<Status> {
        if let Err(e @ (LookupError::LoadOutOfRange { .. } | LookupError::SpeedOutOfRange { .. })) =
            here
        {
            est.lookup_error = Some(*e);
            return Some(Status::OutsideTable);
        }
        if self.capture_short {
            return Some(Status::CaptureTooShort);
        }
        match self.entry {
            Entry::Ambiguous { .. } => Some(Status::Ambiguous),
            // The averaged pulses show no entry before the impact: nothing to time.
            Entry::NotFound => Some(Status::Unpaired),
            Entry::NotReady | Entry::Found { .. } => None,
        }
    }

    /// The size of `kind`'s interval history at `here`, into `est`: the median interval
    /// less the rise offset, its spread, and the statuses that refuse a size (too few pulses,
    /// mostly unpaired, inconsistent, a weak entry, below the band's resolution), then the
    /// table inversion with its bounds and the evidence's freshness.
    fn size_history(
        &self,
        kind: FaultKind,
        here: Result<SizeCurve<'_, '_, f32>, LookupError>,
        est: &mut Estimate,
    ) {
        let hist = match kind {
            FaultKind::Outer => &self.outer,
            FaultKind::Inner => &self.inner,
        };
        let c = self.counters;
        let mostly_unpaired = u64::from(c.pulses) >= 4 * self.cfg.min_pulses as u64
            && 4 * u64::from(c.unpaired_pulses) > 3 * u64::from(c.pulses);
        let Some(summary) = hist.robust(self.cfg.outlier_k) else {
            if mostly_unpaired {
                est.status = Status::Unpaired;
            }
            return;
        };
        let fr = self.cfg.shaft_hz;
        let t = summary.median / fr - self.rise_offset_s();
        let spread = MAD_TO_SIGMA * summary.mad / fr;
        est.interval_s = Some(t);
        est.interval_spread_s = Some(spread);
        est.pulses_used = summary.used;
        if summary.used < self.cfg.min_pulses {
            if mostly_unpaired {
                est.status = Status::Unpaired;
            }
            return;
        }
        if !(spread.is_finite() && spread <= self.cfg.max_interval_cv * t) {
            est.status = Status::Inconsistent;
            return;
        }
        if sizing::weak_entry_below_limit(&self.table, self.entry, &here, self.cfg.shaft_hz, t) {
            est.status = Status::WeakEntry;
            est.size_high_m = here.ok().and_then(|h| h.size_m(t).ok()).map(|s| s.size_m);
            return;
        }
        let band = self.timed_band_hz();
        if let Some(b) = band {
            let resolution = resolution_s(self.capture_rate_hz(), b);
            if t < resolution {
                est.status = Status::BelowResolution;
                est.size_high_m = here
                    .ok()
                    .and_then(|h| h.size_m(resolution).ok())
                    .map(|s| s.size_m);
                return;
            }
        }
        let cell_s = if self.long.is_on() {
            self.long.cell() as f32 / self.cfg.fs_hz
        } else {
            0.0
        };
        let reading = sizing::size(
            &self.table,
            &self.cfg,
            kind,
            here,
            t,
            spread,
            summary.used,
            band,
            cell_s,
        );
        self.read_into(reading, est);
    }

    /// Timed at the peaks, the rising edges' interval is shorter by the impact's rise less
    /// the entry's, s. Only ever shorter (the bias it removes, an entry whose envelope rises
    /// with the whole unloading, only lengthens the peaks' interval; a weak entry's slow
    /// rise is noise), and by at most the band's timing uncertainty.
    fn rise_offset_s(&self) -> f32 {
        match (self.cfg.locate, self.timed_band_hz()) {
            (Locate::PeakLessRise { .. }, Some((low_hz, high_hz))) => {
                let most = 2.0 * BIAS_PER_INVERSE_BAND / (high_hz - low_hz);
                crate::num::clamp(self.rise_offset.mean / self.capture_rate_hz(), 0.0, most)
            }
            _ => 0.0,
        }
    }

    /// A table reading (or its failure) into `est`: the size unless band-limited, the
    /// bounds, and `ok` only on evidence younger than the freshness bound (BPFO periods).
    fn read_into(&self, reading: Result<sizing::Reading, LookupError>, est: &mut Estimate) {
        match reading {
            Ok(reading) => {
                est.size_m = (reading.status != Status::BandLimited).then_some(reading.size_m);
                est.status = reading.status;
                let freqs = self
                    .table
                    .geometry()
                    .frequencies(f64::from(self.cfg.shaft_hz));
                let bound_s = self.cfg.max_evidence_age_periods / freqs.bpfo_hz as f32;
                if est.status == Status::Ok && est.evidence_age_s.is_none_or(|a| a >= bound_s) {
                    est.status = Status::Stale;
                }
                est.size_low_m = reading.low_m;
                est.size_high_m = reading.high_m;
                est.size_range_m = reading
                    .range_m
                    .filter(|_| reading.status != Status::BandLimited);
            }
            Err(e) => {
                est.status = lookup_status(e);
                est.lookup_error = Some(e);
            }
        }
    }

    /// Seconds of stream since the last capture that gave the history an interval.
    #[inline(never)]
    fn evidence_age_s(&self) -> Option<f32> {
        let t = self.timed_at?;
        Some(self.ring.count().saturating_sub(t) as f32 / self.cfg.fs_hz)
    }

    /// The paper's Step-4 size from the current median interval, for reference size `l0_m`
    /// (m) of the measured kind.
    pub fn step4_size_m(&self, l0_m: f64) -> Option<f64> {
        let e = self.estimate();
        step4_size_m(
            &self.table,
            e.kind?,
            f64::from(self.cfg.load_n),
            f64::from(self.cfg.shaft_hz),
            l0_m,
            f64::from(e.interval_s?),
        )
        .ok()
    }
}

/// The status a failed table lookup stands for.
fn lookup_status(e: LookupError) -> Status {
    match e {
        LookupError::BelowDetectionLimit { .. } | LookupError::NonPositiveInterval => {
            Status::BelowDetectionLimit
        }
        LookupError::LoadOutOfRange { .. }
        | LookupError::SpeedOutOfRange { .. }
        | LookupError::SizeOutOfRange { .. }
        | LookupError::KindMissing(_) => Status::OutsideTable,
        LookupError::NonFinite => Status::InputProblem(InputProblem::NonFinite),
    }
}
