//! The model-recording accuracy suite: every shipped table's own model, simulated at the
//! sampling rate of the data set the table was made for, streamed through the estimator as a
//! user would (automatic band and fault kind, the true load and speed), each estimate
//! compared with the size simulated.
//!
//! A [`Bench`] is one table with its data-set rate, speed, loads and sizes; [`Bench::cases`]
//! crosses kinds × sizes × loads, [`record()`] simulates a case once without noise, and
//! [`run`] adds white noise at an SNR (over the whole record, as `table-gen simulate
//! --noise-snr-db` does) from a seed and streams the result through
//! `Estimator<'_, 1024>` (the harness's instance). [`Outcome`] holds each estimate with its
//! truth: the `ok` size's error, the kind, and whether the case is well resolved (interval
//! ≥ 20 samples and ≥ 3 periods of the seat mode).

use std::path::PathBuf;

use estimator_core::estimator::{Config, Estimate, Estimator, Status};
use estimator_core::table::{FaultKind, Table};
use table_gen::bearing::Bearing;
use table_gen::record::{self, SimulateSpec};

/// One table and the operating points its suite runs at.
#[derive(Debug, Clone)]
pub struct Bench {
    /// Table name (its definition's `name`).
    pub name: String,
    /// The bearing definition the recordings are simulated from.
    pub definition: PathBuf,
    /// The table the estimator reads.
    pub table: PathBuf,
    /// Sampling rate of the data set the table is for, Hz.
    pub fs_hz: f64,
    /// Shaft speed, Hz.
    pub speed_hz: f64,
    /// The two loads, N.
    pub loads_n: [f64; 2],
    /// Sizes across the table's size axis, mm.
    pub sizes_mm: Vec<f64>,
    /// The seat mode the table's rig rings at, Hz (the ringing period of the criterion).
    pub seat_mode_hz: f64,
}

/// A shipped table, `tables/<name>.toml` and `.tbl`.
fn shipped(
    name: &str,
    fs_hz: f64,
    speed_hz: f64,
    loads_n: [f64; 2],
    sizes_mm: &[f64],
    seat_mode_hz: f64,
) -> Bench {
    let tables = root().join("tables");
    Bench {
        name: name.to_string(),
        definition: tables.join(format!("{name}.toml")),
        table: tables.join(format!("{name}.tbl")),
        fs_hz,
        speed_hz,
        loads_n,
        sizes_mm: sizes_mm.to_vec(),
        seat_mode_hz,
    }
}

/// The five shipped tables at their data sets' rates.
pub fn benches() -> Vec<Bench> {
    vec![
        shipped(
            "NU1007",
            20_000.0,
            4.0,
            [500.0, 1500.0],
            &[0.3, 0.62, 1.0, 1.4],
            2800.0,
        ),
        shipped(
            "HIT-SM",
            51_200.0,
            15.0,
            [60.0, 200.0],
            &[0.5, 1.36, 3.0, 6.0],
            18_000.0,
        ),
        shipped(
            "6205",
            48_000.0,
            25.0,
            [200.0, 1000.0],
            &[0.5, 1.0, 2.0, 3.0],
            2900.0,
        ),
        shipped(
            "6203",
            64_000.0,
            25.0,
            [200.0, 1000.0],
            &[0.5, 1.0, 2.0, 3.0],
            2900.0,
        ),
        shipped(
            "MFPT",
            48_828.0,
            25.0,
            [200.0, 800.0],
            &[0.5, 1.0, 2.0, 3.0],
            3500.0,
        ),
    ]
}

