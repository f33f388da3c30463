//! The bad-input matrix: one test per row, each asserting the exact status or error variant.
//!
//! Rows: damaged tables (truncated, bit-flipped, wrong magic / version, wrong bearing);
//! bad signals (NaN, infinity, all zero, clipped, DC offset, very short); sample rates too
//! low for the band; load and speed outside the table; a speed change mid-recording.
//! Malformed recording files are the rows of [`crate::bad_recording_files`].

use estimator_core::estimator::{
    BandSelect, Config, ConfigError, Estimate, Estimator, FaultSelect, InputProblem, Status,
};
use estimator_core::table::{FaultKind, LookupError, Table, TableError};
use estimator_core::testing::{reseal, DualImpulseTrain, Noise};

use crate::fixtures::{nu1007_table, B6205_TBL, KIT_BAND, MFPT_TBL, NU1007_TBL};

const FS: f32 = 20_000.0;

/// Dual impulses (the kit's default NU1007 ring, 2.8 kHz, τ = 0.2 ms) at the outer-race
/// rate for `speed_hz`, interval of an outer spall of `size_m` at `load_n` from the table,
/// plus white noise; `start_s` offsets the time base. The exit impact is the stronger of
/// the two, as in the model (docs/model.md §6) and on real rigs: the entry 0.8 of it.
fn outer_train(seconds: f64, speed_hz: f64, load_n: f64, size_m: f64, start_s: f64) -> Vec<f32> {
    let t = nu1007_table();
    let interval = t
        .interval_s(FaultKind::Outer, load_n, speed_hz, size_m)
        .unwrap();
    let period = 1.0 / t.geometry().frequencies(speed_hz).bpfo_hz;
    let train = DualImpulseTrain {
        entry_amp: 0.8,
        exit_amp: 1.0,
        noise: Noise::Uniform(0.03),
        seed: 7,
        start_s,
        ..DualImpulseTrain::new(f64::from(FS), period, interval)
    };
    train
        .samples()
        .take((seconds * f64::from(FS)) as usize)
        .collect()
}

fn config(speed_hz: f32, load_n: f32) -> Config {
    let mut c = Config::new(FS, speed_hz, load_n);
    c.band = KIT_BAND;
    c.fault = FaultSelect::Outer;
    c
}

fn try_new(cfg: Config) -> Result<Estimator<'static>, ConfigError> {
    Estimator::new(cfg, nu1007_table())
}

fn estimator(cfg: Config) -> Estimator<'static> {
    try_new(cfg).unwrap()
}

/// The outer spall the signal rows measure (m).
const SIZE_M: f64 = 0.8e-3;

/// An estimator at the rows' operating point, 4 Hz and 1000 N.
fn nominal() -> Estimator<'static> {
    estimator(config(4.0, 1000.0))
}

/// [`nominal`] after 1 s of the [`SIZE_M`] spall's train: the good state a row then spoils.
fn measuring_the_spall() -> Estimator<'static> {
    let mut e = nominal();
    e.process(&outer_train(1.0, 4.0, 1000.0, SIZE_M, 0.0));
    e
}

/// `seconds` of the [`SIZE_M`] spall's train at 4 Hz and 1000 N, with every `every`-th
/// sample (from the first) replaced by `value`.
fn spall_train_with(seconds: f64, every: usize, value: f32) -> Vec<f32> {
    let mut x = outer_train(seconds, 4.0, 1000.0, SIZE_M, 0.0);
    for v in x.iter_mut().step_by(every) {
        *v = value;
    }
    x
}

/// The size error allowed on the clean train, a fraction: the 1 % the estimator's unit tests
/// hold such a train to (`estimator::tests`). The train's 3 % uniform noise is seeded; the
/// rows measure within 0.1 %, so 1 % is the noise margin.
const SIZE_TOL: f64 = 0.01;

