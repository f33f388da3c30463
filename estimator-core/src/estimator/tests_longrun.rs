//! Long-run tests of the estimator: streams whose conditions change while it runs (a knock,
//! a gain drop, tachometer jitter, a load step, clipping after a long clean run, NaN), each
//! named after the failure it guards against. Signals from [`crate::testing`], the table
//! of [`super::tests`].
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

extern crate std;
use super::tests::{geometry, table_bytes, FS, TIMING_BAND};
use super::*;
use crate::testing::{ring, DualImpulseTrain, Lcg, Noise, RING_HZ};
use std::vec::Vec;

const SPEED: f32 = 4.0;
const LOAD: f32 = 1000.0;
const SIZE_M: f64 = 0.8e-3;

fn bpfo() -> f64 {
    geometry().frequencies(f64::from(SPEED)).bpfo_hz
}

/// `seconds` of an outer-race dual-impulse train from `start_s` on (the same train's later
/// stretch), interval `interval_s`, pulses scaled by `pulse_gain`, Gaussian noise `noise`,
/// everything scaled by `gain`.
fn piece(
    start_s: f64,
    seconds: f64,
    interval_s: f64,
    pulse_gain: f64,
    noise: f64,
    gain: f32,
) -> Vec<f32> {
    let train = DualImpulseTrain {
        entry_amp: 0.8 * pulse_gain,
        exit_amp: pulse_gain,
        noise: Noise::Gauss(noise),
        seed: 42 + (start_s * 1000.0) as u32,
        start_s,
        ..DualImpulseTrain::new(f64::from(FS), 1.0 / bpfo(), interval_s)
    };
    train
        .samples()
        .take((seconds * f64::from(FS)) as usize)
        .map(|x| gain * x)
        .collect()
}

fn interval(table: &Table<'_>, load_n: f32) -> f64 {
    table
        .interval_s(
            FaultKind::Outer,
            f64::from(load_n),
            f64::from(SPEED),
            SIZE_M,
        )
        .unwrap()
}

/// Outer fault, a fixed band (no learning), NU1007-like synthetic table.
fn config() -> Config {
    let mut cfg = Config::new(FS, SPEED, LOAD);
    cfg.fault = FaultSelect::Outer;
    cfg.band = TIMING_BAND;
    cfg
}

fn assert_ok_near(e: &Estimate, size_m: f64, what: &str) {
    assert_eq!(e.status, Status::Ok, "{what}: {e:?}");
    let s = f64::from(e.size_m.unwrap());
    assert!(
        (s - size_m).abs() < 0.03 * size_m,
        "{what}: {s} vs {size_m}"
    );
}

/// A knock on the machine (200× the usual peak for 1 ms) inflates the running mean of the
/// impacts behind the trigger floor to ~25× the fault's impacts: without a horizon the
/// floor stays above every later pulse and the old history is reported for ever.
#[test]
fn a_knock_does_not_lock_detection_out() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let t = interval(&table, LOAD);
    let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
    est.process(&piece(0.0, 3.0, t, 1.0, 0.03, 1.0));
    assert_ok_near(&est.estimate(), SIZE_M, "before");
    let mut knocked = piece(3.0, 6.0, t, 1.0, 0.03, 1.0);
    // Three quarters of a period after a fault pulse: the trigger is out of its
    // refractory period (half a period).
    let period = 1.0 / bpfo();
    let t0 = (libm::ceil(3.0 / period) + 0.75) * period + crate::testing::PHASE_S - 3.0;
    for (i, x) in knocked.iter_mut().enumerate().take(FS as usize) {
        let ts = i as f64 / f64::from(FS);
        if ts - t0 < 1e-3 {
            *x += (200.0 * ring(ts, t0, RING_HZ, 0.2e-3)) as f32;
        }
    }
    let (first, rest) = knocked.split_at(FS as usize);
    est.process(first);
    let pulses = est.estimate().counters.pulses;
    est.process(rest);
    let e = est.estimate();
    // 5 s after the knock: nearly every fault period is captured again.
    let captured = e.counters.pulses - pulses;
    let periods = (5.0 * bpfo()) as u32;
    assert!(
        captured >= periods * 3 / 4,
        "{captured} of {periods}: {e:?}"
    );
    assert_ok_near(&e, SIZE_M, "after");
    assert!(e.evidence_age_s.unwrap() < 2.0 / bpfo() as f32, "{e:?}");
}

