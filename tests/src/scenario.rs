//! Streams whose conditions change: a schedule rendered from the model
//! ([`table_gen::schedule`]), streamed through the estimator in blocks as firmware would, a
//! tachometer and a load signal updating it, and every estimate judged against the truth of
//! its moment (`tests/tests/scenarios.rs`, docs/scenarios.md).

use estimator_core::estimator::{Config, Estimate, Estimator, Status};
use estimator_core::table::{FaultKind, Table};
use estimator_core::testing::Lcg64;
use table_gen::bearing::Bearing;
use table_gen::schedule::{self, Rendered, Schedule, Truth};

use crate::model_suite::root;

/// How the stream reaches the estimator.
#[derive(Debug, Clone, Copy)]
pub struct Feed {
    /// Samples per `process` call.
    pub block: usize,
    /// A tachometer: `set_speed_hz` every this many seconds (`None`: only when the speed
    /// changes, exactly).
    pub tacho_every_s: Option<f64>,
    /// The tachometer's relative jitter: each reading is the truth × (1 + `u`), `u` uniform
    /// in ±this.
    pub tacho_jitter: f64,
    /// A load signal: `set_load_n` when the load changes (`false`: never).
    pub load_signal: bool,
    /// The estimate is read every this many seconds.
    pub report_every_s: f64,
    /// Seed of the tachometer's jitter.
    pub seed: u64,
}

impl Default for Feed {
    /// 512-sample blocks, the speed and load told when they change, an estimate a second.
    fn default() -> Self {
        Self {
            block: 512,
            tacho_every_s: None,
            tacho_jitter: 0.0,
            load_signal: true,
            report_every_s: 1.0,
            seed: 1,
        }
    }
}

/// One estimate and the truth of its moment.
#[derive(Debug, Clone, Copy)]
pub struct Report {
    /// Stream time, s.
    pub t_s: f64,
    /// The estimate.
    pub est: Estimate,
    /// The conditions at `t_s`.
    pub truth: Truth,
}

impl Report {
    /// The relative size error of an `ok` estimate.
    pub fn ok_error(&self) -> Option<f64> {
        (self.est.status == Status::Ok)
            .then_some(self.est.size_m)
            .flatten()
            .map(|s| f64::from(s) / self.truth.size_m - 1.0)
    }
}

/// The bearing `tables/<name>.toml` and its table's bytes.
pub fn bearing(name: &str) -> (Bearing, Vec<u8>) {
    let dir = root().join("tables");
    let b = Bearing::load(&dir.join(format!("{name}.toml"))).unwrap();
    let bytes = std::fs::read(dir.join(format!("{name}.tbl"))).unwrap();
    (b, bytes)
}

/// Render `schedule` on the bearing.
pub fn render(b: &Bearing, schedule: &Schedule) -> Rendered {
    schedule::render(b, schedule).unwrap()
}

/// Stream `r` (sampled at `fs_hz`) through an estimator configured by `cfg` (its speed and
/// load are the first stretch's), as `feed` says.
pub fn stream(table: Table<'_>, cfg: Config, r: &Rendered, fs_hz: f64, feed: &Feed) -> Vec<Report> {
    let mut est: Estimator<'_, 1024> = Estimator::new(cfg, table).unwrap();
    let mut lcg = Lcg64(feed.seed.wrapping_mul(6_364_136_223_846_793_005) | 1);
    let mut uniform = move || lcg.uniform() - 0.5;
    let first = r.truth.first().copied().unwrap();
    let (mut speed, mut load) = (first.speed_hz, first.load_n);
    let mut next_tacho = 0.0;
    let mut next_report = feed.report_every_s;
    let mut out = Vec::new();
    let mut buf = vec![0f32; feed.block];
    for (i, chunk) in r.signal.chunks(feed.block).enumerate() {
        let t = (i * feed.block) as f64 / fs_hz;
        let now = *r.truth_at(t).unwrap();
        if feed.load_signal && now.load_n != load {
            load = now.load_n;
            est.set_load_n(load as f32).unwrap();
        }
        match feed.tacho_every_s {
            Some(every) if t >= next_tacho => {
                let reading = now.speed_hz * (1.0 + 2.0 * feed.tacho_jitter * uniform());
                est.set_speed_hz(reading as f32).unwrap();
                next_tacho += every;
            }
            None if now.speed_hz != speed => {
                est.set_speed_hz(now.speed_hz as f32).unwrap();
            }
            _ => {}
        }
        speed = now.speed_hz;
        let x = buf.get_mut(..chunk.len()).unwrap();
        for (d, s) in x.iter_mut().zip(chunk) {
            *d = *s as f32;
        }
        est.process(x);
        let end = ((i + 1) * feed.block) as f64 / fs_hz;
        while end >= next_report {
            out.push(Report {
                t_s: end,
                est: est.estimate(),
                truth: *r.truth_at(end).unwrap(),
            });
            next_report += feed.report_every_s;
        }
    }
    out
}

/// What a stream's reports show against the truth.
#[derive(Debug, Clone, Default)]
pub struct Verdict {
    /// `ok` reports more than the tolerance off the truth of their moment.
    pub wrong: Vec<String>,
    /// `ok` reports on evidence older than the freshness bound.
    pub stale: Vec<String>,
    /// Changes after which no `ok` within the tolerance came within the allowance.
    pub slow: Vec<String>,
    /// Time of the first `ok` within the tolerance, s.
    pub first_ok_s: Option<f64>,
    /// Of the reports after `first_ok_s`, the fraction `ok` within the tolerance.
    pub ok_fraction: f64,
}

