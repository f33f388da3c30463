//! End-to-end tests of the estimator on synthetic dual-impulse trains and a synthetic table.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

extern crate std;
use super::*;
use crate::biquad::DesignError;
use crate::kinematics::Geometry;
use crate::table::{encode, encoded_len, TableSpec};
use crate::testing::{DualImpulseTrain, Lcg, Modulation, Noise};
use std::vec::Vec;

pub(super) const FS: f32 = 20_000.0;
/// A fixed band for the kit's 2.8 kHz ring that times the entry of the table's faults at
/// 4 Hz from 500 N up: its lower edge completes `MIN_BAND_CYCLES` over `L/v − T` (outer
/// 0.87 ms at 1000 N, 0.64 ms at 500 N; inner 0.76 ms at 1000 N).
pub(super) const TIMING_BAND: BandSelect = BandSelect::Fixed {
    low_hz: 3300.0,
    high_hz: 7000.0,
};
const LOADS: [f64; 3] = [500.0, 1000.0, 2000.0];
const SPEEDS: [f64; 3] = [2.0, 4.0, 8.0];

pub(super) fn geometry() -> Geometry {
    Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap()
}

fn sizes() -> Vec<f64> {
    (2..=14).map(|i| f64::from(i) * 0.1e-3).collect()
}

/// The law of docs/model.md §3.2: `T = (L − offset(Q)) / v(n)`, `None` if the roller never
/// unloads.
fn law(kind: FaultKind, load_n: f64, speed_hz: f64, size_m: f64) -> Option<f64> {
    let base = match kind {
        FaultKind::Outer => 0.2618e-3,
        FaultKind::Inner => 0.2288e-3,
    };
    let offset = base * libm::pow(load_n / 1000.0, 0.45);
    let t = (size_m - offset) / geometry().surface_speed_m_s(speed_hz);
    (t > 0.0).then_some(t)
}

pub(super) fn table_bytes() -> Vec<u8> {
    let sizes = sizes();
    let kinds = [FaultKind::Outer, FaultKind::Inner];
    let spec = TableSpec {
        bearing_name: "NU1007",
        geometry: geometry(),
        definition_hash: 1,
        model_version: 1,
        rig_load_n: None,
        kinds: &kinds,
        load_axis_n: &LOADS,
        speed_axis_hz: &SPEEDS,
        size_axis_m: &sizes,
    };
    let mut values = Vec::new();
    for k in kinds {
        for q in LOADS {
            for n in SPEEDS {
                for &l in &sizes {
                    values.push(law(k, q, n, l));
                }
            }
        }
    }
    let mut out = std::vec![0u8; encoded_len(&spec)];
    let n = encode(&spec, &values, &mut out).unwrap();
    out.truncate(n);
    out
}

/// A train of dual impulses at `rate_hz` (interval `interval_s`, the kit's default 2.8 kHz
/// ring, τ = 0.2 ms), each pulse's amplitude from `modulation`, plus white noise of
/// standard deviation `noise`. The exit impact is the stronger event, the entry 0.8 of it.
fn train(
    seconds: f64,
    rate_hz: f64,
    interval_s: f64,
    modulation: Modulation,
    noise: f64,
) -> Vec<f32> {
    let train = DualImpulseTrain {
        // The kit's default: the exit impact is the stronger event.
        entry_amp: 0.8,
        exit_amp: 1.0,
        modulation,
        noise: Noise::Gauss(noise),
        seed: 42,
        ..DualImpulseTrain::new(f64::from(FS), 1.0 / rate_hz, interval_s)
    };
    train
        .samples()
        .take((seconds * f64::from(FS)) as usize)
        .collect()
}

#[test]
fn size_of_estimator_is_small() {
    let size = core::mem::size_of::<Estimator<'static>>();
    std::println!("size_of::<Estimator>() = {size} bytes");
    // The firmware's RAM budget (static + peak stack, docs/firmware.md) is 24 KiB; the
    // estimator at its default capacities leaves the board image's other statics and the
    // stacks 8 KiB of it.
    assert!(size <= 16 * 1024, "{size}");
    // The capacity for 48 kHz with intervals up to 16 ms, and the same with the raw ring a
    // timing band apart needs, still fit the budget.
    let large = core::mem::size_of::<Estimator<'static, 1024>>();
    assert!(large <= 24 * 1024, "{large}");
    let timed = core::mem::size_of::<Estimator<'static, 512, 64, 256, 512>>();
    std::println!("with a timing band: {timed} bytes");
    assert!(timed <= 16 * 1024, "{timed}");
}