/// A sensor whose pulses fade under the noise (the mount loosens) must not keep reporting
/// the last size as `ok`; one whose whole gain drops ×0.05 is measured again.
#[test]
fn a_gain_drop_gives_stale_not_ok() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let t = interval(&table, LOAD);
    let bound_s = config().max_evidence_age_periods / bpfo() as f32;
    let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
    est.process(&piece(0.0, 3.0, t, 1.0, 0.03, 1.0));
    let before = est.estimate();
    assert_ok_near(&before, SIZE_M, "before");
    // The pulses ×0.05 (under the noise), for twice the freshness bound.
    let faded = piece(3.0, 2.0 * f64::from(bound_s), t, 0.05, 0.03, 1.0);
    est.process(&faded);
    let e = est.estimate();
    assert_eq!(e.status, Status::Stale, "{e:?}");
    assert!(e.evidence_age_s.unwrap() >= bound_s, "{e:?}");
    // The last size is kept, as information.
    assert_eq!(e.size_m, before.size_m);
    // The pulses come back: `ok` again.
    est.process(&piece(
        3.0 + 2.0 * f64::from(bound_s),
        2.0,
        t,
        1.0,
        0.03,
        1.0,
    ));
    assert_ok_near(&est.estimate(), SIZE_M, "pulses back");

    // The whole signal ×0.05 (amplifier range): detection comes back by itself.
    let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
    est.process(&piece(0.0, 3.0, t, 1.0, 0.03, 1.0));
    est.process(&piece(3.0, 3.0, t, 1.0, 0.03, 0.05));
    let pulses = est.estimate().counters.pulses;
    est.process(&piece(6.0, 2.0, t, 1.0, 0.03, 0.05));
    let e = est.estimate();
    let captured = e.counters.pulses - pulses;
    assert!(captured as f64 >= 1.5 * bpfo(), "{captured}: {e:?}");
    assert_ok_near(&e, SIZE_M, "gain ×0.05");
    assert!(e.evidence_age_s.unwrap() < bound_s, "{e:?}");
}

/// A tachometer updates the speed every 0.25 s with ±0.5 % jitter: each update that moves
/// the capture's shape by a sample used to reset the template (and the entry), so the
/// estimator seldom gathered `min_pulses` captures.
#[test]
fn tacho_jitter_does_not_restart_the_template() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let t = interval(&table, LOAD);
    let x = piece(0.0, 12.0, t, 1.0, 0.03, 1.0);
    let quarter = FS as usize / 4;
    // Seconds of stream until the first `ok`, and the estimator at the end.
    let run = |jitter: bool| {
        let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
        let mut rng = Lcg(11);
        let mut first_ok = None;
        let mut found = false;
        for (k, block) in x.chunks(quarter).enumerate() {
            est.process(block);
            if jitter {
                let j = 0.01 * rng.uniform() as f32; // ±0.5 %
                est.set_speed_hz(SPEED * (1.0 + j)).unwrap();
                if found {
                    assert!(
                        matches!(est.entry(), Entry::Found { .. }),
                        "the speed update {} restarted the template",
                        SPEED * (1.0 + j)
                    );
                }
            }
            found |= matches!(est.entry(), Entry::Found { .. });
            if first_ok.is_none() && est.estimate().status == Status::Ok {
                first_ok = Some((k + 1) as f32 * 0.25);
            }
        }
        (first_ok, est)
    };
    let (steady, _) = run(false);
    let (jittered, est) = run(true);
    let (steady, jittered) = (steady.unwrap(), jittered.expect("never ok with jitter"));
    std::println!("first ok: steady {steady} s, jittered {jittered} s");
    assert!(
        jittered <= 1.2 * steady + 0.25,
        "{jittered} s vs {steady} s"
    );
    assert_ok_near(&est.estimate(), SIZE_M, "jittered");
}

