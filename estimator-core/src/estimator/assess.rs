//! [`Estimator::estimate`]: the fault kind, the median interval and its spread, the table
//! inversion and the size bounds (docs/model.md §7).

use super::*;

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE>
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
        // the spectrum's lean is not a decision (HIT-SM healthy 900 rpm read `inner`).
        if est.status == Status::Measuring && self.cfg.fault == FaultSelect::Auto {
            est.kind = None;
        }
        est
    }

    /// [`Estimator::estimate`] before the kind is withheld while measuring.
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
            counters: self.counters,
            lookup_error: None,
            shaft_hz: self.cfg.shaft_hz,
            speed_fix: self.speed_fix,
            size_range_m: None,
        };
        if !self.is_configured() {
            return est;
        }
        let n = self.counters.samples.max(1) as f32;
        if self.counters.nonfinite_samples as f32 > INPUT_PROBLEM_FRACTION * n {
            est.status = Status::InputProblem(InputProblem::NonFinite);
            return est;
        }
        if self.counters.clipped_samples as f32 > INPUT_PROBLEM_FRACTION * n {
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
        // The spectrum's verdict needs the impulses it stands for: over 4·min_pulses fault
        // periods without a single pulse above the noise the lean is no fault (HIT-SM
        // healthy 900 rpm: BPFI 6.7 dB, not one pulse in 2 s).
        if self.cfg.fault == FaultSelect::Auto && self.counters.pulses == 0 {
            let freqs = self
                .table
                .geometry()
                .frequencies(f64::from(self.cfg.shaft_hz));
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
        // The table at this load and speed, read by every lookup below (in `f32`, the
        // firmware's FPU precision: `table::Real`).
        let (q, n_hz) = (self.cfg.load_n, self.cfg.shaft_hz);
        let here = self.table.at(kind, q, n_hz);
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
        // it (model, 1.27 mm at 1.5 Hz in a 7.5 ms capture: an event 1.15 ms before the
        // impact, −68 %): no size, whatever the pulses show.
        if here.as_ref().is_ok_and(|h| self.capture_too_short(h)) {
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
        let t = summary.median / fr;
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
        match here.and_then(|h| h.size_m(t)) {
            Ok(s) => {
                est.size_m = Some(s.size_m);
                est.status = match s.clamped {
                    Clamp::None => Status::Ok,
                    Clamp::Low => Status::BelowDetectionLimit,
                    Clamp::High => Status::OutsideTable,
                };
            }
            Err(e) => {
                est.status = lookup_status(e);
                est.lookup_error = Some(e);
                return est;
            }
        }
        let (lo, hi) = self.bounds(kind, t, spread, summary.used);
        est.size_low_m = lo;
        est.size_high_m = hi;
        if let Some((q_lo, q_hi)) = self.cfg.load_range_n {
            let at = |q: f32| {
                let q = clamp_to(self.table.load_axis_n(), q);
                let s = self.table.at(kind, q, n_hz).and_then(|h| h.size_m(t));
                s.ok().map(|s| s.size_m)
            };
            est.size_range_m = at(q_lo).zip(at(q_hi));
        }
        est
    }

    /// True if the capture cannot hold 1.05× the interval of the table's largest size at
    /// the current load and speed, `here` (false if the table cannot say: the lookup then
    /// reports).
    fn capture_too_short(&self, here: &SizeCurve<'_, '_, f32>) -> bool {
        let Some(largest) = self.table.size_axis_m().last() else {
            return false;
        };
        // The largest node rounded to `f32` may sit a hair above the node itself: the
        // lookup reads the axis rounded the same way, so it stays inside.
        here.interval_s(largest as f32)
            .is_ok_and(|t| 1.05 * t > self.capture_room_s)
    }

    /// Size bounds: the extreme sizes over the corners of `interval ± u`, `load ± tol`,
    /// `speed ± tol` (load and speed clamped to the table), with
    /// `u = 2·1.2533·σ/√n + timing_tolerance_s` (≈ 95 % interval of the median of `n`
    /// intervals of per-pulse spread `σ`, plus the systematic timing uncertainty). A corner
    /// whose interval is below the detection limit contributes the detection limit.
    fn bounds(
        &self,
        kind: FaultKind,
        t: f32,
        spread: f32,
        used: usize,
    ) -> (Option<f32>, Option<f32>) {
        let c = &self.cfg;
        let n = used.max(1) as f32;
        let u = 2.0 * 1.2533 * spread / crate::num::sqrtf(n) + c.timing_tolerance_s;
        let axis = clamp_to;
        let (q, f) = (c.load_n, c.shaft_hz);
        let (tq, tf) = (c.load_tolerance, c.speed_tolerance);
        // The load's corners: the given range, or the load ± its tolerance.
        let (q_lo, q_hi) = c.load_range_n.unwrap_or((q * (1.0 - tq), q * (1.0 + tq)));
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        let mut take =
            |at: &Result<SizeCurve<'_, '_, f32>, LookupError>, tt: f32, shorter: bool| {
                let Ok(at) = at else {
                    return;
                };
                let size = match at.size_m(tt) {
                    Ok(s) => Some(s.size_m),
                    Err(_) if shorter => Some(at.detection_limit_m()),
                    Err(_) => None,
                };
                if let Some(s) = size.filter(|s| s.is_finite()) {
                    lo = lo.min(s);
                    hi = hi.max(s);
                }
            };
        // Loads: both ends of the range and, for a range, the table's load nodes inside it
        // (at the light end of a wide range the element may not unload at all: that load
        // then says nothing, the lightest one that does bounds the size).
        let nodes = self
            .table
            .load_axis_n()
            .iter()
            .map(|x| x as f32)
            .filter(|&x| c.load_range_n.is_some() && x > q_lo && x < q_hi);
        let ends = [q_lo, q_hi];
        for qq in ends.into_iter().chain(nodes) {
            let qq = axis(self.table.load_axis_n(), qq);
            for df in [-1.0, 1.0] {
                let ff = axis(self.table.speed_axis_hz(), f * (1.0 + df * tf));
                let at = self.table.at(kind, qq, ff);
                take(&at, t - u, true);
                take(&at, t + u, false);
            }
        }
        let fin = |x: f32| x.is_finite().then_some(x);
        (fin(lo), fin(hi))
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

/// `x` clamped to the range of `axis` (its ends rounded to `f32`, as the lookup reads them).
fn clamp_to(axis: crate::table::Axis<'_>, x: f32) -> f32 {
    let end = |e: Option<f64>| e.map_or(x, |e| e as f32);
    let (lo, hi) = (end(axis.first()), end(axis.last()));
    crate::num::clamp(x, lo.min(hi), hi.max(lo))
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