/// The outer fault of [`outer_fault_end_to_end`]: 0.8 mm at 1500 N and 4 Hz, 5 s of the
/// kit's train with white noise of σ `noise`: its size (m), true interval (s) and samples.
fn outer_08mm(table: &Table<'_>, noise: f64) -> (f64, f64, Vec<f32>) {
    let size = 0.8e-3;
    let t_true = table
        .interval_s(FaultKind::Outer, 1500.0, 4.0, size)
        .unwrap();
    let bpfo = geometry().frequencies(4.0).bpfo_hz;
    let x = train(5.0, bpfo, t_true, Modulation::Constant, noise);
    (size, t_true, x)
}

#[test]
fn outer_fault_end_to_end() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let (size, t_true, x) = outer_08mm(&table, 0.03);
    let mut est: Estimator<'_> = Estimator::new(Config::new(FS, 4.0, 1500.0), table).unwrap();
    let start = std::time::Instant::now();
    est.process(&x);
    let ns = start.elapsed().as_nanos() as f64 / x.len() as f64;
    let e = est.estimate();
    std::println!("outer: {e:?}\n  true interval {t_true:.6e} s, {ns:.1} ns/sample");
    // The band of the largest kurtosis holds the 2.8 kHz ring; at 1500 N its lower edge
    // times the entry (`MIN_BAND_CYCLES` over the 1.04 ms unloading time; at 1000 N, 0.87 ms,
    // it would not, `band_limited`).
    let (lo, hi) = e.band_hz.unwrap();
    assert!(lo < 2800.0 && hi > 2800.0, "{lo}..{hi}");
    assert_eq!(e.kind, Some(FaultKind::Outer));
    assert_eq!(e.status, Status::Ok);
    let t = f64::from(e.interval_s.unwrap());
    assert!((t - t_true).abs() < 0.1 / f64::from(FS), "{t} vs {t_true}");
    let s = f64::from(e.size_m.unwrap());
    assert!((s - size).abs() < 0.01 * size, "{s}");
    assert!(e.size_low_m.unwrap() <= e.size_m.unwrap());
    assert!(e.size_high_m.unwrap() >= e.size_m.unwrap());
    assert!(e.pulses_used >= 32);
    assert!(e.evidence.outer_snr_db.unwrap() > e.evidence.inner_snr_db.unwrap() + 6.0);
    // Step 4 from a reference size agrees with the table inversion (T linear in L).
    let l4 = est.step4_size_m(0.48e-3).unwrap();
    assert!((l4 - s).abs() < 0.01 * size, "{l4} vs {s}");
}

/// A timing band apart: a fixed one the raw ring serves times the captures in it (the same
/// size as in the demodulation band, within 1 %); one it cannot serve is a typed error; and
/// the automatic one, the bank's next band up, is kept where the kit's 2.8 kHz ring still
/// stands out in it and dropped where its average shows the impact within 5× of its floor
/// (more noise), the captures then timed in the demodulation band.
#[test]
fn timing_band_apart_times_in_its_band_and_auto_keeps_a_timed_fault() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let (size, _, x) = outer_08mm(&table, 0.03);
    let mut cfg = Config::new(FS, 4.0, 1500.0);
    cfg.timing_band = TimingBand::Fixed {
        low_hz: 2000.0,
        high_hz: 6000.0,
    };
    let refused: Result<Estimator<'_>, _> = Estimator::new(cfg, table);
    assert_eq!(refused.err(), Some(ConfigError::BadCapacity));
    let mut fixed: Estimator<'_, 512, 64, 256, 512> = Estimator::new(cfg, table).unwrap();
    fixed.process(&x);
    let e = fixed.estimate();
    assert_eq!(e.status, Status::Ok, "{e:?}");
    assert_eq!(e.timing_band_hz, Some((2000.0, 6000.0)));
    assert_ne!(e.band_hz, e.timing_band_hz);
    let s = f64::from(e.size_m.unwrap());
    assert!((s / size - 1.0).abs() < 0.01, "{s}");
    // `Auto`: a fault the demodulation band times is never moved to another band, quiet or
    // noisy (a band-limited reading moved to the band its evidence asks for: the tests
    // crate's model recordings, `model_accuracy`).
    for noise in [0.03, 0.1] {
        let (_, _, x) = outer_08mm(&table, noise);
        let mut auto: Estimator<'_, 512, 64, 256, 512> =
            Estimator::new(Config::new(FS, 4.0, 1500.0), table).unwrap();
        auto.process(&x);
        let e = auto.estimate();
        assert_eq!(e.status, Status::Ok, "{e:?}");
        assert_eq!(e.timing_band_hz, e.band_hz, "{e:?}");
        let s = f64::from(e.size_m.unwrap());
        assert!((s / size - 1.0).abs() < 0.01, "{noise}: {s}");
    }
}

