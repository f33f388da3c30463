//! End-to-end tests of the `firmware-sim` binary: `run` on the sample recording, block-size
//! independence, `batch` over the shared recordings, and bad arguments.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use firmware_sim::manifest::{recordings_dir, RECORDINGS_ENV};
use serde_json::Value;

mod batch_folder;
mod batch_threads;
mod live;
mod sample_rate;
mod table_new;

const BIN: &str = env!("CARGO_BIN_EXE_firmware-sim");
const NU1007: &str = "tables/NU1007.tbl";
const SAMPLE: &str = "tables/samples/NU1007_outer_0.62mm_1200N_3Hz.wav";
const TRUE_SIZE_MM: f64 = 0.62;
/// What README.md gives for the sample at 3 Hz and 1200 N (the Python example's
/// `estimate()` and `report["size_mm"]`, the same numbers as `run`), mm.
const SAMPLE_SIZE_MM: f64 = 0.617;
const SAMPLE_BOUND_MM: (f64, f64) = (0.578, 0.656);

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `run --table <table> --recording <recording>`, then `rest`.
fn run_args<'a>(table: &'a str, recording: &'a str, rest: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["run", "--table", table, "--recording", recording];
    args.extend_from_slice(rest);
    args
}

fn fsim(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(root())
        .output()
        .expect("run firmware-sim")
}

/// `run --json` on the sample recording at `speed_hz` and 1200 N, plus `extra`.
fn sample_at(speed_hz: &str, extra: &[&str]) -> Output {
    let mut args = run_args(
        NU1007,
        SAMPLE,
        &["--speed-hz", speed_hz, "--load-n", "1200", "--json"],
    );
    args.extend_from_slice(extra);
    fsim(&args)
}

fn run_sample(extra: &[&str]) -> Value {
    let out = sample_at("3", extra);
    assert!(
        out.status.success(),
        "firmware-sim failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

#[test]
fn run_on_the_sample_recording() {
    let v = run_sample(&[]);
    for key in [
        "fault_kind",
        "status",
        "interval_s",
        "interval_spread_s",
        "size_mm",
        "size_low_mm",
        "size_high_mm",
        "pulses_used",
        "bpfo_hz",
        "bpfi_hz",
        "snr_bpfo_db",
        "snr_bpfi_db",
        "band_hz",
        "band_resolution_s",
        "timing_bias_s",
        "band_cycles",
        "capture_cell_samples",
        "estimator_ram_bytes",
        "samples",
        "nonfinite_samples",
        "clipped_samples",
        "load_n",
        "load_source",
        "table",
    ] {
        assert!(v.get(key).is_some(), "missing field {key}: {v}");
    }
    for key in ["name", "format_version", "model_version", "crc32"] {
        assert!(v["table"].get(key).is_some(), "missing table.{key}");
    }
    assert_eq!(v["table"]["name"], "NU1007");
    assert_eq!(v["table"]["crc32"].as_str().unwrap().len(), 8);
    assert_eq!(v["fault_kind"], "outer");
    assert_eq!(v["status"], "ok");
    assert_eq!(v["load_source"], "given");
    assert_eq!(v["samples"], 200_000); // 10 s at 20 kHz
    assert_eq!(v["nonfinite_samples"], 0);
    assert_eq!(v["band_hz"].as_array().unwrap().len(), 2);
    assert!(v["estimator_ram_bytes"].as_u64().unwrap() > 0);
    let size = v["size_mm"].as_f64().unwrap();
    let (lo, hi) = (
        v["size_low_mm"].as_f64().unwrap(),
        v["size_high_mm"].as_f64().unwrap(),
    );
    // The true size inside the bound, and the size within the worst error README.md states
    // on model recordings at 20 kHz (3.1 %, `tests/tests/estimator_e2e.rs`; this sample is
    // one, 10 s long).
    assert!(
        lo <= TRUE_SIZE_MM && TRUE_SIZE_MM <= hi,
        "bound [{lo}, {hi}] mm misses {TRUE_SIZE_MM} mm"
    );
    let err = (size - TRUE_SIZE_MM) / TRUE_SIZE_MM;
    assert!(
        err.abs() <= 0.031,
        "size {size} mm, {:.1} % off {TRUE_SIZE_MM} mm",
        100.0 * err
    );
    // The figures README.md prints for this run (the Python example: size 0.617 mm, bound
    // 0.578-0.656 mm), to the 1 µm they are stated with: the replay is deterministic, so
    // rounding is the only margin.
    for (what, got, readme) in [
        ("size", size, SAMPLE_SIZE_MM),
        ("low bound", lo, SAMPLE_BOUND_MM.0),
        ("high bound", hi, SAMPLE_BOUND_MM.1),
    ] {
        assert!(
            (got - readme).abs() <= 0.0005,
            "{what} {got} mm, README.md states {readme} mm"
        );
    }
}

/// The text report says which band timed the pulses and why it could: learnt from the
/// signal, what it resolves, and its lower edge's cycles over the unloading against the
/// 1.3 the entry needs (issue 20: the band chosen, and why, in the report).
#[test]
fn the_report_says_which_band_and_why() {
    let out = fsim(&run_args(
        NU1007,
        SAMPLE,
        &["--speed-hz", "3", "--load-n", "1200"],
    ));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let band = text
        .lines()
        .find(|l| l.starts_with("band "))
        .expect("a band line");
    for needle in [
        "learnt from the signal",
        "resolves intervals from",
        "times the entry to",
        "cycles while the element rolls compressed",
        "from 1.3 on",
    ] {
        assert!(band.contains(needle), "{needle:?} not in {band:?}");
    }
    assert!(!text.contains("capture    in cells"), "{text}");
    let v = run_sample(&[]);
    let cycles = v["band_cycles"].as_f64().unwrap();
    assert!(cycles >= 1.3, "{v}");
    assert_eq!(v["capture_cell_samples"], 1);
}

#[test]
fn block_size_does_not_change_the_estimate() {
    let strip = |mut v: Value| {
        v.as_object_mut().unwrap().remove("block");
        v
    };
    let reference = strip(run_sample(&["--block", "1"]));
    for block in ["7", "256", "4096"] {
        let v = strip(run_sample(&["--block", block]));
        assert_eq!(v, reference, "block {block} differs from block 1");
    }
}

#[test]
fn unknown_load_is_reported_with_a_range() {
    let out = fsim(&run_args(NU1007, SAMPLE, &["--speed-rpm", "180", "--json"]));
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["load_source"], "unknown: rig load from table");
    assert_eq!(v["load_known"], false);
    let range = v["size_at_load_range_mm"].as_array().unwrap();
    assert_eq!(range.len(), 2);
    assert!(range[0].as_f64().unwrap() <= range[1].as_f64().unwrap());
}

#[test]
fn plots_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let v = run_sample(&["--plot", d]);
    for name in ["envelope_spectrum.png", "pulse.png", "size_over_time.png"] {
        let p = dir.path().join(name);
        assert!(
            p.metadata().map(|m| m.len() > 1000).unwrap_or(false),
            "{name}"
        );
    }
    assert_eq!(v["plots"].as_array().unwrap().len(), 3);
}

