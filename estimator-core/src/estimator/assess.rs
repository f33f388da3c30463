//! [`Estimator::estimate`]: the fault kind, the median interval and its spread, the table
//! inversion and the size bounds (docs/model.md §7).

use super::*;

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize, const TIMING: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE, TIMING>
{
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

    /// [`Estimator::estimate`] before the kind is withheld while measuring.
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn assess(&self) -> Estimate {
        let mut est = Estimate {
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
        };
        if !self.is_configured() {
            est.status = Status::NotConfigured;
            return est;
        }
        // The input checks read the last 0.5–1 s: the previous bucket and the current one.
        let span = u64::from(health_span(self.cfg.fs_hz));
        let window = self
            .counters
            .samples
            .min(2 * span - u64::from(self.health_left).min(span));
        let n = window.max(1) as f32;
        let (now, prev) = (self.health_now, self.health_prev);
        if (now.nonfinite + prev.nonfinite) as f32 > INPUT_PROBLEM_FRACTION * n {
            est.status = Status::InputProblem(InputProblem::NonFinite);
            return est;
        }
        if (now.clipped + prev.clipped) as f32 > INPUT_PROBLEM_FRACTION * n {
            est.status = Status::InputProblem(InputProblem::Clipping);
            return est;
        }
        if let Some(silent_s) = self.cfg.silent_s {
            // `flat_run` counts repeats, so a run of `m` equal samples has `m − 1`.
            if (self.counters.flat_run + 1) as f32 > silent_s * self.cfg.fs_hz {
                est.status = Status::InputProblem(InputProblem::Silent);
                return est;
            }
        }
        let kind = match self.kind() {
            Ok(k) => k,
            Err(s) => {
                est.status = s;
                return est;
            }
        };
        let freqs = self
            .table
            .geometry()
            .frequencies(f64::from(self.cfg.shaft_hz));
        // The spectrum's verdict needs the impulses it stands for: over 4·min_pulses fault
        // periods without a single pulse above the noise the lean is no fault (HIT-SM
        // healthy 900 rpm: BPFI 6.7 dB, not one pulse in 2 s).
        if self.cfg.fault == FaultSelect::Auto && self.counters.pulses == 0 {
            let bpf = match kind {
                FaultKind::Outer => freqs.bpfo_hz,
                FaultKind::Inner => freqs.bpfi_hz,
            } as f32;
            let periods = self.armed_samples as f32 / self.cfg.fs_hz * bpf;
            if periods >= 4.0 * self.cfg.min_pulses as f32 {
                est.status = Status::NoFaultFound;
                return est;
            }
        }
        est.kind = Some(kind);
        let hist = match kind {
            FaultKind::Outer => &self.outer,
            FaultKind::Inner => &self.inner,
        };
        let c = self.counters;
        // The table at this load and speed, read by every lookup below.
        let here = sizing::here(&self.table, &self.cfg, kind);
        // Load or speed outside the table: said as such, whatever the pulses show.
        if let Err(e @ (LookupError::LoadOutOfRange { .. } | LookupError::SpeedOutOfRange { .. })) =
            here
        {
            est.status = Status::OutsideTable;
            est.lookup_error = Some(e);
            return est;
        }
        // A capture that cannot hold the table's largest interval at this speed cannot see
        // the entry of a fault that large, and something inside the spall then passes for
        // it (model, 1.27 mm at 1.5 Hz in a 7.5 ms full-rate capture: an event 1.15 ms
        // before the impact, −68 %): no size, whatever the pulses show. Only where not even
        // a long capture holds it (`update_max_gap`).
        if self.capture_short {
            est.status = Status::CaptureTooShort;
            return est;
        }
        match self.entry {
            Entry::Ambiguous { .. } => {
                est.status = Status::Ambiguous;
                return est;
            }
            // The averaged pulses show no entry before the impact: nothing to time.
            Entry::NotFound => {
                est.status = Status::Unpaired;
                return est;
            }
            Entry::NotReady | Entry::Found { .. } => {}
        }
        let mostly_unpaired = u64::from(c.pulses) >= 4 * self.cfg.min_pulses as u64
            && 4 * u64::from(c.unpaired_pulses) > 3 * u64::from(c.pulses);
        let Some(summary) = hist.robust(self.cfg.outlier_k) else {
            if mostly_unpaired {
                est.status = Status::Unpaired;
            }
            return est;
        };
        let fr = self.cfg.shaft_hz;
        // Timed at the peaks; the rising edges' interval is shorter by the impact's rise less
        // the entry's. Only ever shorter (the bias it removes, an entry whose envelope rises
        // with the whole unloading, only lengthens the peaks' interval; a weak entry's slow
        // rise is noise), and by at most the band's timing uncertainty.
        let offset_s = match (self.cfg.locate, self.timed_band_hz()) {
            (Locate::PeakLessRise { .. }, Some((low_hz, high_hz))) => {
                let most = 2.0 * BIAS_PER_INVERSE_BAND / (high_hz - low_hz);
                crate::num::clamp(self.rise_offset.mean / self.capture_rate_hz(), 0.0, most)
            }
            _ => 0.0,
        };
        let t = summary.median / fr - offset_s;
        let spread = MAD_TO_SIGMA * summary.mad / fr;
        est.interval_s = Some(t);
        est.interval_spread_s = Some(spread);
        est.pulses_used = summary.used;
        if summary.used < self.cfg.min_pulses {
            if mostly_unpaired {
                est.status = Status::Unpaired;
            }
            return est;
        }
        if !(spread.is_finite() && spread <= self.cfg.max_interval_cv * t) {
            est.status = Status::Inconsistent;
            return est;
        }
        if sizing::weak_entry_below_limit(&self.table, self.entry, &here, self.cfg.shaft_hz, t) {
            est.status = Status::WeakEntry;
            est.size_high_m = here.ok().and_then(|h| h.size_m(t).ok()).map(|s| s.size_m);
            return est;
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
                return est;
            }
        }
        match sizing::size(
            &self.table,
            &self.cfg,
            kind,
            here,
            t,
            spread,
            summary.used,
            band,
            if self.long.is_on() {
                self.long.cell() as f32 / self.cfg.fs_hz
            } else {
                0.0
            },
        ) {
            Ok(reading) => {
                est.size_m = (reading.status != Status::BandLimited).then_some(reading.size_m);
                est.status = reading.status;
                // Freshness: `ok` only on evidence younger than the bound (BPFO periods).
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
        est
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
