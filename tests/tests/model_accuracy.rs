//! The estimator on every shipped table's own model recordings, at the sampling rate of the
//! data set the table is for (`spallgauge_tests::model_suite`: kinds × four sizes across
//! the table's axis × two loads, 4 s each, white noise at ∞, 20 and 10 dB, seeds of this
//! test's own), streamed as a user would: automatic band and fault kind, the true load and
//! speed. `cargo run --release -p spallgauge-tests --example model_accuracy` prints every
//! case (README, "Accuracy on every shipped table").
//!
//! What is asserted, per table and noise level (regression guards at what is measured
//! today; issue 20's goal, no `ok` more than 10 % off anywhere, is not met yet):
//! * at most the `ok`s more than 10 % off measured today: none at 10 dB; at 20 dB one on
//!   6205 and one on MFPT (a band that does not tell the element's entering the spall from
//!   its loss of compression, 1 mm at 200 N); without noise two on 6205, 0.5 mm faults at
//!   200 N whose loss merges with the impact, so the entering pairs with it
//!   (docs/design.md, "Timing in any band");
//! * at least as many `ok` sizes within 5 % as today (a regression guard), none wrong in
//!   kind, and no `ok` whose bounds exclude the true size.
//!
//! The same suite runs on a table `table-gen new` makes (`Bench::for_definition`): the 6205
//! from the catalogue with a pump's ranges, built here, at the CWRU rate and the speed axis'
//! middle.

use spallgauge_tests::model_suite::{benches, run_bench, Bench, Outcome};
use table_gen::bearing::{Bearing, ElementKind};
use table_gen::catalogue::{self, ClearanceGroup};
use table_gen::new_definition::{self, ClearanceChoice, NewSpec};

/// Seeds of this test (the example's default is 1000).
const SEED: u64 = 5000;

/// Per table: (`ok` more than 10 % off at ∞, 20 and 10 dB, at most; `ok` within 5 % at
/// ∞, 20 and 10 dB, at least), as measured at `SEED`.
fn guard(table: &str) -> ([usize; 3], [usize; 3]) {
    match table {
        "NU1007" => ([0, 0, 0], [14, 14, 12]),
        "HIT-SM" => ([0, 0, 0], [7, 0, 0]),
        "6205" => ([2, 1, 0], [12, 2, 0]),
        "6203" => ([0, 0, 0], [13, 4, 2]),
        "MFPT" => ([0, 1, 0], [13, 3, 1]),
        other => panic!("no guard for table {other}"),
    }
}

/// Per table, the README's table ("Accuracy on every shipped table") as printed: `ok`,
/// within 5 %, more than 10 % off, at ∞, 20 and 10 dB, at `SEED`.
fn readme(table: &str) -> [[usize; 3]; 3] {
    match table {
        "NU1007" => [[14, 14, 0], [14, 14, 0], [12, 12, 0]],
        "HIT-SM" => [[7, 7, 0], [0, 0, 0], [0, 0, 0]],
        "6205" => [[14, 12, 2], [5, 2, 1], [0, 0, 0]],
        "6203" => [[13, 13, 0], [4, 4, 0], [2, 2, 0]],
        "MFPT" => [[13, 13, 0], [5, 3, 1], [1, 1, 0]],
        other => panic!("no README row for table {other}"),
    }
}

/// `bench`'s (`ok`, within 5 %, more than 10 % off) at each of `snrs`.
fn figures(out: &[Outcome], snrs: &[Option<f64>]) -> Vec<[usize; 3]> {
    snrs.iter()
        .map(|snr| {
            let errs: Vec<f64> = out
                .iter()
                .filter(|o| o.snr_db == *snr)
                .filter_map(|o| o.ok_error())
                .map(f64::abs)
                .collect();
            [
                errs.len(),
                errs.iter().filter(|e| **e <= 0.05).count(),
                errs.iter().filter(|e| **e > 0.10).count(),
            ]
        })
        .collect()
}