/// The shared recordings folder, for a test that reads it.
///
/// Whether such a test runs is decided when the crate is built, by `firmware-sim/build.rs`:
/// where the folder is absent (and `CI` is not `true`), it sets the cfg
/// `no_shared_recordings` and the test, marked
/// `#[cfg_attr(no_shared_recordings, ignore = "needs ../shared/recordings ...")]`, is listed
/// as ignored with that reason: it never passes without running. (A folder added after such
/// a build is seen once `firmware-sim/build.rs` reruns: touch it, or set
/// `$SPALLGAUGE_RECORDINGS`.) Otherwise it runs and this looks the
/// folder up; absent (under `CI=true`, or removed since the build) it panics, naming the test,
/// so CI fails instead of passing a test that read nothing.
fn recordings(test: &str) -> PathBuf {
    recordings_dir().unwrap_or_else(|| {
        panic!(
            "{test}: the shared recordings folder is missing (../shared/recordings from the \
             workspace, or ${RECORDINGS_ENV}); it is required here because CI is set or the \
             folder was present when the test was built"
        )
    })
}

/// Run `batch` over the shared manifest with `extra` arguments; its stdout.
fn batch(test: &str, extra: &[&str]) -> String {
    let manifest = recordings(test).join("manifest.csv");
    let mut args = vec!["batch", manifest.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = fsim(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `batch --out results.json` over the shared manifest: (stdout, the JSON). Run once per
/// test binary (45 recordings) and shared by the tests that read it.
fn batch_json(test: &str) -> (String, Value) {
    static RESULT: std::sync::OnceLock<(String, Value)> = std::sync::OnceLock::new();
    recordings(test);
    RESULT
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let out_file = dir.path().join("results.json");
            let stdout = batch(test, &["--out", out_file.to_str().unwrap()]);
            let text = std::fs::read_to_string(&out_file).unwrap();
            (stdout, serde_json::from_str(&text).unwrap())
        })
        .clone()
}

#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings (see recordings() in this file)"
)]
fn batch_over_the_shared_recordings() {
    let (stdout, v) = batch_json("batch_over_the_shared_recordings");
    assert!(stdout.contains("summary: fault kind right"), "{stdout}");
    assert!(
        stdout.contains("size against the documented size"),
        "{stdout}"
    );
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 45);
    let count = |d: &str| rows.iter().filter(|r| r["dataset"] == d).count();
    assert_eq!(
        (count("CWRU"), count("MFPT"), count("HIT-SM")),
        (14, 10, 21)
    );
    let mut wrong = Vec::new();
    for r in rows {
        let file = r["file"].as_str().unwrap();
        // No row fails.
        assert!(r["error"].is_null(), "{file}: {}", r["error"]);
        if r["dataset"] == "HIT-SM" {
            assert_eq!(r["table"], "HIT-SM.tbl", "{file}");
        }
        // The manifest's kinds (outer, inner, none) are the decided kinds' names; they are
        // right for every file (healthy ones: `none`).
        let want = r["true_kind"].as_str().unwrap();
        if r["decided_kind"] != want {
            wrong.push(format!("{file} ({want} -> {})", r["decided_kind"]));
        }
        // 12 kHz CWRU: the pit is crossed in 1-4 samples: the status must say so, no size.
        if file.starts_with("cwru/12k_") {
            assert_eq!(r["status"], "interval_unresolved", "{file}");
            assert!(r["size_mm"].is_null(), "{file}");
            assert!(
                r["why"].as_str().unwrap().contains("fewer than 5 samples"),
                "{file}: {}",
                r["why"]
            );
        }
        if file == "cwru/normal_0_97.mat" {
            assert_eq!(r["status"], "no_fault_found");
        }
        // Every row without a size says why; every sized row also gives the naive reading.
        if r["size_mm"].is_null() {
            let why = r["why"].as_str().unwrap_or("");
            assert!(
                !why.trim().is_empty(),
                "{file}: status {} without why",
                r["status"]
            );
        }
        if r["status"] == "ok" {
            assert!(
                r["naive_size_mm"].as_f64().is_some(),
                "{file}: no naive size"
            );
            assert!(r["why"].is_null(), "{file}");
            if r["true_size_mm"].is_number() {
                assert!(r["naive_error_pct"].is_number(), "{file}");
                assert!(r["size_error_pct"].is_number(), "{file}");
            }
        }
    }
    assert!(wrong.is_empty(), "wrong fault kind: {wrong:?}");
    // The per-data-set accuracy: CWRU, MFPT, HIT-SM and the total.
    let acc = v["accuracy"].as_array().unwrap();
    let sets: Vec<&str> = acc.iter().map(|a| a["dataset"].as_str().unwrap()).collect();
    assert_eq!(sets, ["CWRU", "MFPT", "HIT-SM", "all"]);
    let documented: Vec<u64> = acc
        .iter()
        .map(|a| a["documented"].as_u64().unwrap())
        .collect();
    assert_eq!(documented, [13, 0, 18, 31]);
    // The README's table ("Real recordings") as printed: per data set the files, the
    // sized `ok` rows, those within ±15 %, the naive reading within ±15 % and the confident
    // wrong ones; HIT-SM's median and worst errors, estimator and naive, to the 0.1 % they
    // are printed at.
    let counts: Vec<[u64; 5]> = acc
        .iter()
        .map(|a| {
            ["files", "ok", "within", "naive_within", "confident_wrong"]
                .map(|k| a[k].as_u64().unwrap())
        })
        .collect();
    assert_eq!(
        counts,
        [
            [14, 0, 0, 0, 0],
            [10, 0, 0, 0, 0],
            [21, 16, 15, 0, 0],
            [45, 16, 15, 0, 0]
        ]
    );
    let hitsm = &acc[2];
    for (key, printed) in [
        ("median_abs_error_pct", 3.1),
        ("worst_abs_error_pct", 29.7),
        ("naive_median_abs_error_pct", 23.6),
        ("naive_worst_abs_error_pct", 60.8),
    ] {
        let x = hitsm[key].as_f64().unwrap();
        assert!(
            (x - printed).abs() <= 0.05,
            "HIT-SM {key}: {x} (README: {printed})"
        );
    }
}

