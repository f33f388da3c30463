//! The estimator on unusable or inconsistent input: each case gives its own status or error.

use estimator_core::biquad::DesignError;
use estimator_core::estimator::{
    BandSelect, Config, ConfigError, Estimate, Estimator, FaultSelect, InputProblem, Status,
    DEFAULT_SILENT_S,
};
use estimator_core::table::{FaultKind, LookupError, Table, TableError};
use estimator_core::testing::Lcg;
use table_gen::model::{Excitation, FaultSpec, Integrator, Model, Scenario};
use table_gen::signal;

use crate::fixtures::{nu1007, nu1007_table, B6205_TBL, KIT_BAND};

const FS: f32 = 20_000.0;

/// 3.5 s of seat acceleration, outer fault 0.62 mm, 1100 N, 3 Hz, at `FS`.
fn recording() -> Vec<f32> {
    let model = Model::new(&nu1007());
    let sc = Scenario {
        fault: Some(FaultSpec {
            kind: FaultKind::Outer,
            size_m: 0.62e-3,
            excitation: Excitation::Paper,
        }),
        load_n: 1100.0,
        speed_hz: 3.0,
        impact: false,
        dt_s: 1e-5,
        integrator: Integrator::default(),
    };
    let (lead, _, _) = model.window(&sc);
    let tr = model.simulate(&sc, lead, 3.5, true).unwrap().trace.unwrap();
    signal::resample(&tr.seat_accel_y_m_s2, tr.dt_s, f64::from(FS))
        .into_iter()
        .map(|v| v as f32)
        .collect()
}

fn config(speed_hz: f32, load_n: f32) -> Config {
    let mut c = Config::new(FS, speed_hz, load_n);
    c.fault = FaultSelect::Outer;
    c
}

fn run(table: Table<'_>, cfg: Config, x: &[f32]) -> Estimate {
    let mut est: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    est.process(x);
    let e = est.estimate();
    eprintln!("{e:?}");
    e
}

fn new_est(cfg: Config, table: Table<'_>) -> Result<Estimator<'_>, ConfigError> {
    Estimator::new(cfg, table)
}

fn finite(e: &Estimate) -> bool {
    let ok = |v: Option<f32>| v.is_none_or(f32::is_finite);
    ok(e.interval_s)
        && ok(e.interval_spread_s)
        && ok(e.size_m)
        && ok(e.size_low_m)
        && ok(e.size_high_m)
        && ok(e.evidence.outer_snr_db)
        && ok(e.evidence.inner_snr_db)
}

#[test]
fn bad_input_statuses() {
    let table = nu1007_table();
    let x = recording();
    let clean = run(table, config(3.0, 1100.0), &x);
    assert_eq!(clean.status, Status::Ok);

    // A few NaN / ±inf samples (0.2 %) are counted and skipped; the result stays finite and
    // close to the clean one.
    let mut y = x.clone();
    let mut injected = 0u64;
    for (i, v) in y.iter_mut().enumerate().skip(7).step_by(500) {
        *v = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][i % 3];
        injected += 1;
    }
    let e = run(table, config(3.0, 1100.0), &y);
    assert_eq!(e.counters.nonfinite_samples, injected);
    assert_eq!(e.counters.samples, x.len() as u64);
    assert_eq!(e.status, Status::Ok);
    assert!(finite(&e));
    let rel = e.size_m.unwrap() / clean.size_m.unwrap() - 1.0;
    assert!(rel.abs() < 0.01, "{rel}");

    // Many (5 %): flagged as an input problem, state still finite.
    for v in y.iter_mut().skip(3).step_by(20) {
        *v = f32::NAN;
    }
    let e = run(table, config(3.0, 1100.0), &y);
    assert_eq!(e.status, Status::InputProblem(InputProblem::NonFinite));
    assert!(finite(&e));

    // A silent (all-zero) stream: the band search never completes, nothing is measured, and
    // the flat-sample counter shows why (every sample after the first equals its predecessor).
    // With the silence check off it would only say Measuring.
    let zeros = vec![0.0f32; x.len()];
    let mut cfg = config(3.0, 1100.0);
    cfg.silent_s = None;
    let e = run(table, cfg, &zeros);
    assert!(finite(&e));
    assert_eq!(e.status, Status::Measuring);
    assert_eq!(e.band_hz, None);
    assert_eq!(e.counters.pulses, 0);
    assert_eq!(e.counters.flat_samples, x.len() as u64 - 1);
    assert_eq!(clean.counters.flat_samples, 0);
    // With the silence check on (the default, 0.5 s), the same stream says why: `Silent` once
    // more than 0.5 s is flat, not before.
    let mut cfg = config(3.0, 1100.0);
    cfg.silent_s = Some(DEFAULT_SILENT_S);
    let e = run(table, cfg, &zeros);
    assert_eq!(e.status, Status::InputProblem(InputProblem::Silent));
    assert!(finite(&e));
    assert_eq!(e.size_m, None);
    let short = (0.4 * FS) as usize;
    let e = run(table, cfg, &zeros[..short]);
    assert_eq!(e.status, Status::Measuring);
    // A constant non-zero level (stuck ADC) is silent too; the clean recording never is.
    let e = run(table, cfg, &vec![0.37f32; x.len()]);
    assert_eq!(e.status, Status::InputProblem(InputProblem::Silent));
    let e = run(table, cfg, &x);
    assert_eq!(e.status, Status::Ok);
    assert_eq!(e.size_m, clean.size_m);
    // A recording whose sensor drops out for its last second: silent; when it comes back,
    // measuring resumes.
    let mut dropout = x.clone();
    let n = dropout.len();
    dropout[n - FS as usize..].fill(0.0);
    let mut est: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    est.process(&dropout);
    assert_eq!(
        est.estimate().status,
        Status::InputProblem(InputProblem::Silent)
    );
    est.process(&x[..(0.2 * FS) as usize]);
    assert_ne!(
        est.estimate().status,
        Status::InputProblem(InputProblem::Silent)
    );
    assert_eq!(est.estimate().counters.flat_run, 0);

    // Intervals that scatter more than `max_interval_cv` of their median give no size.
    let cv = clean.interval_spread_s.unwrap() / clean.interval_s.unwrap();
    assert!(cv > 0.0 && cv < 0.05, "{cv}");
    let mut cfg = config(3.0, 1100.0);
    cfg.max_interval_cv = 0.5 * cv;
    let e = run(table, cfg, &x);
    assert_eq!(e.status, Status::Inconsistent);
    assert_eq!(e.size_m, None);
    assert_eq!(e.interval_s, clean.interval_s);
    assert!(e.pulses_used >= 8);
    cfg.max_interval_cv = 0.0;
    assert_eq!(
        new_est(cfg, table).err(),
        Some(ConfigError::BadParameter("max_interval_cv"))
    );

    // A clipped stream: the recording amplified so that 5 % of it sits at the rails.
    let peak = x.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let rail = 0.05 * peak;
    let clipped: Vec<f32> = x.iter().map(|v| v.clamp(-rail, rail)).collect();
    let mut cfg = config(3.0, 1100.0);
    cfg.clip_level = Some(rail);
    let e = run(table, cfg, &clipped);
    assert_eq!(e.status, Status::InputProblem(InputProblem::Clipping));
    assert!(e.counters.clipped_samples > x.len() as u64 / 100);

    // Load above and speed below the table: the lookup error says which.
    let e = run(table, config(3.0, 5000.0), &x);
    assert_eq!(e.status, Status::OutsideTable);
    assert_eq!(e.size_m, None);
    assert!(
        matches!(e.lookup_error, Some(LookupError::LoadOutOfRange { .. })),
        "{:?}",
        e.lookup_error
    );
    let e = run(table, config(0.5, 1100.0), &x);
    assert_eq!(e.status, Status::OutsideTable);
    assert!(
        matches!(e.lookup_error, Some(LookupError::SpeedOutOfRange { .. })),
        "{:?}",
        e.lookup_error
    );
    // Negative load and zero speed are configuration errors.
    assert_eq!(
        new_est(config(3.0, -1.0), table).err(),
        Some(ConfigError::BadLoad)
    );
    assert_eq!(
        new_est(config(0.0, 1100.0), table).err(),
        Some(ConfigError::BadSpeed)
    );
}