#[test]
fn result_does_not_depend_on_block_split() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let bpfo = geometry().frequencies(4.0).bpfo_hz;
    let x = train(2.5, bpfo, 1.5e-3, Modulation::Constant, 0.03);
    let run = |block: usize| {
        let mut est: Estimator<'_> = Estimator::new(Config::new(FS, 4.0, 1000.0), table).unwrap();
        for chunk in x.chunks(block) {
            est.process(chunk);
        }
        est.estimate()
    };
    let a = run(1);
    assert_eq!(a, run(7));
    assert_eq!(a, run(4096));
    assert_eq!(a, run(x.len()));
}

#[test]
fn inner_fault_uses_load_zone_pulses() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let size = 0.6e-3;
    let t_true = table
        .interval_s(FaultKind::Inner, 1000.0, 4.0, size)
        .unwrap();
    let bpfi = geometry().frequencies(4.0).bpfi_hz;
    // Load-zone modulation at the shaft rate; pulses outside it are weak.
    let amp = Modulation::LoadZone {
        shaft_hz: 4.0,
        floor: 0.15,
        exponent: 4.0,
    };
    let x = train(6.0, bpfi, t_true, amp, 0.02);
    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.band = TIMING_BAND;
    let mut est: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    est.process(&x);
    let e = est.estimate();
    std::println!("inner: {e:?}\n  true interval {t_true:.6e} s");
    assert_eq!(e.kind, Some(FaultKind::Inner));
    assert_eq!(e.status, Status::Ok);
    let s = f64::from(e.size_m.unwrap());
    assert!((s - size).abs() < 0.02 * size, "{s}");
    // One interval per revolution (≈ 4/s for 5.5 s after warm-up).
    assert!(
        e.pulses_used >= 8 && e.pulses_used <= 26,
        "{}",
        e.pulses_used
    );
}

#[test]
fn noise_only_finds_no_fault_and_bad_input_is_flagged() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let mut rng = Lcg(5);
    let x: Vec<f32> = (0..(4.0 * FS) as usize)
        .map(|_| (0.1 * rng.gauss()) as f32)
        .collect();
    let mut est: Estimator<'_> = Estimator::new(Config::new(FS, 4.0, 1000.0), table).unwrap();
    est.process(&x);
    let e = est.estimate();
    assert_eq!(e.status, Status::NoFaultFound, "{e:?}");
    assert_eq!(e.size_m, None);

    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.clip_level = Some(0.25);
    let mut est: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    let mut y = x.clone();
    for v in y.iter_mut().step_by(20) {
        *v = f32::NAN;
    }
    est.process(&y);
    let e = est.estimate();
    assert_eq!(e.status, Status::InputProblem(InputProblem::NonFinite));
    assert_eq!(e.counters.samples, y.len() as u64);
    assert_eq!(e.counters.nonfinite_samples, (y.len() / 20) as u64);
    assert!(e.counters.clipped_samples > 0);
}