/// The invariant the product is judged by: over every row with a documented size, no row
/// with status `ok` is more than 30 % off (a size that is given must be right; where it
/// cannot be, the status must say so instead).
#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings (see recordings() in this file)"
)]
fn no_confident_wrong_size_on_real_recordings() {
    let (_, v) = batch_json("no_confident_wrong_size_on_real_recordings");
    let rows = v["rows"].as_array().unwrap();
    let mut checked = 0;
    let mut wrong = Vec::new();
    for r in rows.iter().filter(|r| r["true_size_mm"].is_number()) {
        if r["status"] != "ok" {
            continue;
        }
        checked += 1;
        let (size, truth) = (
            r["size_mm"].as_f64().unwrap(),
            r["true_size_mm"].as_f64().unwrap(),
        );
        let err = (size - truth) / truth;
        if err.abs() > 0.30 {
            wrong.push(format!(
                "{}: {size:.3} mm for {truth:.3} mm ({:+.1} %)",
                r["file"].as_str().unwrap(),
                100.0 * err
            ));
        }
    }
    let unrun: Vec<&str> = rows
        .iter()
        .filter(|r| !r["error"].is_null())
        .map(|r| r["file"].as_str().unwrap())
        .collect();
    assert!(unrun.is_empty(), "rows that did not run: {unrun:?}");
    eprintln!("no_confident_wrong_size_on_real_recordings: {checked} ok rows with a documented size checked");
    assert!(
        wrong.is_empty(),
        "{} of {checked} ok rows with a documented size are more than 30 % off: {wrong:#?}",
        wrong.len()
    );
}

#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings (see recordings() in this file)"
)]
fn batch_writes_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("results.csv");
    batch("batch_writes_csv", &["--out", out_file.to_str().unwrap()]);
    let text = std::fs::read_to_string(&out_file).unwrap();
    assert_eq!(text.lines().count(), 46);
    assert!(text.starts_with("file,dataset,table,true_kind,decided_kind"));
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    for col in ["naive_size_mm", "naive_error_pct", "why", "size_error_pct"] {
        assert!(header.contains(&col), "no column {col}: {header:?}");
    }
    // The band each row was timed in and its pulse counts: on every sized row a band inside
    // the file's Nyquist range and at least as many pulses as unpaired ones.
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (status, lo, hi, fs) = (
        at("status"),
        at("band_low_hz"),
        at("band_high_hz"),
        at("fs_hz"),
    );
    let (pulses, unpaired) = (at("pulses"), at("unpaired_pulses"));
    let mut sized = 0;
    for line in text.lines().skip(1) {
        // `why` may hold quoted commas: read only lines without quotes (sized rows have none).
        if line.contains('"') {
            continue;
        }
        let c: Vec<&str> = line.split(',').collect();
        if c[status] != "ok" {
            continue;
        }
        sized += 1;
        let f = |i: usize| {
            c[i].parse::<f64>()
                .unwrap_or_else(|e| panic!("{line}: column {i}: {e}"))
        };
        assert!(
            0.0 < f(lo) && f(lo) < f(hi) && f(hi) <= f(fs) / 2.0,
            "{line}"
        );
        assert!(f(pulses) >= f(unpaired) && f(pulses) > 0.0, "{line}");
        // Sized: the band's lower edge completes the cycles the entry needs; the public
        // recordings' intervals fit the full-rate capture.
        assert!(f(at("band_cycles")) >= 1.3, "{line}");
        assert_eq!(c[at("capture_cell_samples")], "1", "{line}");
    }
    assert!(sized >= 15, "{sized} sized rows read");
}