/// `est` is `Ok` with a size within [`SIZE_TOL`] of `size_m`, inside its bound.
fn assert_sized_at(est: &Estimate, size_m: f64) {
    assert_eq!(est.status, Status::Ok, "{est:?}");
    let size = f64::from(est.size_m.unwrap());
    assert!((size / size_m - 1.0).abs() <= SIZE_TOL, "{est:?}");
    let (lo, hi) = (est.size_low_m.unwrap(), est.size_high_m.unwrap());
    assert!(
        f64::from(lo) <= size_m && size_m <= f64::from(hi),
        "{est:?}"
    );
}

/// `est` is `Ok` with a size within [`SIZE_TOL`] of [`SIZE_M`], inside its bound.
fn assert_sized(est: &Estimate) {
    assert_sized_at(est, SIZE_M);
}

// ---------------------------------------------------------------------------------------
// Tables
// ---------------------------------------------------------------------------------------

#[test]
fn table_truncated() {
    assert_eq!(
        Table::from_bytes(&NU1007_TBL[..NU1007_TBL.len() - 1]).unwrap_err(),
        TableError::Truncated
    );
    assert_eq!(
        Table::from_bytes(&NU1007_TBL[..3]).unwrap_err(),
        TableError::Truncated
    );
    assert_eq!(
        Table::from_bytes(&NU1007_TBL[..8]).unwrap_err(),
        TableError::Truncated
    );
    assert_eq!(Table::from_bytes(&[]).unwrap_err(), TableError::Truncated);
}

#[test]
fn table_bit_flipped() {
    let mut b = NU1007_TBL.to_vec();
    b[NU1007_TBL.len() / 2] ^= 0x04;
    assert!(matches!(
        Table::from_bytes(&b),
        Err(TableError::CrcMismatch { .. })
    ));
}

#[test]
fn table_bad_magic() {
    let mut b = NU1007_TBL.to_vec();
    b[0] = b'X';
    assert_eq!(Table::from_bytes(&b).unwrap_err(), TableError::BadMagic);
}

#[test]
fn table_wrong_version() {
    let mut b = NU1007_TBL.to_vec();
    b[4..6].copy_from_slice(&2u16.to_le_bytes());
    assert_eq!(
        Table::from_bytes(&b).unwrap_err(),
        TableError::UnsupportedVersion { found: 2 }
    );
}

#[test]
fn table_wrong_bearing() {
    let t = nu1007_table();
    let hash = t.definition_hash();
    assert_eq!(t.check_bearing("NU1007", hash), Ok(()));
    assert_eq!(
        t.check_bearing("6205", hash),
        Err(TableError::BearingMismatch)
    );
    assert_eq!(
        t.check_bearing("NU1007", hash ^ 1),
        Err(TableError::BearingMismatch)
    );
    let other = Table::from_bytes(B6205_TBL).unwrap();
    assert_eq!(
        other.check_bearing("NU1007", hash),
        Err(TableError::BearingMismatch)
    );
}

// ---------------------------------------------------------------------------------------
// Signals
// ---------------------------------------------------------------------------------------

#[test]
fn baseline_outer_fault_is_measured() {
    assert_sized(&measuring_the_spall().estimate());
}

#[test]
fn signal_all_nan() {
    let mut e = nominal();
    e.process(&vec![f32::NAN; 20_000]);
    let est = e.estimate();
    assert_eq!(est.status, Status::InputProblem(InputProblem::NonFinite));
    assert_eq!(est.counters.nonfinite_samples, 20_000);
    assert_eq!(est.size_m, None);
}

#[test]
fn signal_infinity() {
    let mut e = nominal();
    e.process(&spall_train_with(0.5, 50, f32::INFINITY)); // 2 %: above the 1 % limit
    assert_eq!(
        e.estimate().status,
        Status::InputProblem(InputProblem::NonFinite)
    );
    let mut e = nominal();
    e.process(&[f32::NEG_INFINITY; 100]);
    assert_eq!(
        e.estimate().status,
        Status::InputProblem(InputProblem::NonFinite)
    );
}