#[test]
fn outside_table_and_speed_changes() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let bpfo = geometry().frequencies(4.0).bpfo_hz;
    let t_true = table
        .interval_s(FaultKind::Outer, 1000.0, 4.0, 0.8e-3)
        .unwrap();
    let x = train(3.0, bpfo, t_true, Modulation::Constant, 0.03);
    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.fault = FaultSelect::Outer;
    cfg.band = TIMING_BAND;
    let mut est: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    est.process(&x);
    let e4 = est.estimate();
    assert_eq!(e4.status, Status::Ok);
    let t4 = f64::from(e4.interval_s.unwrap());
    assert!((t4 - t_true).abs() < 5e-6, "{t4} vs {t_true}");
    est.set_load_n(5000.0).unwrap();
    assert_eq!(est.estimate().status, Status::OutsideTable);
    // Back at 1000 N the history measured before 5000 N is gone (segmented): measured again.
    est.set_load_n(1000.0).unwrap();
    assert_eq!(est.estimate().status, Status::Measuring);
    est.process(&x);
    let e4 = est.estimate();
    assert_eq!(e4.status, Status::Ok);
    let t4 = f64::from(e4.interval_s.unwrap());
    assert!((t4 - t_true).abs() < 5e-6, "{t4} vs {t_true}");
    // A speed change keeps the (speed-normalised) history. At 8 Hz the element unloads in
    // half the time, 0.43 ms: the band's lower edge still completes 1.4 cycles over it
    // (`MIN_BAND_CYCLES`).
    est.set_speed_hz(8.0).unwrap();
    let e = est.estimate();
    assert_eq!(e.status, Status::Ok);
    let t8 = f64::from(e.interval_s.unwrap());
    assert!((t8 - t4 / 2.0).abs() < 1e-7, "{t8} vs {t4}");
    assert_eq!(est.set_speed_hz(f32::NAN), Err(ConfigError::BadSpeed));
    assert_eq!(est.set_load_n(-1.0), Err(ConfigError::BadLoad));
}

#[test]
fn config_errors() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let new = |cfg: Config| Estimator::<'_, DEFAULT_PULSE, DEFAULT_HIST>::new(cfg, table).err();
    assert_eq!(
        new(Config::new(f32::NAN, 4.0, 1000.0)),
        Some(ConfigError::BadSampleRate)
    );
    assert_eq!(
        new(Config::new(FS, 0.0, 1000.0)),
        Some(ConfigError::BadSpeed)
    );
    assert_eq!(
        new(Config::new(FS, 4.0, f32::INFINITY)),
        Some(ConfigError::BadLoad)
    );
    assert_eq!(
        new(Config::new(4000.0, 4.0, 1000.0)),
        Some(ConfigError::SampleRateTooLow)
    );
    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.band = BandSelect::Fixed {
        low_hz: 1500.0,
        high_hz: 12_000.0,
    };
    assert_eq!(
        new(cfg),
        Some(ConfigError::BadBand(DesignError::AboveNyquist))
    );
    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.min_pulses = 0;
    assert_eq!(new(cfg), Some(ConfigError::BadParameter("min_pulses")));
    assert_eq!(
        Estimator::<'_, 32, 64>::new(Config::new(FS, 4.0, 1000.0), table).err(),
        Some(ConfigError::BadCapacity)
    );
}