#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings (see recordings() in this file)"
)]
fn batch_plot_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("accuracy.png");
    let stdout = batch("batch_plot_is_written", &["--plot", file.to_str().unwrap()]);
    assert!(stdout.contains("plot written to"), "{stdout}");
    let png = |p: &Path| {
        let b = std::fs::read(p).unwrap_or_default();
        assert!(b.len() > 10_000, "{}: {} bytes", p.display(), b.len());
        assert!(b.starts_with(b"\x89PNG"), "{}", p.display());
    };
    png(&file);
    // --plot-dir writes size_accuracy.png into the folder (created if need be).
    let sub = dir.path().join("plots");
    batch(
        "batch_plot_is_written",
        &["--plot-dir", sub.to_str().unwrap()],
    );
    png(&sub.join("size_accuracy.png"));
}

/// `args` fail as a usage or input error (exit 2), stderr naming `needle`, no panic.
fn assert_clean_failure(args: &[&str], needle: &str) {
    let out = fsim(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?} should fail with 2: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert!(
        stderr.to_lowercase().contains(&needle.to_lowercase()),
        "{args:?}: expected {needle:?} in: {stderr}"
    );
}

#[test]
fn bad_arguments_fail_cleanly() {
    let at_3hz = |rest: &[&'static str]| [["--speed-hz", "3"].as_slice(), rest].concat();
    let cases: [(Vec<&str>, &str); 9] = [
        (run_args(NU1007, SAMPLE, &[]), "--speed-hz"),
        (run_args(NU1007, "nope.wav", &at_3hz(&[])), "nope.wav"),
        (
            run_args("nope.tbl", SAMPLE, &at_3hz(&[])),
            "cannot read table",
        ),
        (run_args(SAMPLE, SAMPLE, &at_3hz(&[])), "invalid table"),
        (
            run_args(NU1007, SAMPLE, &at_3hz(&["--block", "0"])),
            "at least 1",
        ),
        (
            run_args(NU1007, SAMPLE, &["--speed-hz=-3"]),
            "--speed-hz must be finite and positive",
        ),
        (
            run_args(NU1007, SAMPLE, &at_3hz(&["--speed-rpm", "180"])),
            "cannot be used with",
        ),
        (
            run_args(NU1007, SAMPLE, &at_3hz(&["--fault", "ball"])),
            "invalid value",
        ),
        (
            vec!["batch", "no/such/manifest.csv"],
            "cannot read manifest",
        ),
    ];
    for (args, needle) in &cases {
        assert_clean_failure(args, needle);
    }
}

#[test]
fn missing_sample_rate_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("x.csv");
    let mut text = String::from("accel\n");
    for i in 0..5000 {
        text.push_str(&format!("{}\n", (i as f64 * 0.3).sin()));
    }
    std::fs::write(&csv, text).unwrap();
    assert_clean_failure(
        &run_args(NU1007, csv.to_str().unwrap(), &["--speed-hz", "3"]),
        "--fs-hz",
    );
}

/// Regression: `--speed-hz 300` on the NU1007 sample (table speeds 1-8 Hz) gave `unpaired`:
/// the captures could not pair at a speed that far off. A speed outside the table is said as
/// such, with the axis and the value.
#[test]
fn regression_speed_outside_the_table_is_outside_table_not_unpaired() {
    let out = sample_at("300", &[]);
    // Ran, no size: exit 1.
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "outside_table", "{v}");
    assert!(v["size_mm"].is_null());
    let why = v["lookup_error"].as_str().unwrap_or_default();
    assert!(
        why.contains("speed 300 Hz") && why.contains("[1, 8] Hz"),
        "{why}"
    );
}

/// HIT-SM (SpectraQuest rig, 6205, documented sizes 0.54-3.28 mm, load not given): at least
/// 15 of the 18 faulty files sized within ±15 % of the documented size with no load given,
/// every other one with a status that says why and no size; the healthy files `none`; and
/// the dynamic model is worth it: the naive reading L = v·T of the same intervals is
/// further off.
#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings (see recordings() in this file)"
)]
fn hitsm_sizes_within_15_percent_and_the_rest_explained() {
    let (_, v) = batch_json("hitsm_sizes_within_15_percent_and_the_rest_explained");
    let rows: Vec<&Value> = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["dataset"] == "HIT-SM")
        .collect();
    assert_eq!(rows.len(), 21);
    let (mut within, mut faulty) = (0, 0);
    let (mut est_err, mut naive_err) = (Vec::new(), Vec::new());
    for r in &rows {
        let file = r["file"].as_str().unwrap();
        assert!(r["error"].is_null(), "{file}: {}", r["error"]);
        assert_eq!(r["decided_kind"], r["true_kind"], "{file}");
        let Some(truth) = r["true_size_mm"].as_f64() else {
            assert_eq!(r["status"], "no_fault_found", "{file}");
            continue;
        };
        faulty += 1;
        if r["status"] == "ok" {
            let size = r["size_mm"].as_f64().unwrap();
            let naive = r["naive_size_mm"].as_f64().unwrap();
            let err = (size / truth - 1.0).abs();
            within += usize::from(err <= 0.15);
            est_err.push(err);
            naive_err.push((naive / truth - 1.0).abs());
            // The bounds (over the table's load axis: the load is unknown) hold the truth.
            let (lo, hi) = (
                r["size_low_mm"].as_f64().unwrap(),
                r["size_high_mm"].as_f64().unwrap(),
            );
            assert!(
                lo <= truth && truth <= hi,
                "{file}: {truth} outside [{lo}, {hi}]"
            );
        } else {
            assert!(r["size_mm"].is_null(), "{file}");
            assert!(!r["why"].as_str().unwrap_or("").trim().is_empty(), "{file}");
        }
    }
    assert_eq!(faulty, 18);
    assert!(within >= 15, "{within} of 18 within ±15 %");
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (e, n) = (median(&mut est_err), median(&mut naive_err));
    eprintln!(
        "HIT-SM: {within}/18 within ±15 %, median |err| {:.1} % (naive v·T {:.1} %)",
        100.0 * e,
        100.0 * n
    );
    assert!(2.0 * e < n, "median |err| {e} vs naive {n}");
}