impl Bench {
    /// The suite for any table and its definition (one `table-gen new` wrote, say) at
    /// sampling rate `fs_hz` and shaft speed `speed_hz` (the speed axis' geometric middle
    /// where `None`): the loads at a quarter and three quarters of the load axis (on a log
    /// scale, to 1 N), four sizes at 15, 35, 60 and 90 % of the size axis (to 0.01 mm), the seat mode from the
    /// definition's rig, `sqrt(k/m)/2π`. The table must be the definition's.
    pub fn for_definition(
        definition: &std::path::Path,
        table: &std::path::Path,
        fs_hz: f64,
        speed_hz: Option<f64>,
    ) -> Result<Bench, String> {
        let b = Bearing::load(definition).map_err(|e| format!("{}: {e}", definition.display()))?;
        let bytes = std::fs::read(table).map_err(|e| format!("{}: {e}", table.display()))?;
        let t = Table::from_bytes(&bytes).map_err(|e| format!("{}: {e}", table.display()))?;
        t.check_bearing(&b.name, b.definition_hash()).map_err(|e| {
            format!(
                "{} is not {}'s table: {e}",
                table.display(),
                definition.display()
            )
        })?;
        let ends =
            |a: estimator_core::table::Axis<'_>| a.first().zip(a.last()).ok_or("an empty axis");
        let (q0, q1) = ends(t.load_axis_n())?;
        let (f0, f1) = ends(t.speed_axis_hz())?;
        let (s0, s1) = ends(t.size_axis_m())?;
        let log_at = |a: f64, b: f64, x: f64| a * (b / a).powf(x);
        let rig = &b.rig;
        Ok(Bench {
            name: b.name.clone(),
            definition: definition.to_path_buf(),
            table: table.to_path_buf(),
            fs_hz,
            speed_hz: speed_hz.unwrap_or_else(|| log_at(f0, f1, 0.5)),
            loads_n: [log_at(q0, q1, 0.25).round(), log_at(q0, q1, 0.75).round()],
            sizes_mm: [0.15, 0.35, 0.6, 0.9]
                .iter()
                .map(|x| ((s0 + x * (s1 - s0)) * 1e5).round() / 100.0)
                .collect(),
            seat_mode_hz: (rig.seat_stiffness_n_per_m / rig.seat_mass_kg).sqrt()
                / std::f64::consts::TAU,
        })
    }
}

/// One recording of a bench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// Fault kind simulated.
    pub kind: FaultKind,
    /// Fault size, mm.
    pub size_mm: f64,
    /// Radial load, N.
    pub load_n: f64,
    /// Shaft speed, Hz.
    pub speed_hz: f64,
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// Record length, s.
    pub duration_s: f64,
}

impl Bench {
    /// The table's bytes.
    pub fn table_bytes(&self) -> Vec<u8> {
        std::fs::read(&self.table).unwrap()
    }

    /// Kinds × sizes × loads, `duration_s` long.
    pub fn cases(&self, duration_s: f64) -> Vec<Case> {
        let mut v = Vec::new();
        for kind in [FaultKind::Outer, FaultKind::Inner] {
            for &size_mm in &self.sizes_mm {
                for &load_n in &self.loads_n {
                    v.push(Case {
                        kind,
                        size_mm,
                        load_n,
                        speed_hz: self.speed_hz,
                        fs_hz: self.fs_hz,
                        duration_s,
                    });
                }
            }
        }
        v
    }
}

/// The workspace root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The noiseless seat acceleration of `case` on the bearing `toml`.
pub fn record(toml: &std::path::Path, case: &Case) -> Vec<f64> {
    let b = Bearing::load(toml).unwrap();
    let spec = SimulateSpec {
        fault: Some(case.kind),
        size_m: case.size_mm * 1e-3,
        load_n: Some(case.load_n),
        speed_hz: case.speed_hz,
        duration_s: Some(case.duration_s),
        fs_hz: case.fs_hz,
        noise_snr_db: None,
        ..SimulateSpec::default()
    };
    record::simulate(b, &spec, true).unwrap().signal.unwrap()
}

/// `x` with white noise `snr_db` below its power (none for `None`), from `seed`.
pub fn noisy(x: &[f64], snr_db: Option<f64>, seed: u64) -> Vec<f32> {
    let mut y = x.to_vec();
    if let Some(snr) = snr_db {
        table_gen::signal::add_noise(&mut y, snr, seed);
    }
    y.iter().map(|&v| v as f32).collect()
}

/// The estimate after streaming `x` through the harness's estimator in 512-sample blocks.
pub fn run(table: Table<'_>, case: &Case, x: &[f32]) -> Estimate {
    run_with(table, case, x, |_| {})
}

/// [`run`] with the configuration adjusted by `adjust` first.
pub fn run_with(
    table: Table<'_>,
    case: &Case,
    x: &[f32],
    adjust: impl FnOnce(&mut Config),
) -> Estimate {
    run_entry(table, case, x, adjust).0
}

/// [`run_with`], and what the impact-aligned template says about the entry.
pub fn run_entry(
    table: Table<'_>,
    case: &Case,
    x: &[f32],
    adjust: impl FnOnce(&mut Config),
) -> (Estimate, estimator_core::template::Entry) {
    run_entry_in(table, case, x, adjust, false)
}