/// Detection on the decimated envelope (48 kHz, a 3–6 kHz band: every 6th sample) finds
/// the same pulses and the same size as detection at every sample, also in noise that
/// puts the weaker impulses near the trigger threshold.
#[test]
fn decimated_detection_matches_full_rate() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let fs = 48_000.0f32;
    let t_true = table
        .interval_s(FaultKind::Outer, 1000.0, 4.0, 0.6e-3)
        .unwrap();
    let bpfo = geometry().frequencies(4.0).bpfo_hz;
    // Pulse amplitudes vary 0.3–1.0 so that some are marginal.
    let train = DualImpulseTrain {
        // The kit's default: the exit impact is the stronger event.
        entry_amp: 0.8,
        exit_amp: 1.0,
        modulation: Modulation::PerPulse {
            base: 0.3,
            depth: 0.7,
            step_rad: 1.7,
        },
        noise: Noise::Gauss(0.08),
        seed: 9,
        ..DualImpulseTrain::new(f64::from(fs), 1.0 / bpfo, t_true)
    };
    let mut x = std::vec![0.0f32; (4.0 * fs) as usize];
    train.fill(&mut x);
    let mut cfg = Config::new(fs, 4.0, 1000.0);
    // 3 kHz wide: detection decimated by 6 at 48 kHz.
    cfg.band = BandSelect::Fixed {
        low_hz: 3000.0,
        high_hz: 6000.0,
    };
    cfg.fault = FaultSelect::Outer;
    let mut full_cfg = cfg;
    full_cfg.max_decimation = 1;
    let mut dec: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    let mut full: Estimator<'_> = Estimator::new(full_cfg, table).unwrap();
    dec.process(&x);
    full.process(&x);
    assert_eq!(dec.envelope_decimation(), 6);
    assert_eq!(full.envelope_decimation(), 1);
    let (d, f) = (dec.estimate(), full.estimate());
    std::println!("decimated {d:?}\nfull rate {f:?}");
    assert_eq!(d.status, Status::Ok);
    assert_eq!(f.status, Status::Ok);
    let (pd, pf) = (d.counters.pulses as f64, f.counters.pulses as f64);
    assert!((pd - pf).abs() <= 0.03 * pf, "pulses {pd} vs {pf}");
    let (sd, sf) = (f64::from(d.size_m.unwrap()), f64::from(f.size_m.unwrap()));
    assert!((sd - sf).abs() < 0.005 * sf, "size {sd} vs {sf}");
    assert!((sd - 0.6e-3).abs() < 0.02 * 0.6e-3, "size {sd}");
    let mut bad = cfg;
    bad.max_decimation = 0;
    let refused: Result<Estimator<'_>, _> = Estimator::new(bad, table);
    assert_eq!(
        refused.err(),
        Some(ConfigError::BadParameter("max_decimation"))
    );
}

/// The firmware's way to build an estimator: [`Estimator::EMPTY`] in place, then
/// [`Estimator::configure`]. An empty estimator ignores samples; a configuration that is
/// refused leaves the estimator as it was; configuring again starts over exactly as a new
/// estimator would.
#[test]
fn configure_in_place_equals_new() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let bpfo = geometry().frequencies(4.0).bpfo_hz;
    let x = train(2.5, bpfo, 1.5e-3, Modulation::Constant, 0.03);
    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.band = TIMING_BAND;

    let mut est: Estimator<'_> = Estimator::EMPTY;
    assert!(!est.is_configured());
    est.process(&x);
    let e = est.estimate();
    assert_eq!((e.status, e.counters.samples), (Status::NotConfigured, 0));

    let mut bad = cfg;
    bad.fs_hz = f32::NAN;
    assert_eq!(est.configure(bad, table), Err(ConfigError::BadSampleRate));
    assert!(!est.is_configured());

    est.configure(cfg, table).unwrap();
    est.process(&x);
    let mut fresh: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    fresh.process(&x);
    assert_eq!(est.estimate(), fresh.estimate());
    assert_eq!(est.estimate().status, Status::Ok);

    // Reconfigured after a run, and refused: the running estimator is untouched.
    assert_eq!(est.configure(bad, table), Err(ConfigError::BadSampleRate));
    assert_eq!(est.estimate(), fresh.estimate());
    est.configure(cfg, table).unwrap();
    est.process(&x);
    assert_eq!(est.estimate(), fresh.estimate());
}

/// Each tuning field out of range is refused with its own name, and the error's text says it.
#[test]
fn bad_parameter_names_the_field() {
    use core::fmt::Write;
    type Mutate = fn(&mut Config);
    let cases: [(Mutate, &str); 14] = [
        (|c| c.learning_s = 0.0, "learning_s"),
        (|c| c.snr_threshold_db = f32::NAN, "snr_threshold_db"),
        (|c| c.threshold_k = -1.0, "threshold_k"),
        (|c| c.outlier_k = f32::INFINITY, "outlier_k"),
        (|c| c.min_gap_s = -1e-4, "min_gap_s"),
        (|c| c.min_pulses = 0, "min_pulses"),
        (|c| c.clip_level = Some(0.0), "clip_level"),
        (|c| c.load_tolerance = 1.0, "load_tolerance"),
        (|c| c.speed_tolerance = -0.1, "speed_tolerance"),
        (|c| c.timing_tolerance_s = f32::NAN, "timing_tolerance_s"),
        (|c| c.silent_s = Some(-1.0), "silent_s"),
        (|c| c.max_interval_cv = 0.0, "max_interval_cv"),
        (|c| c.max_decimation = 0, "max_decimation"),
        (|c| c.speed_span = Some(0.5), "speed_span"),
    ];
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    for (mutate, name) in cases {
        let mut cfg = Config::new(FS, 4.0, 1000.0);
        mutate(&mut cfg);
        let err = new_default(cfg, table);
        assert_eq!(err, Some(ConfigError::BadParameter(name)));
        let mut text = heapless::String::<64>::new();
        write!(text, "{}", err.unwrap()).unwrap();
        assert!(text.contains(name), "{text}");
    }
}