/// A load step of more than `load_tolerance`: the intervals measured at the old load must
/// not be inverted at the new one (1000 → 500 N gave a size off by the offset's change).
#[test]
fn a_load_step_segments_the_history() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let (t_hi, t_lo) = (interval(&table, LOAD), interval(&table, 500.0));
    assert!((t_hi / t_lo - 1.0).abs() > 0.03, "{t_hi} {t_lo}");
    let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
    est.process(&piece(0.0, 3.0, t_hi, 1.0, 0.03, 1.0));
    let before = est.estimate();
    assert_ok_near(&before, SIZE_M, "1000 N");
    // Within the tolerance (3 % < 5 %): the history is kept.
    est.set_load_n(1030.0).unwrap();
    assert_eq!(est.estimate().pulses_used, before.pulses_used);
    est.set_load_n(LOAD).unwrap();
    // A step: nothing measured at 1000 N is read at 500 N.
    est.set_load_n(500.0).unwrap();
    let e = est.estimate();
    assert_eq!(e.status, Status::Measuring, "{e:?}");
    assert!(est.interval_history(FaultKind::Outer).is_empty());
    assert_eq!(e.evidence_age_s, None);
    // The template (in samples) is kept: the new history fills within a few seconds.
    est.process(&piece(3.0, 2.0, t_lo, 1.0, 0.03, 1.0));
    assert_ok_near(&est.estimate(), SIZE_M, "500 N");
}

/// Input health over a recent window: a sensor that starts clipping after a long clean run
/// is flagged within a second (a lifetime ratio took 1 % of the whole run: 36 s after an
/// hour), and an early NaN burst stops being flagged once it is over.
#[test]
fn clipping_after_hours_is_flagged_within_a_second() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let t = interval(&table, LOAD);
    let mut cfg = config();
    cfg.clip_level = Some(1.0);
    let mut est: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    // One hour of stream: the same second, over and over (a few impacts reach the level).
    let second = piece(0.0, 1.0, t, 0.9, 0.03, 1.0);
    for _ in 0..3600 {
        est.process(&second);
    }
    let e = est.estimate();
    assert_ok_near(&e, SIZE_M, "after an hour");
    // The gain ×20: the impacts' ringing clips (a few per cent of the samples).
    let loud: Vec<f32> = second.iter().map(|x| (20.0 * x).clamp(-1.0, 1.0)).collect();
    est.process(&loud);
    let e = est.estimate();
    let clipped = e.counters.clipped_samples;
    assert_eq!(
        e.status,
        Status::InputProblem(InputProblem::Clipping),
        "{e:?}"
    );
    assert!(
        (clipped as f32) < 0.01 * e.counters.samples as f32,
        "{clipped}"
    );
    // Clean again: no longer flagged within a second.
    est.process(&second);
    assert_ok_near(&est.estimate(), SIZE_M, "clean again");
}

/// An early NaN burst (0.2 s, 7 % of the stream) is flagged while it is recent and not
/// after it is over.
#[test]
fn an_early_nan_burst_stops_being_flagged() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let t = interval(&table, LOAD);
    let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
    let mut x = piece(0.0, 3.0, t, 1.0, 0.03, 1.0);
    let burst = FS as usize / 5;
    x[..burst].fill(f32::NAN);
    est.process(&x[..FS as usize / 2]);
    let e = est.estimate();
    assert_eq!(e.status, Status::InputProblem(InputProblem::NonFinite));
    est.process(&x[FS as usize / 2..]);
    let e = est.estimate();
    assert_eq!(e.counters.nonfinite_samples, burst as u64);
    assert_ok_near(&e, SIZE_M, "after the burst");
}