/// The guards of [`guard`] held for `bench`'s outcomes at `snrs`; what fails, described.
fn check(
    bench: &Bench,
    out: &[Outcome],
    snrs: &[Option<f64>],
    guard: ([usize; 3], [usize; 3]),
) -> Vec<String> {
    let (max_wrong, min_within) = guard;
    let mut failures = Vec::new();
    for (i, snr) in snrs.iter().enumerate() {
        let at: Vec<&Outcome> = out.iter().filter(|o| o.snr_db == *snr).collect();
        let wrong = off_by_more_than(&at, 0.10);
        let allowed = max_wrong[i];
        if wrong.len() > allowed {
            failures.push(format!(
                "{} at {snr:?} dB: {} ok sizes more than 10 % off (at most {allowed}): {wrong:?}",
                bench.name,
                wrong.len()
            ));
        }
        let within = at
            .iter()
            .filter(|o| o.ok_error().is_some_and(|e| e.abs() <= 0.05))
            .count();
        if within < min_within[i] {
            failures.push(format!(
                "{} at {snr:?} dB: {within} ok sizes within 5 %, at least {} expected",
                bench.name, min_within[i]
            ));
        }
        let kinds = at.iter().filter(|o| o.wrong_kind()).count();
        if kinds > 0 {
            failures.push(format!("{} at {snr:?} dB: {kinds} wrong kinds", bench.name));
        }
        // No `ok` whose bounds exclude the true size, anywhere (docs/design.md, "Bounds that
        // carry the early entry"): a confident wrong answer.
        let missed: Vec<String> = at
            .iter()
            .filter(|o| o.bounds_miss())
            .map(|o| {
                format!(
                    "{:?} {} mm {} N: {:?} in [{:?}, {:?}] m",
                    o.case.kind,
                    o.case.size_mm,
                    o.case.load_n,
                    o.est.size_m,
                    o.est.size_low_m,
                    o.est.size_high_m
                )
            })
            .collect();
        if !missed.is_empty() {
            failures.push(format!(
                "{} at {snr:?} dB: ok bounds that exclude the truth: {missed:?}",
                bench.name
            ));
        }
    }
    failures
}

fn off_by_more_than(out: &[&Outcome], limit: f64) -> Vec<String> {
    out.iter()
        .filter(|o| o.ok_error().is_some_and(|e| e.abs() > limit))
        .map(|o| {
            format!(
                "{:?} {} mm {} N: {:+.1} %",
                o.case.kind,
                o.case.size_mm,
                o.case.load_n,
                100.0 * o.ok_error().unwrap_or(f64::NAN)
            )
        })
        .collect()
}