/// [`run_entry`]; with `timing_apart`, by an estimator with a raw ring for a timing band
/// apart from the demodulation band ([`Config::timing_band`]'s default, `Auto`: the band
/// band the captures' evidence asks for where the demodulation band is `band_limited`,
/// dropped where its average is noise).
pub fn run_entry_in(
    table: Table<'_>,
    case: &Case,
    x: &[f32],
    adjust: impl FnOnce(&mut Config),
    timing_apart: bool,
) -> (Estimate, estimator_core::template::Entry) {
    let mut cfg = Config::new(case.fs_hz as f32, case.speed_hz as f32, case.load_n as f32);
    adjust(&mut cfg);
    if timing_apart {
        stream_through::<1024>(cfg, table, x)
    } else {
        stream_through::<0>(cfg, table, x)
    }
}

/// `x` in 512-sample blocks through the harness's estimator with a raw ring of `TIMING`.
fn stream_through<const TIMING: usize>(
    cfg: Config,
    table: Table<'_>,
    x: &[f32],
) -> (Estimate, estimator_core::template::Entry) {
    let mut est: Estimator<'_, 1024, 64, 256, TIMING> = Estimator::new(cfg, table).unwrap();
    for block in x.chunks(512) {
        est.process(block);
    }
    (est.estimate(), est.entry())
}

/// One estimate against its truth.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// The case.
    pub case: Case,
    /// Noise level, dB (`None`: none).
    pub snr_db: Option<f64>,
    /// The table's interval at the truth, s.
    pub true_interval_s: Option<f64>,
    /// The estimate.
    pub est: Estimate,
    /// The seat mode's period, s.
    pub ring_period_s: f64,
    /// The template's entry.
    pub entry: estimator_core::template::Entry,
}

impl Outcome {
    /// Relative size error of an `ok` estimate.
    pub fn ok_error(&self) -> Option<f64> {
        if self.est.status != Status::Ok {
            return None;
        }
        let s = f64::from(self.est.size_m?) * 1e3;
        Some(s / self.case.size_mm - 1.0)
    }

    /// An `ok` estimate whose bounds exclude the true size: a confident wrong answer.
    pub fn bounds_miss(&self) -> bool {
        let (Some(lo), Some(hi)) = (self.est.size_low_m, self.est.size_high_m) else {
            return self.est.status == Status::Ok;
        };
        let truth = self.case.size_mm * 1e-3;
        self.est.status == Status::Ok && !(f64::from(lo) <= truth && truth <= f64::from(hi))
    }

    /// Whether the case is well resolved: interval ≥ 20 samples and ≥ 3 ringing periods.
    pub fn resolved(&self) -> bool {
        self.true_interval_s
            .is_some_and(|t| t * self.case.fs_hz >= 20.0 && t >= 3.0 * self.ring_period_s)
    }

    /// The kind reported is wrong.
    pub fn wrong_kind(&self) -> bool {
        self.est.kind.is_some_and(|k| k != self.case.kind)
    }
}

/// Run every case of `bench` at every SNR, seeds from `seed0`.
pub fn run_bench(bench: &Bench, duration_s: f64, snrs: &[Option<f64>], seed0: u64) -> Vec<Outcome> {
    run_bench_in(bench, duration_s, snrs, seed0, false)
}

/// [`run_bench`]; `timing_apart` as in [`run_entry_in`].
pub fn run_bench_in(
    bench: &Bench,
    duration_s: f64,
    snrs: &[Option<f64>],
    seed0: u64,
    timing_apart: bool,
) -> Vec<Outcome> {
    let bytes = bench.table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let cases = bench.cases(duration_s);
    let toml = &bench.definition;
    let records: Vec<Vec<f64>> = {
        use rayon::prelude::*;
        cases.par_iter().map(|c| record(toml, c)).collect()
    };
    let mut out = Vec::new();
    for (i, (c, x)) in cases.iter().zip(&records).enumerate() {
        let t = table
            .interval_s(c.kind, c.load_n, c.speed_hz, c.size_mm * 1e-3)
            .ok();
        for (j, &snr) in snrs.iter().enumerate() {
            let xs = noisy(x, snr, seed0 + (i * snrs.len() + j) as u64);
            let (est, entry) = run_entry_in(table, c, &xs, |_| {}, timing_apart);
            out.push(Outcome {
                case: *c,
                snr_db: snr,
                true_interval_s: t,
                est,
                ring_period_s: 1.0 / bench.seat_mode_hz,
                entry,
            });
        }
    }
    out
}
