//! Property tests (proptest):
//!
//! * any byte string either loads as a table or gives an error, never a panic (also real
//!   tables with random edits and a repaired CRC, which reach the header and payload checks);
//! * on the real NU1007 table, the inverse lookup of a forward lookup gives the size back
//!   within the table's resolution, at random in-range loads, speeds and sizes above the
//!   detection limit (and the forward lookup of an inverse gives the interval back);
//! * the estimator's estimate stays finite whatever the samples (finite or not) and whatever
//!   speed and load updates come in between;
//! * the block size never changes the result: the same samples split at random points give
//!   an identical `estimate()`.

use std::sync::OnceLock;

use estimator_core::estimator::{Config, Estimate, Estimator, FaultSelect, Status};
use estimator_core::table::{Clamp, FaultKind, Table, TableError};
use estimator_core::testing::{reseal, DualImpulseTrain, Noise};
use proptest::prelude::*;

use crate::fixtures::{nu1007_table as nu1007, KIT_BAND, TABLES};

const FS: f32 = 20_000.0;

/// Lookups over a parsed table: no panic, finite results (see the fuzz target for more).
fn poke(t: &Table<'_>) {
    let (l, n, z) = (t.load_axis_n(), t.speed_axis_hz(), t.size_axis_m());
    for kind in FaultKind::ALL {
        for (q, s, size) in [
            (l.first().unwrap(), n.first().unwrap(), z.first().unwrap()),
            (l.last().unwrap(), n.last().unwrap(), z.last().unwrap()),
            (
                0.5 * (l.first().unwrap() + l.last().unwrap()),
                0.5 * (n.first().unwrap() + n.last().unwrap()),
                0.5 * (z.first().unwrap() + z.last().unwrap()),
            ),
        ] {
            let _ = t.detection_limit_m(kind, q, s);
            if let Ok(iv) = t.interval_s(kind, q, s, size) {
                assert!(iv >= 0.0);
                if let Ok(est) = t.size_m(kind, q, s, iv) {
                    assert!(est.size_m.is_finite());
                }
            }
            let _ = t.size_m(kind, q, s, 1e-3);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Tables from arbitrary bytes
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn any_bytes_load_or_error(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        // Random bytes pass the magic with probability 2^-32: the error is the first check's.
        let got = Table::from_bytes(&bytes);
        if bytes.len() < 4 {
            prop_assert_eq!(got.err(), Some(TableError::Truncated));
        } else if bytes[..4] != *b"SPGT" {
            prop_assert_eq!(got.err(), Some(TableError::BadMagic));
        } else if let Ok(t) = got {
            prop_assert!(t.len_bytes() <= bytes.len());
            poke(&t);
        }
    }

    #[test]
    fn bytes_with_a_valid_preamble_load_or_error(
        body in proptest::collection::vec(any::<u8>(), 0..600),
        repair in any::<bool>(),
    ) {
        // Magic, version 1 and a matching total length, so the parser goes past the preamble.
        let mut b = b"SPGT\x01\x00".to_vec();
        b.extend_from_slice(&((body.len() + 14) as u32).to_le_bytes());
        b.extend_from_slice(&body);
        b.extend_from_slice(&[0; 4]);
        if repair {
            reseal(&mut b);
        }
        if let Ok(t) = Table::from_bytes(&b) {
            poke(&t);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn edited_real_tables_load_or_error(
        which in 0usize..4,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        cut in proptest::option::of(any::<prop::sample::Index>()),
    ) {
        let mut b = TABLES[which].to_vec();
        for (i, v) in edits {
            let i = i.index(b.len());
            b[i] = v;
        }
        if let Some(c) = cut {
            b.truncate(c.index(b.len() + 1));
        }
        reseal(&mut b);
        // The CRC is repaired, so a table that is long enough and keeps its magic and
        // version is refused only by the header and payload checks; one that parses answers.
        match Table::from_bytes(&b) {
            Ok(t) => poke(&t),
            Err(TableError::CrcMismatch { .. }) => {
                prop_assert!(false, "the CRC was repaired");
            }
            Err(TableError::BadMagic) => prop_assert!(b.len() >= 4 && b[..4] != *b"SPGT"),
            Err(TableError::UnsupportedVersion { found }) => {
                prop_assert_ne!(found, estimator_core::table::FORMAT_VERSION);
            }
            Err(_) => {}
        }
    }
}

// ---------------------------------------------------------------------------------------
// Lookups on the real NU1007 table
// ---------------------------------------------------------------------------------------

fn kind() -> impl Strategy<Value = FaultKind> {
    prop_oneof![Just(FaultKind::Outer), Just(FaultKind::Inner)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn inverse_of_forward_returns_the_size(
        kind in kind(),
        fq in 0.0f64..=1.0,
        fn_ in 0.0f64..=1.0,
        fl in 0.0f64..=1.0,
    ) {
        let t = nu1007();
        let (loads, speeds, sizes) = (t.load_axis_n(), t.speed_axis_hz(), t.size_axis_m());
        let q = loads.first().unwrap() + fq * (loads.last().unwrap() - loads.first().unwrap());
        let n = speeds.first().unwrap() + fn_ * (speeds.last().unwrap() - speeds.first().unwrap());
        let top = sizes.last().unwrap();
        let limit = t.detection_limit_m(kind, q, n).unwrap();
        prop_assume!(limit < top);
        let lo = limit.max(sizes.first().unwrap());
        let l = lo + fl * (top - lo);
        let iv = t.interval_s(kind, q, n, l).unwrap();
        prop_assume!(iv > 0.0);
        let est = t.size_m(kind, q, n, iv).unwrap();
        prop_assert_eq!(est.clamped, Clamp::None, "{:?} for L = {}", est, l);
        prop_assert!(
            (est.size_m - l).abs() <= t.resolution_m(),
            "L = {l}, back {} (resolution {})", est.size_m, t.resolution_m()
        );
    }

    #[test]
    fn forward_of_inverse_returns_the_interval(
        kind in kind(),
        fq in 0.0f64..=1.0,
        fn_ in 0.0f64..=1.0,
        ft in 0.0f64..=1.0,
    ) {
        let t = nu1007();
        let (loads, speeds, sizes) = (t.load_axis_n(), t.speed_axis_hz(), t.size_axis_m());
        let q = loads.first().unwrap() + fq * (loads.last().unwrap() - loads.first().unwrap());
        let n = speeds.first().unwrap() + fn_ * (speeds.last().unwrap() - speeds.first().unwrap());
        let t_max = t.interval_s(kind, q, n, sizes.last().unwrap());
        prop_assume!(t_max.is_ok());
        let iv = t_max.unwrap() * ft.max(1e-6);
        let est = t.size_m(kind, q, n, iv).unwrap();
        match est.clamped {
            Clamp::None => {
                let back = t.interval_s(kind, q, n, est.size_m).unwrap();
                prop_assert!(
                    (back - iv).abs() <= 1e-9 * t_max.unwrap(),
                    "interval {iv}, size {}, back {back}", est.size_m
                );
            }
            Clamp::Low => {
                // Shorter than the shortest measurable interval.
                let limit = t.detection_limit_m(kind, q, n).unwrap();
                prop_assert!((est.size_m - limit).abs() <= 1e-12);
            }
            Clamp::High => prop_assert!(false, "{iv} is below the top interval"),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Estimator
// ---------------------------------------------------------------------------------------

/// 1 s of an outer 0.8 mm spall at 4 Hz, 1000 N (intervals from the table), light noise.
/// The exit impact is the stronger event (docs/model.md §6), the entry 0.8 of it.
fn signal() -> &'static [f32] {
    static S: OnceLock<Vec<f32>> = OnceLock::new();
    S.get_or_init(|| {
        let t = nu1007();
        let interval = t.interval_s(FaultKind::Outer, 1000.0, 4.0, 0.8e-3).unwrap();
        let period = 1.0 / t.geometry().frequencies(4.0).bpfo_hz;
        let train = DualImpulseTrain {
            entry_amp: 0.8,
            exit_amp: 1.0,
            noise: Noise::Uniform(0.03),
            seed: 12_345,
            ..DualImpulseTrain::new(f64::from(FS), period, interval)
        };
        let mut x = vec![0.0; 20_000];
        train.fill(&mut x);
        x
    })
}

fn config(auto: bool) -> Config {
    let mut c = Config::new(FS, 4.0, 1000.0);
    if auto {
        c.learning_s = 0.05;
    } else {
        c.band = KIT_BAND;
        c.fault = FaultSelect::Outer;
    }
    c
}

fn assert_finite(e: &Estimate) {
    for v in [
        e.interval_s,
        e.interval_spread_s,
        e.size_m,
        e.size_low_m,
        e.size_high_m,
    ]
    .into_iter()
    .flatten()
    {
        assert!(v.is_finite(), "{e:?}");
    }
    for v in [e.evidence.outer_snr_db, e.evidence.inner_snr_db]
        .into_iter()
        .flatten()
    {
        assert!(!v.is_nan(), "{e:?}");
    }
    if let Some((lo, hi)) = e.band_hz {
        assert!(lo.is_finite() && hi.is_finite(), "{e:?}");
    }
}

fn sample() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -1.0f32..1.0,
        2 => any::<f32>(),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(f32::MAX),
        1 => Just(-f32::MAX),
        1 => Just(f32::MIN_POSITIVE / 4.0),
        1 => Just(0.0f32),
    ]
}

#[derive(Debug, Clone)]
enum Step {
    Samples(Vec<f32>),
    Signal(usize, usize),
    Speed(f32),
    Load(f32),
}

fn step() -> impl Strategy<Value = Step> {
    prop_oneof![
        4 => proptest::collection::vec(sample(), 0..800).prop_map(Step::Samples),
        3 => (0usize..20_000, 0usize..6_000).prop_map(|(a, n)| Step::Signal(a, n)),
        1 => prop_oneof![0.5f32..10.0, any::<f32>()].prop_map(Step::Speed),
        1 => prop_oneof![0.0f32..4000.0, any::<f32>()].prop_map(Step::Load),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn estimate_stays_finite(auto in any::<bool>(), steps in proptest::collection::vec(step(), 1..8)) {
        let mut e: Estimator<'static> = Estimator::new(config(auto), nu1007()).unwrap();
        // Start from a working state: pulses and a size.
        e.process(&signal()[..12_000]);
        for s in &steps {
            match s {
                Step::Samples(x) => e.process(x),
                Step::Signal(a, n) => {
                    let x = signal();
                    e.process(&x[*a..(*a + *n).min(x.len())]);
                }
                Step::Speed(v) => {
                    let _ = e.set_speed_hz(*v);
                }
                Step::Load(v) => {
                    let _ = e.set_load_n(*v);
                }
            }
            assert_finite(&e.estimate());
        }
        e.process(&signal()[12_000..]);
        let est = e.estimate();
        assert_finite(&est);
        let _ = e.step4_size_m(0.5e-3).map(|s| assert!(s.is_finite()));
    }
}

/// The whole signal in one block, with a few non-finite samples.
fn reference(auto: bool, x: &[f32]) -> Estimate {
    let mut e: Estimator<'static> = Estimator::new(config(auto), nu1007()).unwrap();
    e.process(x);
    e.estimate()
}

fn signal_with_gaps() -> &'static [f32] {
    static S: OnceLock<Vec<f32>> = OnceLock::new();
    S.get_or_init(|| {
        let mut x = signal().to_vec();
        for i in (777..x.len()).step_by(4_001) {
            x[i] = f32::NAN;
        }
        x
    })
}

fn references() -> &'static [Estimate; 2] {
    static R: OnceLock<[Estimate; 2]> = OnceLock::new();
    R.get_or_init(|| {
        let x = signal_with_gaps();
        [reference(false, x), reference(true, x)]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn block_size_never_changes_the_result(
        auto in any::<bool>(),
        cuts in proptest::collection::vec(0usize..=20_000, 0..40),
        tiny in any::<bool>(),
    ) {
        let x = signal_with_gaps();
        let want = references()[usize::from(auto)];
        // The reference has done the work the blocks could disturb (so the comparison is of
        // a working estimator, not of two that saw nothing): with the fixed band it sizes the
        // 0.8 mm spall to 1 % (the unit tests' figure); learning the band takes part of the
        // 1 s, after which it has a band and pulses, still measuring.
        prop_assert!(want.counters.pulses >= 10 && want.band_hz.is_some(), "{:?}", want);
        if auto {
            prop_assert_eq!(want.status, Status::Measuring, "{:?}", want);
        } else {
            prop_assert_eq!(want.status, Status::Ok, "{:?}", want);
            let size = f64::from(want.size_m.unwrap());
            prop_assert!((size / 0.8e-3 - 1.0).abs() <= 0.01, "{:?}", want);
        }
        let mut cuts = cuts;
        if tiny {
            // Also a stretch of one-sample blocks.
            cuts.extend(5_000..5_300);
        }
        cuts.push(0);
        cuts.push(x.len());
        cuts.sort_unstable();
        let mut e: Estimator<'static> = Estimator::new(config(auto), nu1007()).unwrap();
        for w in cuts.windows(2) {
            e.process(&x[w[0]..w[1]]);
        }
        prop_assert_eq!(e.estimate(), want);
    }
}