#[test]
fn signal_rare_nan_is_skipped() {
    // Below 1 % of non-finite samples the estimate still works.
    let mut e = nominal();
    e.process(&spall_train_with(1.0, 1000, f32::NAN));
    let est = e.estimate();
    assert_eq!(est.status, Status::Ok, "{est:?}");
    assert_eq!(est.counters.nonfinite_samples, 20);
}

#[test]
fn signal_all_zero() {
    // A dead sensor is an input problem, not a healthy bearing, also with the fault kind
    // decided from the spectrum.
    let mut auto = config(4.0, 1000.0);
    auto.fault = FaultSelect::Auto;
    for (cfg, name) in [(config(4.0, 1000.0), "outer"), (auto, "auto")] {
        let mut e = estimator(cfg);
        e.process(&vec![0.0; 40_000]);
        let est = e.estimate();
        assert_eq!(
            est.status,
            Status::InputProblem(InputProblem::Silent),
            "{name}: {est:?}"
        );
        if name == "outer" {
            assert_eq!(est.counters.pulses, 0);
        }
        assert_eq!(est.size_m, None, "{name}");
    }
    // Under the 0.5 s limit it is still measuring.
    let mut e = nominal();
    e.process(&vec![0.0; 8_000]);
    assert_eq!(e.estimate().status, Status::Measuring);
}

#[test]
fn signal_clipped() {
    let mut cfg = config(4.0, 1000.0);
    cfg.clip_level = Some(1.0);
    let mut e = estimator(cfg);
    // Gain 100 into an ADC with a ±1 range: the noise floor alone saturates it often.
    let x: Vec<f32> = outer_train(1.0, 4.0, 1000.0, SIZE_M, 0.0)
        .into_iter()
        .map(|v| (100.0 * v).clamp(-1.0, 1.0))
        .collect();
    e.process(&x);
    let est = e.estimate();
    assert_eq!(
        est.status,
        Status::InputProblem(InputProblem::Clipping),
        "{est:?}"
    );
    assert!(est.counters.clipped_samples > 200);
}

#[test]
fn signal_dc_offset() {
    // A large DC offset is removed by the band-pass: same size as without it.
    let mut e = nominal();
    let x: Vec<f32> = outer_train(1.2, 4.0, 1000.0, SIZE_M, 0.0)
        .into_iter()
        .map(|v| v + 5.0)
        .collect();
    e.process(&x);
    assert_sized(&e.estimate());
}

#[test]
fn signal_very_short() {
    let mut e = nominal();
    e.process(&outer_train(0.001, 4.0, 1000.0, SIZE_M, 0.0));
    let est = e.estimate();
    assert_eq!(est.status, Status::Measuring);
    assert_eq!(est.counters.samples, 20);
    assert_eq!(est.size_m, None);
    let e = nominal();
    assert_eq!(e.estimate().status, Status::Measuring);
}

// ---------------------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------------------

#[test]
fn sample_rate_too_low_for_the_band() {
    // Automatic band selection needs 0.45·fs above 2 kHz.
    let cfg = Config::new(4000.0, 4.0, 1000.0);
    assert_eq!(try_new(cfg).unwrap_err(), ConfigError::SampleRateTooLow);
    // A fixed band above Nyquist cannot be designed.
    let mut cfg = config(4.0, 1000.0);
    cfg.fs_hz = 6000.0;
    assert!(matches!(try_new(cfg), Err(ConfigError::BadBand(_))));
    // Non-positive or non-finite rates.
    for fs in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let mut cfg = config(4.0, 1000.0);
        cfg.fs_hz = fs;
        assert_eq!(
            try_new(cfg).unwrap_err(),
            ConfigError::BadSampleRate,
            "{fs}"
        );
    }
}