#[test]
fn every_shipped_table_on_its_own_model_recordings() {
    let snrs = [None, Some(20.0), Some(10.0)];
    let mut failures = Vec::new();
    for bench in benches() {
        let out = run_bench(&bench, 4.0, &snrs, SEED);
        failures.extend(check(&bench, &out, &snrs, guard(&bench.name)));
        let measured = figures(&out, &snrs);
        if measured != readme(&bench.name) {
            failures.push(format!(
                "{}: ok / within 5 % / over 10 % {measured:?}, the README says {:?}",
                bench.name,
                readme(&bench.name)
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// `table-gen new 6205 --name 6205-pump --load-n 200..5000 --speed-hz 1..30 --size-mm
/// 0.2..5` (the catalogue's geometry, ISO 5753-1 CN clearance, the scaled rig) and `build`,
/// through the library, into `dir`: the definition's and the table's paths.
fn new_6205_pump(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let e = catalogue::find(&catalogue::shipped(), "6205")
        .unwrap()
        .clone();
    let bore_mm = e.bore_mm.unwrap();
    let spec = NewSpec {
        name: "6205-pump".into(),
        description: "the model-accuracy suite's table-gen new table".into(),
        geometry_source: e.source.clone(),
        shape: e.shape,
        clearance: ClearanceChoice::Iso {
            group: ClearanceGroup::CN,
            bore_mm,
            value: catalogue::clearance(ElementKind::Ball, bore_mm, ClearanceGroup::CN).unwrap(),
        },
        load_n: (200.0, 5000.0),
        speed_hz: (1.0, 30.0),
        size_mm: (0.2, 5.0),
    };
    let def = dir.join("6205-pump.toml");
    std::fs::write(&def, new_definition::render(&spec).unwrap()).unwrap();
    let bytes = table_gen::sweep::build_table(&Bearing::load(&def).unwrap(), &|| {}).unwrap();
    let tbl = dir.join("6205-pump.tbl");
    std::fs::write(&tbl, bytes).unwrap();
    (def, tbl)
}

#[test]
fn a_table_from_table_gen_new_on_its_own_model_recordings() {
    let dir = std::env::temp_dir().join(format!("spallgauge-model-suite-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (def, tbl) = new_6205_pump(&dir);
    // At the speed axis' geometric middle, 5.5 Hz: loads 447 and 2236 N, sizes 0.92-4.52 mm.
    let bench = Bench::for_definition(&def, &tbl, 48_000.0, None).unwrap();
    assert!((bench.speed_hz - 30f64.sqrt()).abs() < 1e-9, "{bench:?}");
    let snrs = [None, Some(20.0), Some(10.0)];
    let out = run_bench(&bench, 4.0, &snrs, SEED);
    // As measured at SEED: none more than 10 % off, 14 / 13 / 13 of 16 within 5 %.
    let mut failures = check(&bench, &out, &snrs, ([0, 0, 0], [14, 13, 13]));
    // The README's rows for it, as printed: 5.5 Hz, 25 Hz and 1.5 Hz (16 s recordings: an
    // inner fault passes the load zone once a revolution; a long capture).
    let rows: [(Option<f64>, f64, [[usize; 3]; 3]); 3] = [
        (None, 4.0, [[14, 14, 0], [13, 13, 0], [13, 13, 0]]),
        (Some(25.0), 4.0, [[14, 14, 0], [10, 5, 1], [1, 0, 0]]),
        (Some(1.5), 16.0, [[13, 13, 0], [14, 14, 0], [14, 14, 0]]),
    ];
    for (speed_hz, duration_s, printed) in rows {
        let measured = match speed_hz {
            None => figures(&out, &snrs),
            Some(_) => {
                let b = Bench::for_definition(&def, &tbl, 48_000.0, speed_hz).unwrap();
                figures(&run_bench(&b, duration_s, &snrs, SEED), &snrs)
            }
        };
        if measured != printed {
            failures.push(format!(
                "6205-pump at {speed_hz:?} Hz: {measured:?}, the README says {printed:?}"
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// `TimingBand::Auto` with a raw ring: the HIT-SM model's 3 mm outer fault at 60 N, without
/// noise, is `band_limited` in the band the kurtogram picks (2.8–8.1 kHz: its lower edge
/// completes under 1.3 cycles over the short unloading of a light load), and timed in the
/// grid's band its own evidence asks for (4.8–13.7 kHz) it is sized within 5 %, with its
/// bounds holding the truth; the default estimator (no raw ring) stays `band_limited`.
#[test]
fn a_band_limited_fault_is_timed_in_the_band_its_evidence_asks_for() {
    use estimator_core::estimator::Status;
    use estimator_core::table::Table;
    use estimator_core::FaultKind;
    use spallgauge_tests::model_suite::{noisy, record, run_entry_in, Case};
    let bench = benches().into_iter().find(|b| b.name == "HIT-SM").unwrap();
    let case = Case {
        kind: FaultKind::Outer,
        size_mm: 3.0,
        load_n: 60.0,
        speed_hz: bench.speed_hz,
        fs_hz: bench.fs_hz,
        duration_s: 4.0,
    };
    let x = noisy(&record(&bench.definition, &case), None, SEED);
    let bytes = bench.table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let (plain, _) = run_entry_in(table, &case, &x, |_| {}, false);
    assert_eq!(plain.status, Status::BandLimited, "{plain:?}");
    assert_eq!(plain.timing_band_hz, plain.band_hz);
    let (apart, _) = run_entry_in(table, &case, &x, |_| {}, true);
    assert_eq!(apart.status, Status::Ok, "{apart:?}");
    let (band, timed) = (apart.band_hz.unwrap(), apart.timing_band_hz.unwrap());
    assert!(
        timed.0 > 1.5 * band.0,
        "timed in {timed:?}, detected in {band:?}"
    );
    let size_mm = f64::from(apart.size_m.unwrap()) * 1e3;
    assert!((size_mm / case.size_mm - 1.0).abs() < 0.05, "{size_mm} mm");
    let (lo, hi) = (apart.size_low_m.unwrap(), apart.size_high_m.unwrap());
    assert!(f64::from(lo) * 1e3 <= case.size_mm && case.size_mm <= f64::from(hi) * 1e3);
}