impl Verdict {
    /// Every failure, one a line.
    pub fn failures(&self) -> Vec<String> {
        self.wrong
            .iter()
            .chain(&self.stale)
            .chain(&self.slow)
            .cloned()
            .collect()
    }
}

/// A change of the conditions, or the end of an event, at `t_s`: the estimate must be `ok`
/// within `tolerance` again within `passages` fault periods.
#[derive(Debug, Clone, Copy)]
pub struct Change {
    /// When, s.
    pub t_s: f64,
    /// What, for the report.
    pub what: &'static str,
}

/// The end of each of `schedule`'s events, as a change to recover from.
pub fn event_ends(schedule: &Schedule) -> Vec<Change> {
    schedule
        .events
        .iter()
        .map(|e| {
            let (at_s, duration_s, what) = match *e {
                schedule::Event::Knock {
                    at_s, duration_s, ..
                } => (at_s, duration_s, "knock"),
                schedule::Event::Dropout { at_s, duration_s } => (at_s, duration_s, "dropout"),
                schedule::Event::Nan { at_s, duration_s } => (at_s, duration_s, "NaN"),
                schedule::Event::Clip {
                    at_s, duration_s, ..
                } => (at_s, duration_s, "clipping"),
            };
            Change {
                t_s: at_s + duration_s,
                what,
            }
        })
        .collect()
}

/// Judge `reports` of a `kind` fault on `geometry`'s bearing: no `ok` off the truth by more
/// than `tolerance` or on stale evidence (`max_age_periods` BPFO periods), and after each of
/// `changes` (plus every change of the truth's size, load, speed or gain) an `ok` within
/// `tolerance` within `passages` fault periods, where the stream lasts that long.
pub fn judge(
    reports: &[Report],
    table: &Table<'_>,
    kind: FaultKind,
    tolerance: f64,
    passages: f64,
    max_age_periods: f64,
    changes: &[Change],
) -> Verdict {
    let g = table.geometry();
    let period = |speed_hz: f64| {
        let f = g.frequencies(speed_hz);
        1.0 / match kind {
            FaultKind::Outer => f.bpfo_hz,
            FaultKind::Inner => f.bpfi_hz,
        }
    };
    let mut v = Verdict::default();
    for r in reports {
        let Some(e) = r.ok_error() else { continue };
        let line = || {
            format!(
                "t {:.1} s: ok {:.4} mm, truth {:.4} mm ({:+.1} %) at {:.0} N, {:.3} Hz, age {:?}",
                r.t_s,
                f64::from(r.est.size_m.unwrap_or(f32::NAN)) * 1e3,
                r.truth.size_m * 1e3,
                e * 100.0,
                r.truth.load_n,
                r.truth.speed_hz,
                r.est.evidence_age_s
            )
        };
        if e.abs() > tolerance {
            v.wrong.push(line());
        }
        let bound = max_age_periods / g.frequencies(r.truth.speed_hz).bpfo_hz;
        if r.est.evidence_age_s.is_none_or(|a| f64::from(a) >= bound) {
            v.stale.push(line());
        }
    }
    let good = |r: &Report| r.ok_error().is_some_and(|e| e.abs() <= tolerance);
    v.first_ok_s = reports.iter().find(|r| good(r)).map(|r| r.t_s);
    if let Some(t0) = v.first_ok_s {
        let after: Vec<_> = reports.iter().filter(|r| r.t_s >= t0).collect();
        v.ok_fraction = after.iter().filter(|r| good(r)).count() as f64 / after.len() as f64;
    }
    // The truth's own changes, then the events'.
    let mut all: Vec<Change> = Vec::new();
    for w in reports.windows(2) {
        let (a, b) = (w[0].truth, w[1].truth);
        if a.size_m != b.size_m
            || a.load_n != b.load_n
            || a.speed_hz != b.speed_hz
            || a.gain != b.gain
        {
            all.push(Change {
                t_s: b.start_s.max(a.end_s),
                what: "conditions",
            });
        }
    }
    all.extend_from_slice(changes);
    let end = reports.last().map_or(0.0, |r| r.t_s);
    for c in all {
        let at = reports.iter().find(|r| r.t_s >= c.t_s);
        let Some(at) = at else { continue };
        let allowance = passages * period(at.truth.speed_hz);
        if c.t_s + allowance > end {
            continue;
        }
        let back = reports
            .iter()
            .filter(|r| r.t_s >= c.t_s && r.t_s <= c.t_s + allowance)
            .any(good);
        if !back {
            v.slow.push(format!(
                "{} at {:.1} s: no ok within {:.0} % in {:.1} s ({passages} passages); then: {}",
                c.what,
                c.t_s,
                tolerance * 100.0,
                allowance,
                reports
                    .iter()
                    .filter(|r| r.t_s >= c.t_s && r.t_s <= c.t_s + allowance)
                    .map(|r| r.est.status.as_str())
                    .collect::<Vec<_>>()
                    .join(",")
            ));
        }
    }
    v
}