#[test]
fn configuration_errors() {
    let table = nu1007_table();
    // 4 kHz cannot hold the automatic band search (1 kHz … 0.45·fs).
    let cfg = Config::new(4000.0, 3.0, 1100.0);
    assert_eq!(
        new_est(cfg, table).err(),
        Some(ConfigError::SampleRateTooLow)
    );
    // A fixed 1.5–5 kHz band at 8 kHz: above Nyquist.
    let mut cfg = Config::new(8000.0, 3.0, 1100.0);
    cfg.band = BandSelect::Fixed {
        low_hz: 1500.0,
        high_hz: 5000.0,
    };
    assert_eq!(
        new_est(cfg, table).err(),
        Some(ConfigError::BadBand(DesignError::AboveNyquist))
    );
    // A non-finite sample rate.
    assert_eq!(
        new_est(Config::new(f32::NAN, 3.0, 1100.0), table).err(),
        Some(ConfigError::BadSampleRate)
    );
    // A table for another bearing (6205) with NU1007 assumptions.
    let t6205 = Table::from_bytes(B6205_TBL).unwrap();
    let hash = nu1007().definition_hash();
    assert_eq!(table.check_bearing("NU1007", hash), Ok(()));
    assert_eq!(
        t6205.check_bearing("NU1007", hash),
        Err(TableError::BearingMismatch)
    );
    let cfg = config(3.0, 1100.0);
    assert!(Estimator::<'_, 256, 64>::for_bearing(cfg, table, "NU1007", hash).is_ok());
    assert_eq!(
        Estimator::<'_, 256, 64>::for_bearing(cfg, t6205, "NU1007", hash).err(),
        Some(ConfigError::WrongBearing)
    );
    assert_eq!(
        Estimator::<'_, 256, 64>::for_bearing(cfg, table, "NU1007", hash ^ 1).err(),
        Some(ConfigError::WrongBearing)
    );
}

#[test]
fn single_impulses_are_unpaired() {
    // A fault-rate train of single ringing bursts (no second impulse): pulses are captured,
    // none pairs, and the estimate ends as `Unpaired` instead of measuring forever.
    let table = nu1007_table();
    let speed = 3.0f32;
    let bpfo = table.geometry().frequencies(f64::from(speed)).bpfo_hz as f32;
    let mut cfg = config(speed, 1100.0);
    cfg.band = KIT_BAND;
    let mut lcg = Lcg(3);
    let period = FS / bpfo;
    let x: Vec<f32> = (0..(6.0 * FS) as usize)
        .map(|n| {
            let noise = 0.01 * lcg.uniform() as f32;
            let t = (n as f32 % period) / FS;
            noise + (2.0 * std::f32::consts::PI * 3000.0 * t).sin() * (-t / 0.3e-3).exp()
        })
        .collect();
    let e = run(table, cfg, &x);
    assert!(e.counters.pulses >= 32, "{e:?}");
    assert_eq!(e.status, Status::Unpaired, "{e:?}");
    assert_eq!(e.size_m, None);
}