/// `table-gen`'s binary, beside this package's (built here with the same profile: `cargo
/// test -p firmware-sim` builds only firmware-sim's binaries).
fn table_gen() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            let exe =
                Path::new(BIN).with_file_name(format!("table-gen{}", std::env::consts::EXE_SUFFIX));
            let release = exe
                .parent()
                .and_then(Path::file_name)
                .is_some_and(|d| d == "release");
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let mut cmd = Command::new(cargo);
            cmd.args(["build", "-q", "-p", "table-gen", "--bin", "table-gen"])
                .current_dir(root());
            if release {
                cmd.arg("--release");
            }
            let out = cmd.output().expect("run cargo build");
            assert!(
                out.status.success(),
                "building table-gen: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            exe
        })
        .clone()
}

/// `table-gen` with `args`, in the repository root.
fn tgen(args: &[&str]) -> Output {
    Command::new(table_gen())
        .args(args)
        .current_dir(root())
        .output()
        .expect("run table-gen")
}

/// NU1007, outer 0.62 mm at 3 Hz, 20 kHz, 10 dB: 20 s at 1200 N, then 20 s at 300 N.
const LOAD_STEP: &str = r#"
fault = "outer"
fs_hz = 20000
snr_db = 10
seed = 2
[[stretch]]
duration_s = 20
size_mm = 0.62
load_n = 1200
speed_hz = 3
[[stretch]]
duration_s = 20
size_mm = 0.62
load_n = 300
speed_hz = 3
"#;

/// The trace's rows as maps from column to cell.
fn read_trace(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "{l}");
            header
                .iter()
                .cloned()
                .zip(cells.iter().map(|c| c.to_string()))
                .collect()
        })
        .collect()
}

#[test]
fn a_schedule_rendered_by_table_gen_replays_with_its_conditions_and_trace() {
    let dir = tempfile::tempdir().unwrap();
    let sched = dir.path().join("step.toml");
    std::fs::write(&sched, LOAD_STEP).unwrap();
    let rec = dir.path().join("step.wav");
    let out = tgen(&[
        "simulate",
        "--schedule",
        sched.to_str().unwrap(),
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "table-gen failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The truth and the conditions beside the recording.
    let truth = std::fs::read_to_string(dir.path().join("step.truth.csv")).unwrap();
    assert_eq!(
        truth,
        "start_s,end_s,size_mm,load_n,speed_hz,gain\n0,20,0.62,1200,3,1\n20,40,0.62,300,3,1\n"
    );
    let conditions = dir.path().join("step.conditions.csv");
    assert_eq!(
        std::fs::read_to_string(&conditions).unwrap(),
        "t_s,speed_hz,load_n\n0,3,1200\n20,3,300\n"
    );
    let trace = dir.path().join("trace.csv");
    let out = fsim(&run_args(
        NU1007,
        rec.to_str().unwrap(),
        &[
            "--conditions",
            conditions.to_str().unwrap(),
            "--trace",
            trace.to_str().unwrap(),
            "--json",
        ],
    ));
    assert!(
        out.status.success(),
        "firmware-sim failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["speed_source"], "conditions file");
    assert_eq!(v["load_source"], "conditions file");
    assert_eq!(v["conditions"], conditions.to_str().unwrap());
    assert_eq!(v["trace"], trace.to_str().unwrap());
    assert_eq!(v["load_n"], 300.0);
    assert_eq!(v["samples"], 800_000);

    let rows = read_trace(&trace);
    for col in [
        "t_s",
        "status",
        "kind",
        "size_mm",
        "size_low_mm",
        "size_high_mm",
        "interval_s",
        "evidence_age_s",
        "speed_hz",
        "load_n",
        "pulses",
    ] {
        assert!(rows[0].contains_key(col), "no column {col}");
    }
    // An estimate every second of stream (at the end of the block reaching it), and the last.
    assert_eq!(rows.len(), 40);
    let t = |r: &std::collections::HashMap<String, String>| r["t_s"].parse::<f64>().unwrap();
    for (k, r) in rows.iter().enumerate() {
        let t = t(r);
        assert!(
            t >= (k + 1) as f64 && t < (k + 1) as f64 + 512.0 / 20_000.0,
            "{t}"
        );
    }
    assert_eq!(t(&rows[39]), 40.0);
    // No `ok` more than 5 % off at any moment; `ok` within 5 % just before and at the end
    // of the step, at the load of the moment.
    let ok_error = |r: &std::collections::HashMap<String, String>| {
        (r["status"] == "ok").then(|| r["size_mm"].parse::<f64>().unwrap() / TRUE_SIZE_MM - 1.0)
    };
    for r in &rows {
        if let Some(e) = ok_error(r) {
            assert!(
                e.abs() <= 0.05,
                "ok {:.1} % off at {} s",
                e * 100.0,
                r["t_s"]
            );
        }
        let load = if t(r) < 20.0 { "1200" } else { "300" };
        assert_eq!(r["load_n"], load, "at {} s", r["t_s"]);
        assert_eq!(r["speed_hz"], "3");
    }
    let before = rows.iter().rfind(|r| t(r) < 20.0).unwrap();
    let after = rows.last().unwrap();
    for r in [before, after] {
        let e = ok_error(r).unwrap_or_else(|| panic!("not ok at {} s: {}", r["t_s"], r["status"]));
        assert!(e.abs() <= 0.05, "{} s: {:.1} %", r["t_s"], e * 100.0);
        assert_eq!(r["kind"], "outer");
        assert!(!r["evidence_age_s"].is_empty());
    }
}

/// `out` failed with exit code `code` and its stderr names each of `needles`.
fn assert_fails(out: &Output, code: i32, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "expected {n:?} in: {stderr}");
    }
}

#[test]
fn bad_schedules_and_refused_options_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let good = path("good.toml", LOAD_STEP);
    let rec = dir.path().join("x.wav");
    let rec = rec.to_str().unwrap();
    // Options the schedule replaces: refused by clap (exit 2), each named.
    let out = tgen(&[
        "simulate",
        "--schedule",
        &good,
        "--out",
        rec,
        "--size-mm",
        "1",
        "--load-n",
        "300",
    ]);
    assert_fails(&out, 2, &["cannot be used with", "--size-mm", "--load-n"]);
    for flag in [
        ["--speed-hz", "3"],
        ["--duration-s", "3"],
        ["--fault", "inner"],
        ["--noise-snr-db", "6"],
    ] {
        let out = tgen(&[
            "simulate",
            "--schedule",
            &good,
            "--out",
            rec,
            flag[0],
            flag[1],
        ]);
        assert_fails(&out, 2, &["cannot be used with", flag[0]]);
    }
    let out = tgen(&["simulate", "--schedule", &good]);
    assert_fails(&out, 2, &["--out"]);
    // The schedule's own errors, with the file's name.
    let typo = path("typo.toml", &LOAD_STEP.replacen("size_mm", "sise_mm", 1));
    assert_fails(
        &tgen(&["simulate", "--schedule", &typo, "--out", rec]),
        1,
        &[&typo, "unknown field `sise_mm`"],
    );
    let neg = path(
        "neg.toml",
        &LOAD_STEP.replacen("duration_s = 20", "duration_s = -2", 1),
    );
    assert_fails(
        &tgen(&["simulate", "--schedule", &neg, "--out", rec]),
        1,
        &[&neg, "stretch 0: duration_s -2 must be positive"],
    );
    assert!(!Path::new(rec).exists());
}