#[test]
fn sample_rate_too_low_for_the_fault_harmonics() {
    // Fixed band inside Nyquist, but far too slow a rate for the envelope spectrum.
    let mut cfg = Config::new(100.0, 4.0, 1000.0);
    cfg.band = BandSelect::Fixed {
        low_hz: 10.0,
        high_hz: 40.0,
    };
    assert_eq!(try_new(cfg).unwrap_err(), ConfigError::SampleRateTooLow);
}

#[test]
fn load_outside_table() {
    let t = nu1007_table();
    let top = t.load_axis_n().last().unwrap() as f32;
    let mut e = measuring_the_spall();
    assert_eq!(e.estimate().status, Status::Ok);
    e.set_load_n(top * 1.5).unwrap();
    let est = e.estimate();
    assert_eq!(est.status, Status::OutsideTable, "{est:?}");
    assert_eq!(est.size_m, None);
    assert_eq!(e.set_load_n(-1.0), Err(ConfigError::BadLoad));
    assert_eq!(e.set_load_n(f32::NAN), Err(ConfigError::BadLoad));
    assert_eq!(e.config().load_n, top * 1.5);
}

#[test]
fn speed_outside_table() {
    let t = nu1007_table();
    let (lo, hi) = (
        t.speed_axis_hz().first().unwrap(),
        t.speed_axis_hz().last().unwrap(),
    );
    for speed in [lo * 0.5, hi * 1.5] {
        let mut e = estimator(config(speed as f32, 1000.0));
        // The true interval is not in the table either, so use the nearest speed's.
        let inside = speed.clamp(lo, hi);
        let x = outer_train(2.0, inside, 1000.0, SIZE_M, 0.0);
        e.process(&x);
        let est = e.estimate();
        // Said as soon as the kind is known, naming the axis and the value, whatever the
        // pulses show: not after 8 intervals, and not as `unpaired` where the captures cannot
        // pair at the wrong speed.
        assert_eq!(est.status, Status::OutsideTable, "{speed} Hz: {est:?}");
        assert!(
            matches!(est.lookup_error, Some(LookupError::SpeedOutOfRange { speed_hz, .. }) if speed_hz == speed),
            "{speed} Hz: {est:?}"
        );
        assert_eq!(est.size_m, None);
    }
    let mut e = nominal();
    for bad in [0.0, -4.0, f32::NAN, f32::INFINITY] {
        assert_eq!(e.set_speed_hz(bad), Err(ConfigError::BadSpeed));
    }
    assert_eq!(e.config().shaft_hz, 4.0);
}

#[test]
fn speed_changes_mid_recording() {
    // 1 s at 4 Hz, then the shaft speeds up to 6 Hz and the caller says so.
    let size = SIZE_M;
    let mut e = nominal();
    e.process(&outer_train(1.0, 4.0, 1000.0, size, 0.0));
    let before = e.estimate();
    assert_eq!(before.status, Status::Ok, "{before:?}");
    e.set_speed_hz(6.0).unwrap();
    e.process(&outer_train(1.0, 6.0, 1000.0, size, 1.0));
    let after = e.estimate();
    // The history is kept speed-normalised, so the estimate stays right (within 1 %, inside
    // its bound) with status Ok, rather than merely saying that it is unsure.
    assert_sized_at(&after, size);
    // The median interval is reported at the new speed, to the same 1 % (0.08 % measured):
    // the 4 Hz one (1.5 times longer) would be 50 % off.
    let t6 = nu1007_table()
        .interval_s(FaultKind::Outer, 1000.0, 6.0, size)
        .unwrap();
    let t = f64::from(after.interval_s.unwrap());
    assert!((t / t6 - 1.0).abs() <= SIZE_TOL, "{t} vs {t6}");
}