/// A dropout of 5 s (the sensor's samples NaN) is flagged while it lasts; after it the
/// pulses are detected and timed again and the input is no longer flagged.
#[test]
fn a_nan_dropout_is_recovered_from() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let t = interval(&table, LOAD);
    let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
    est.process(&piece(0.0, 3.0, t, 1.0, 0.03, 1.0));
    est.process(&std::vec![f32::NAN; 5 * FS as usize]);
    let e = est.estimate();
    assert_eq!(e.status, Status::InputProblem(InputProblem::NonFinite));
    est.process(&piece(8.0, 3.0, t, 1.0, 0.03, 1.0));
    let e = est.estimate();
    assert_ok_near(&e, SIZE_M, "after the dropout");
    assert!(e.evidence_age_s.unwrap() < 2.0 / bpfo() as f32, "{e:?}");
}

/// A non-finite sample is replaced, not dropped: dropping shortened every interval by the
/// NaNs inside it (one in 101, under the 1 % flag: a 3.1 ms interval at 20 kHz was 42 µs
/// short).
#[test]
fn nan_substitution_keeps_the_time_base() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let size = 1.2e-3;
    let t = table
        .interval_s(FaultKind::Outer, f64::from(LOAD), f64::from(SPEED), size)
        .unwrap();
    let clean = piece(0.0, 4.0, t, 1.0, 0.03, 1.0);
    let mut gappy = clean.clone();
    // One in 101 (0.99 %, under the flag), off the fault period.
    for x in gappy.iter_mut().skip(13).step_by(101) {
        *x = f32::NAN;
    }
    let run = |x: &[f32]| {
        let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
        est.process(x);
        est.estimate()
    };
    let (a, b) = (run(&clean), run(&gappy));
    assert_eq!(
        b.counters.nonfinite_samples,
        (gappy.len() - 13).div_ceil(101) as u64
    );
    assert_ok_near(&a, size, "clean");
    assert_ok_near(&b, size, "gappy");
    let (ta, tb) = (a.interval_s.unwrap(), b.interval_s.unwrap());
    assert!((ta - tb).abs() < 0.2 / FS, "{tb} vs {ta} ({t})");
}

/// `Locate::Rise` with a fraction outside `(0, 1)` (NaN timed nothing: `measuring` for
/// ever) and `min_pulses` above the history length (never `ok`) are refused.
#[test]
fn a_nan_rise_fraction_and_too_many_min_pulses_are_refused() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let refused = |cfg: Config| Estimator::<'_, DEFAULT_PULSE, DEFAULT_HIST>::new(cfg, table).err();
    for fraction in [f32::NAN, 0.0, 1.0, -0.5] {
        let mut cfg = config();
        cfg.locate = Locate::Rise { fraction };
        assert_eq!(refused(cfg), Some(ConfigError::BadParameter("locate")));
    }
    let mut cfg = config();
    cfg.locate = Locate::Rise { fraction: 0.5 };
    assert_eq!(refused(cfg), None);
    cfg.min_pulses = DEFAULT_HIST + 1;
    assert_eq!(refused(cfg), Some(ConfigError::BadParameter("min_pulses")));
    cfg.min_pulses = DEFAULT_HIST;
    assert_eq!(refused(cfg), None);
    cfg.max_evidence_age_periods = f32::NAN;
    assert_eq!(
        refused(cfg),
        Some(ConfigError::BadParameter("max_evidence_age_periods"))
    );
}

/// A capture the ring no longer holds is counted, as a pulse that gave no interval: it was
/// dropped uncounted, so `pulses` undercounted what the trigger fired on.
#[test]
fn a_lost_capture_is_counted() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let mut est: Estimator<'_> = Estimator::new(config(), table).unwrap();
    let t = interval(&table, LOAD);
    est.process(&piece(0.0, 1.0, t, 1.0, 0.03, 1.0));
    let before = est.estimate().counters;
    // A capture that ended 10 000 samples ago: far beyond the 2·PULSE ring.
    let p = Pending {
        watch_end: 0,
        anchor: 9_000,
        anchor_value: 1.0,
        valley: 1.0,
        end: Some(10_000),
        len: 200,
    };
    est.complete(p, 10_000);
    let after = est.estimate().counters;
    assert_eq!(after.pulses, before.pulses + 1);
    assert_eq!(after.unpaired_pulses, before.unpaired_pulses + 1);
}