#[test]
fn bad_conditions_files_are_refused_with_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let h = "t_s,speed_hz,load_n\n";
    let cases: [(&str, String, &str); 5] = [
        (
            "noheader.csv",
            "0,3,1200\n".into(),
            "line 1: expected the header",
        ),
        (
            "nan.csv",
            format!("{h}0,3,1200\n5,3,heavy\n"),
            "line 3: load_n \"heavy\" is not a number",
        ),
        (
            "back.csv",
            format!("{h}0,3,1200\n5,3,300\n4,3,600\n"),
            "line 4: t_s 4 is before the previous row's 5",
        ),
        (
            "neg.csv",
            format!("{h}0,3,1200\n5,-3,\n"),
            "line 3: speed_hz -3 must be positive",
        ),
        (
            "late.csv",
            format!("{h}5,3,300\n"),
            "no speed at t = 0 (the file's first speed is at 5 s): pass --speed-hz or --speed-rpm",
        ),
    ];
    for (name, text, needle) in &cases {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let p = p.to_str().unwrap();
        let out = fsim(&run_args(NU1007, SAMPLE, &["--conditions", p]));
        assert_fails(&out, 2, &[&format!("conditions file {p}"), needle]);
    }
    // A first row after 0: the flags give the initial values, and are required.
    let late = dir.path().join("late.csv");
    assert_fails(
        &fsim(&run_args(
            NU1007,
            SAMPLE,
            &["--conditions", late.to_str().unwrap(), "--speed-hz", "3"],
        )),
        2,
        &["no load at t = 0 (the file's first load is at 5 s): pass --load-n"],
    );
    let out = fsim(&run_args(
        NU1007,
        SAMPLE,
        &[
            "--conditions",
            late.to_str().unwrap(),
            "--speed-hz",
            "3",
            "--load-n",
            "1200",
            "--json",
        ],
    ));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["load_n"], 300.0);
    assert_eq!(v["load_source"], "conditions file");
    let missing = dir.path().join("missing.csv");
    assert_fails(
        &fsim(&run_args(
            NU1007,
            SAMPLE,
            &["--conditions", missing.to_str().unwrap()],
        )),
        2,
        &["missing.csv", "cannot read it"],
    );
    assert_fails(
        &fsim(&run_args(
            NU1007,
            SAMPLE,
            &[
                "--conditions",
                late.to_str().unwrap(),
                "--load-range-n",
                "0..100",
            ],
        )),
        2,
        &["cannot be used with", "--load-range-n"],
    );
    let trace = dir.path().join("t.csv");
    assert_fails(
        &fsim(&run_args(
            NU1007,
            SAMPLE,
            &[
                "--speed-hz",
                "3",
                "--trace",
                trace.to_str().unwrap(),
                "--trace-every-s",
                "0",
            ],
        )),
        2,
        &["trace period must be positive"],
    );
}