#[test]
fn speed_change_not_told_is_wrong_size_not_a_crash() {
    // The shaft speeds up but the estimator is not told: no panic, a finite estimate.
    let mut e = measuring_the_spall();
    e.process(&outer_train(1.0, 8.0, 1000.0, SIZE_M, 1.0));
    let est = e.estimate();
    for v in [est.size_m, est.interval_s, est.size_low_m, est.size_high_m]
        .into_iter()
        .flatten()
    {
        assert!(v.is_finite(), "{est:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Bugs found by fuzzing, fixed; each test reproduces the input that found it.
// ---------------------------------------------------------------------------------------

/// Regression (fuzz target `estimator`): `set_speed_hz` bounds speeds to the table format's
/// domain (1 mHz to 10 kHz), since at a subnormal speed the median interval `g / f_shaft`
/// overflows to `Some(inf)`; a speed outside it leaves the estimate untouched.
#[test]
fn regression_subnormal_shaft_speed_is_rejected() {
    let mut e = measuring_the_spall();
    let before = e.estimate();
    assert_eq!(e.set_speed_hz(3.57e-43), Err(ConfigError::BadSpeed));
    assert_eq!(e.set_speed_hz(2e4), Err(ConfigError::BadSpeed));
    let after = e.estimate();
    assert_eq!(format!("{before:?}"), format!("{after:?}"));
    for v in [after.interval_s, after.interval_spread_s]
        .into_iter()
        .flatten()
    {
        assert!(v.is_finite(), "{after:?}");
    }
}

/// Regression (fuzz target `table_from_bytes`): the reader bounds the speed nodes and the
/// resolution to physical ranges. With any finite positive ones, `e = q · resolution` and
/// `T = e / v(n)` overflow: a resolution of 8.2e301 m with a speed node of 1.24e-23 Hz makes
/// `interval_s` return `Ok(inf)`.
#[test]
fn regression_table_with_absurd_resolution_or_speed_is_rejected() {
    let mut b = MFPT_TBL.to_vec();
    let t = Table::from_bytes(MFPT_TBL).unwrap();
    let first = t.speed_axis_hz().first().unwrap().to_le_bytes();
    let at = b.windows(8).position(|w| w == first).unwrap();
    b[at..at + 8].copy_from_slice(&1.24e-23f64.to_le_bytes());
    let res = t.resolution_m().to_le_bytes();
    let at = b.windows(8).position(|w| w == res).unwrap();
    b[at..at + 8].copy_from_slice(&8.2e301f64.to_le_bytes());
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b).unwrap_err(),
        TableError::BadResolution
    );
    // The speed node alone is rejected too.
    let mut b = MFPT_TBL.to_vec();
    let at = b.windows(8).position(|w| w == first).unwrap();
    b[at..at + 8].copy_from_slice(&1.24e-23f64.to_le_bytes());
    reseal(&mut b);
    assert!(matches!(
        Table::from_bytes(&b).unwrap_err(),
        TableError::BadAxisValue { .. }
    ));
}

/// Regression (fuzzing): with a capture shorter than the envelope decimation allows for, a
/// template length of `pre − d − 1` underflows (a panic with debug assertions, a wrapped
/// length in release). A tiny capture with a narrow band and a large decimation builds, runs
/// and reports without a size.
#[test]
fn regression_small_capture_with_large_decimation_does_not_underflow() {
    let mut cfg = config(4.0, 1000.0);
    cfg.band = BandSelect::Fixed {
        low_hz: 2000.0,
        high_hz: 2100.0,
    };
    cfg.max_decimation = 100;
    cfg.min_pulses = 4; // at most `HIST`
    let mut e: Estimator<'_, 64, 4, 16> = Estimator::new(cfg, nu1007_table()).unwrap();
    assert!(e.envelope_decimation() > 32, "{}", e.envelope_decimation());
    e.process(&outer_train(1.0, 4.0, 1000.0, SIZE_M, 0.0));
    let est = e.estimate();
    assert_eq!(est.size_m, None, "{est:?}");
    let mut avg = [0.0f32; 16];
    assert!(e.template(&mut avg).len() <= 16);
}