/// An error built from an inner one keeps it as its source.
#[test]
fn config_error_keeps_its_source() {
    use core::error::Error;
    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.band = BandSelect::Fixed {
        low_hz: 1500.0,
        high_hz: 12_000.0,
    };
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let err = new_default(cfg, table).unwrap();
    let source = err.source().expect("BadBand keeps the design error");
    assert_eq!(
        source.downcast_ref::<DesignError>(),
        Some(&DesignError::AboveNyquist)
    );
    assert!(ConfigError::BadParameter("learning_s").source().is_none());
}

/// The error of building a default-capacity estimator, if any.
fn new_default(cfg: Config, table: Table<'_>) -> Option<ConfigError> {
    let built: Result<Estimator<'_>, _> = Estimator::new(cfg, table);
    built.err()
}

/// With the `serde` feature the estimate serialises, its status by its report name
/// (`Status::as_str`), every field present: an empty estimator's, and a sized one's.
#[cfg(feature = "serde")]
#[test]
fn the_estimate_serialises_with_its_report_names() {
    let empty: Estimator<'_> = Estimator::EMPTY;
    let json = serde_json::to_value(empty.estimate()).unwrap();
    assert_eq!(json["status"], "not_configured", "{json}");
    assert!(json["size_m"].is_null() && json["kind"].is_null(), "{json}");

    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let bpfo = geometry().frequencies(4.0).bpfo_hz;
    let x = train(2.5, bpfo, 1.5e-3, Modulation::Constant, 0.03);
    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.band = TIMING_BAND;
    let mut est: Estimator<'_> = Estimator::new(cfg, table).unwrap();
    est.process(&x);
    let e = est.estimate();
    assert_eq!(e.status, Status::Ok);
    let json = serde_json::to_value(e).unwrap();
    assert_eq!(json["status"], e.status.as_str());
    assert_eq!(json["kind"], "outer");
    let size = json["size_m"].as_f64().unwrap();
    assert_eq!(size as f32, e.size_m.unwrap());
    assert_eq!(json["counters"]["samples"], e.counters.samples);
    let input = serde_json::to_value(Status::InputProblem(InputProblem::Clipping)).unwrap();
    assert_eq!(input, serde_json::json!({ "input_problem": "clipping" }));
}

/// The capture's cell ([`crate::long_capture`]): the full rate where `PULSE` samples hold
/// the table's longest interval at the speed; else the smallest cell whose captures of
/// `PULSE/2` cells hold it; and where not even cells of [`LONG_CAPTURE`] samples do, a shape
/// that says so ([`Status::CaptureTooShort`]).
#[test]
fn long_capture_takes_the_smallest_cell_that_holds_the_longest_interval() {
    let bytes = table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let at = |fs: f32, pulse: usize| {
        sizing::capture_cell_and_shape(&table, fs, 2.0, 1, pulse, (pulse / 2, pulse / 4), false, 1)
    };
    let (cell, s) = at(20_000.0, 512);
    assert_eq!(cell, 1, "{}", s.room_s);
    assert!(s.need_s <= s.room_s && s.need_s > 0.0);
    // Ten times the rate: the same interval in ten times the samples, held in cells.
    let (cell, s) = at(200_000.0, 512);
    assert!(
        cell > 1 && s.need_s <= s.room_s,
        "{cell} {} {}",
        s.need_s,
        s.room_s
    );
    // The cell is the smallest: a capture with twice the memory needs about half of it.
    let (half, s2) = at(200_000.0, 1024);
    assert!(
        half < cell && 2 * half >= cell - 1 && s2.need_s <= s2.room_s,
        "{half} {cell}"
    );
    let (cell, s) = at(20_000_000.0, 64);
    assert_eq!(cell, LONG_CAPTURE);
    assert!(s.need_s > s.room_s);
}