/// `batch <manifest> --out <dir>/results.json`, plus `extra`: the output and, where written,
/// the results.
fn batch_of(manifest: &Path, extra: &[&str]) -> (Output, Option<Value>) {
    let results = manifest.with_file_name("results.json");
    let mut args = vec![
        "batch",
        manifest.to_str().unwrap(),
        "--out",
        results.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = fsim(&args);
    let v = std::fs::read_to_string(&results)
        .ok()
        .map(|t| serde_json::from_str(&t).unwrap());
    (out, v)
}

/// `table-gen simulate` of NU1007, outer 0.48 mm at 1000 N and 4 Hz, 8 s at 20 kHz, 10 dB,
/// to `out` (an .npy: no sampling rate in the file).
fn simulate_npy(out: &Path) {
    let out = tgen(&[
        "simulate",
        "--bearing",
        "tables/NU1007.toml",
        "--fault",
        "outer",
        "--size-mm",
        "0.48",
        "--load-n",
        "1000",
        "--speed-hz",
        "4",
        // Long enough for `batch`, which refines a speed the file does not record (±12 %).
        "--duration-s",
        "8",
        "--fs-hz",
        "20000",
        "--noise-snr-db",
        "10",
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "table-gen failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A manifest of one's own recordings: no truth, no sha256, no data set; the table by name
/// and by path (relative to the manifest, and absolute); the rate only where the file has
/// none. Every row runs: exit 0, each row's status reported, no accuracy without truth.
#[test]
fn batch_runs_a_manifest_of_path_fs_hz_table_and_speed() {
    let dir = tempfile::tempdir().unwrap();
    simulate_npy(&dir.path().join("sim.npy"));
    std::fs::create_dir(dir.path().join("t")).unwrap();
    std::fs::copy(root().join(NU1007), dir.path().join("t/mine.tbl")).unwrap();
    let sample = root().join(SAMPLE);
    let manifest = dir.path().join("manifest.csv");
    std::fs::write(
        &manifest,
        format!(
            "path,fs_hz,table,speed_hz,radial_load_n\n\
             {},,NU1007,3,1200\n\
             sim.npy,20000,t/mine.tbl,4,1000\n\
             sim.npy,20000,{},4,\n",
            sample.display(),
            root().join(NU1007).display()
        ),
    )
    .unwrap();
    let (out, v) = batch_of(&manifest, &[]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("no true fault kind given"), "{stdout}");
    assert!(stdout.contains("size accuracy: not computed"), "{stdout}");
    let v = v.unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let tables: Vec<&str> = rows.iter().map(|r| r["table"].as_str().unwrap()).collect();
    assert_eq!(tables[..2], ["NU1007", "t/mine.tbl"]);
    for r in rows {
        assert!(r["error"].is_null(), "{r}");
        assert!(
            r["true_kind"].is_null() && r["kind_correct"].is_null(),
            "{r}"
        );
        assert_eq!(r["fs_hz"], 20000.0, "{r}");
        assert_eq!(r["decided_kind"], "outer", "{r}");
    }
    // Sized where the load is given (the sample's 0.62 mm, the simulated 0.48 mm).
    for (r, truth) in rows.iter().zip([0.62, 0.48]) {
        assert_eq!(r["status"], "ok", "{r}");
        let size = r["size_mm"].as_f64().unwrap();
        assert!((size / truth - 1.0).abs() < 0.05, "{size} for {truth}");
    }
    assert!(!rows[2]["status"].as_str().unwrap().is_empty());
    assert_eq!(v["accuracy"], Value::Array(Vec::new()));
}

/// The truth where given: a `fault` and `size_mm` on one row only are scored on that row;
/// a `sha256` that is not the file's fails that row (status error) and the batch goes on:
/// exit 1; a right one passes.
#[test]
fn batch_checks_sha256_where_given_and_exits_1_when_a_row_fails() {
    let dir = tempfile::tempdir().unwrap();
    let sample = root().join(SAMPLE);
    let right = firmware_sim::sha256::file_hex(&sample).unwrap();
    let wrong = "0".repeat(64);
    let manifest = dir.path().join("m.csv");
    std::fs::write(
        &manifest,
        format!(
            "path,table,shaft_rpm,radial_load_n,sha256,fault,size_mm\n\
             {p},NU1007,180,1200,{right},outer,0.62\n\
             {p},NU1007,180,1200,{wrong},,\n\
             {p},NU1007,180,1200,,,\n",
            p = sample.display()
        ),
    )
    .unwrap();
    let (out, v) = batch_of(&manifest, &[]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let v = v.unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows[0]["status"], "ok");
    assert_eq!(rows[0]["kind_correct"], true);
    assert!(rows[0]["size_error_pct"].is_number());
    assert_eq!(rows[1]["status"], "error");
    let e = rows[1]["error"].as_str().unwrap();
    assert!(e.contains("sha256") && e.contains(&right), "{e}");
    assert_eq!(rows[2]["status"], "ok");
    assert!(rows[2]["true_kind"].is_null());
    // Scored over the one row with a true kind and size.
    assert!(
        stdout.contains("fault kind right for 1/1 files"),
        "{stdout}"
    );
    assert!(stdout.contains("1 files failed to run"), "{stdout}");
    let all = v["accuracy"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(
        (all["documented"].clone(), all["ok"].clone()),
        (1.into(), 1.into())
    );
}

/// `--table` for the rows without a `table` cell; a cell wins over it.
#[test]
fn batch_table_option_serves_rows_without_a_cell() {
    let dir = tempfile::tempdir().unwrap();
    let sample = root().join(SAMPLE);
    let manifest = dir.path().join("m.csv");
    std::fs::write(
        &manifest,
        format!(
            "path,table,speed_hz,radial_load_n\n{p},,3,1200\n{p},NU1007,3,1200\n",
            p = sample.display()
        ),
    )
    .unwrap();
    let (out, v) = batch_of(&manifest, &["--table", NU1007]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = v.unwrap();
    let tables: Vec<&str> = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["table"].as_str().unwrap())
        .collect();
    assert_eq!(tables, [NU1007, "NU1007"]);
}

/// A row whose table cannot be resolved stops the batch before any row runs: exit 2, the
/// error names the line and the column (or the option) and what was looked for.
#[test]
fn batch_with_a_bad_table_value_exits_2_naming_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let sample = root().join(SAMPLE);
    let p = sample.display();
    let write = |name: &str, text: String| {
        let f = dir.path().join(name);
        std::fs::write(&f, text).unwrap();
        f
    };
    let cases = [
        (
            write(
                "name.csv",
                format!("path,speed_hz,table\n{p},3,NU1007\n{p},3,NU9999\n"),
            ),
            vec![],
            vec![
                "manifest line 3, column table: table \"NU9999\"",
                "caused by: no table named \"NU9999\" in tables",
                "NU1007",
            ],
        ),
        (
            write(
                "path.csv",
                format!("path,speed_hz,table\n{p},3,no/such.tbl\n"),
            ),
            vec![],
            vec![
                "manifest line 2, column table",
                "no table file",
                "no/such.tbl",
            ],
        ),
        (
            // Not a table: the recording itself.
            write("corrupt.csv", format!("path,speed_hz,table\n{p},3,{p}\n")),
            vec![],
            vec!["manifest line 2, column table", "invalid table"],
        ),
        (
            write("nocell.csv", format!("path,speed_hz\n{p},3\n")),
            vec![],
            vec![
                "manifest line 2, column bearing",
                "give a table column or --table",
            ],
        ),
        (
            write("option.csv", format!("path,speed_hz\n{p},3\n")),
            vec!["--table", "NU9999"],
            vec!["manifest line 2, column --table: table \"NU9999\""],
        ),
    ];
    for (manifest, extra, needles) in cases {
        let (out, v) = batch_of(&manifest, &extra);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_fails(&out, 2, &needles);
        assert!(stdout.is_empty(), "no row runs: {stdout}");
        assert!(v.is_none());
    }
}

/// The manifest's own errors are input errors: exit 2.
#[test]
fn batch_with_a_bad_manifest_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.csv");
    std::fs::write(&m, "file,fs_hz\nx.wav,1\n").unwrap();
    assert_fails(
        &batch_of(&m, &[]).0,
        2,
        &[
            "firmware-sim: error: batch failed",
            "caused by: manifest",
            "no column \"path\"",
        ],
    );
    std::fs::write(&m, "path,fs_hz\nx.wav,fast\n").unwrap();
    assert_fails(
        &batch_of(&m, &[]).0,
        2,
        &["manifest line 2, column fs_hz", "caused by: not a number"],
    );
}

/// The shared recordings through a manifest of only `path`, `fs_hz` (where the file states
/// no rate: CWRU) and `table`: speed, signal and rate from the files; every row runs.
#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings (see recordings() in this file)"
)]
fn batch_runs_shared_recordings_from_only_path_fs_hz_and_table() {
    let rec = recordings("batch_runs_shared_recordings_from_only_path_fs_hz_and_table");
    let dir = tempfile::tempdir().unwrap();
    let manifest = dir.path().join("manifest.csv");
    std::fs::write(
        &manifest,
        format!(
            "path,fs_hz,table\n{},48000,6205\n{},,MFPT\n",
            rec.join("cwru/normal_0_97.mat").display(),
            rec.join("mfpt/OuterRaceFault_vload_5.mat").display()
        ),
    )
    .unwrap();
    let (out, v) = batch_of(&manifest, &[]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = v.unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert!(r["error"].is_null(), "{r}");
        assert!(!r["status"].as_str().unwrap().is_empty());
    }
    assert_eq!(rows[0]["status"], "no_fault_found");
    assert_eq!(rows[1]["fs_hz"], 48828.0);
}

/// `run`'s exit codes: 0 sized (status ok), 1 ran without a size (the status says why, on
/// stdout as usual), 2 usage or input error.
#[test]
fn run_exit_codes() {
    let ok = sample_at("3", &[]);
    assert_eq!(ok.status.code(), Some(0));
    // No size: outside the table's speeds, and the report still printed.
    let out = sample_at("300", &[]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "outside_table");
    let text = fsim(&run_args(NU1007, SAMPLE, &["--speed-hz", "300"]));
    assert_eq!(text.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&text.stdout).contains("outside_table"));
    // Usage (clap) and input errors.
    assert_fails(
        &fsim(&run_args(NU1007, SAMPLE, &["--fault", "ball"])),
        2,
        &["'ball'"],
    );
    assert_fails(
        &fsim(&run_args("nope.tbl", SAMPLE, &["--speed-hz", "3"])),
        2,
        &[
            "firmware-sim: error: run failed",
            "\n  caused by: cannot read table nope.tbl",
        ],
    );
    assert_fails(
        &fsim(&run_args(SAMPLE, SAMPLE, &["--speed-hz", "3"])),
        2,
        &["invalid table"],
    );
}

