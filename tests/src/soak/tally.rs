//! Every estimate against the truth of its moment, in constant memory: the scenario suite's
//! definitions (`tests/tests/scenarios.rs`, [`crate::scenario::judge`]): an `ok` more than
//! the tolerance off the truth's size is *wrong*; an `ok` on evidence as old as the freshness
//! bound (BPFO periods at the truth's speed), or with none, is *stale*; after every change
//! (size, load, speed; the end of an event) an `ok` within the tolerance must come within
//! the recovery allowance (fault passages), else the change is *slow*.

use estimator_core::estimator::{Estimate, Status};
use estimator_core::kinematics::Geometry;
use table_gen::schedule::Truth;

/// Bins of the |error| histogram of `ok` estimates: 0.01 % wide up to 20 %, then one more.
const BINS: usize = 2001;
/// Failure lines kept for the report (the counts are complete).
const KEEP: usize = 20;
/// Changes awaiting recovery at once, at most (more are counted, not followed).
const PENDING: usize = 64;

/// A change awaiting an `ok` within the tolerance.
#[derive(Debug, Clone, Copy)]
struct Pending {
    t_s: f64,
    deadline_s: f64,
    what: &'static str,
}

/// The counts so far.
#[derive(Debug, Clone)]
pub struct Tally {
    /// Size tolerance of an `ok`, relative.
    pub tolerance: f64,
    /// The freshness bound, BPFO periods.
    pub max_age_periods: f64,
    /// Passages within which a change must be recovered from.
    pub passages: f64,
    /// Estimates checked.
    pub checked: u64,
    /// Of them `ok`.
    pub ok: u64,
    /// `ok` within the tolerance.
    pub good: u64,
    /// `ok` off by more than the tolerance.
    pub wrong: u64,
    /// `ok` on stale evidence.
    pub stale: u64,
    /// Changes followed.
    pub changes: u64,
    /// Changes not recovered from within the allowance.
    pub slow: u64,
    /// Changes not followed (more than 64 awaiting at once).
    pub unfollowed: u64,
    /// Largest |error| of an `ok`, relative.
    pub max_error: f64,
    /// Sum of the signed errors of `ok`, relative (for the mean).
    pub sum_error: f64,
    /// The first failures, one a line.
    pub failures: Vec<String>,
    /// Estimates per status name.
    pub statuses: Vec<(&'static str, u64)>,
    hist: Vec<u64>,
    pending: Vec<Pending>,
}

impl Tally {
    /// An empty tally with the suite's criteria.
    pub fn new(tolerance: f64, max_age_periods: f64, passages: f64) -> Self {
        Self {
            tolerance,
            max_age_periods,
            passages,
            checked: 0,
            ok: 0,
            good: 0,
            wrong: 0,
            stale: 0,
            changes: 0,
            slow: 0,
            unfollowed: 0,
            max_error: 0.0,
            sum_error: 0.0,
            failures: Vec::with_capacity(KEEP),
            statuses: Vec::with_capacity(16),
            hist: vec![0; BINS],
            pending: Vec::with_capacity(PENDING),
        }
    }

    fn keep(&mut self, line: String) {
        if self.failures.len() < KEEP {
            self.failures.push(line);
        }
    }

    /// A change at `t_s` (speed `speed_hz`, fault period from `g`) to recover from.
    pub fn change(&mut self, t_s: f64, speed_hz: f64, g: &Geometry, what: &'static str) {
        self.changes += 1;
        if self.pending.len() >= PENDING {
            self.unfollowed += 1;
            return;
        }
        let deadline_s = t_s + self.passages / g.frequencies(speed_hz).bpfo_hz;
        self.pending.push(Pending {
            t_s,
            deadline_s,
            what,
        });
    }

    /// Check `est`, read at `t_s`, against `truth`.
    pub fn check(&mut self, t_s: f64, est: &Estimate, truth: &Truth, g: &Geometry) {
        self.checked += 1;
        let name = est.status.as_str();
        match self.statuses.iter_mut().find(|(n, _)| *n == name) {
            Some((_, c)) => *c += 1,
            None => self.statuses.push((name, 1)),
        }
        let error = (est.status == Status::Ok)
            .then_some(est.size_m)
            .flatten()
            .map(|s| f64::from(s) / truth.size_m - 1.0);
        let good = error.is_some_and(|e| e.abs() <= self.tolerance);
        self.settle(t_s, good);
        let Some(e) = error else { return };
        self.ok += 1;
        self.sum_error += e;
        self.max_error = self.max_error.max(e.abs());
        self.hist[((e.abs() * 1e4) as usize).min(BINS - 1)] += 1;
        let line = |what: &str| {
            format!(
                "{what} t {t_s:.1} s: ok {:.4} mm, truth {:.4} mm ({:+.2} %) at {:.0} N, {:.2} Hz, age {:?}",
                f64::from(est.size_m.unwrap_or(f32::NAN)) * 1e3,
                truth.size_m * 1e3,
                e * 100.0,
                truth.load_n,
                truth.speed_hz,
                est.evidence_age_s
            )
        };
        if good {
            self.good += 1;
        } else {
            self.wrong += 1;
            self.keep(line("wrong"));
        }
        let bound_s = self.max_age_periods / g.frequencies(truth.speed_hz).bpfo_hz;
        if est.evidence_age_s.is_none_or(|a| f64::from(a) >= bound_s) {
            self.stale += 1;
            self.keep(line("stale"));
        }
    }

    /// Settle the pending changes at `t_s`: recovered where `good`, slow past the deadline.
    fn settle(&mut self, t_s: f64, good: bool) {
        let mut late = Vec::new();
        self.pending.retain(|p| {
            if t_s < p.t_s {
                return true;
            }
            if t_s <= p.deadline_s {
                return !good;
            }
            late.push(*p);
            false
        });
        for p in late {
            self.slow += 1;
            self.keep(format!(
                "slow: {} at {:.1} s, no ok within {:.0} % by {:.1} s",
                p.what,
                p.t_s,
                self.tolerance * 100.0,
                p.deadline_s
            ));
        }
    }

    /// The |error| of `ok` estimates below which a fraction `q` of them lies, relative (to
    /// the histogram's 0.01 %).
    pub fn error_quantile(&self, q: f64) -> f64 {
        let target = (q * self.ok as f64).ceil().max(1.0) as u64;
        let mut seen = 0;
        for (i, c) in self.hist.iter().enumerate() {
            seen += c;
            if seen >= target {
                return (i + 1) as f64 * 1e-4;
            }
        }
        f64::NAN
    }
}