/// Every subcommand of both tools shows examples under `--help`, and the exit codes.
#[test]
fn help_shows_examples_and_exit_codes() {
    for (args, needles) in [
        (vec!["--help"], vec!["Exit codes:", "caused by"]),
        (
            vec!["run", "--help"],
            vec!["Examples:", "firmware-sim run --table", "Exit codes: 0"],
        ),
        (
            vec!["batch", "--help"],
            vec![
                "Examples:",
                "firmware-sim batch",
                "Manifest columns",
                "Exit codes: 0",
            ],
        ),
    ] {
        let out = fsim(&args);
        assert!(out.status.success(), "{args:?}");
        let text = String::from_utf8_lossy(&out.stdout);
        for n in needles {
            assert!(text.contains(n), "{args:?}: no {n:?} in {text}");
        }
    }
    for (sub, example) in [
        ("simulate", "table-gen simulate --"),
        ("build", "table-gen build tables/"),
        ("merge", "table-gen merge --bearing"),
        ("inspect", "table-gen inspect tables/"),
        ("plot", "table-gen plot tables/"),
    ] {
        let out = tgen(&[sub, "--help"]);
        assert!(out.status.success(), "{sub}");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("Examples:") && text.contains(example),
            "{sub}: {text}"
        );
    }
    let out = tgen(&["--help"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("Exit codes:"));
}
