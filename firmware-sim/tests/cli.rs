//! End-to-end tests of the `firmware-sim` binary: `run` on the sample recording, block-size
//! independence, `batch` over the shared recordings, and bad arguments.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_firmware-sim");
const SAMPLE: &str = "tables/samples/NU1007_outer_0.62mm_1200N_3Hz.wav";
const TRUE_SIZE_MM: f64 = 0.62;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fsim(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(root())
        .output()
        .expect("run firmware-sim")
}

fn run_sample(extra: &[&str]) -> Value {
    let mut args = vec![
        "run",
        "--table",
        "tables/NU1007.tbl",
        "--recording",
        SAMPLE,
        "--speed-hz",
        "3",
        "--load-n",
        "1200",
        "--json",
    ];
    args.extend_from_slice(extra);
    let out = fsim(&args);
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
    let err = (size - TRUE_SIZE_MM) / TRUE_SIZE_MM;
    assert!(
        err.abs() < 0.05,
        "size {size} mm, {:.1} % off {TRUE_SIZE_MM} mm",
        100.0 * err
    );
    let (lo, hi) = (
        v["size_low_mm"].as_f64().unwrap(),
        v["size_high_mm"].as_f64().unwrap(),
    );
    assert!(lo <= size && size <= hi);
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
    let out = fsim(&[
        "run",
        "--table",
        "tables/NU1007.tbl",
        "--recording",
        SAMPLE,
        "--speed-rpm",
        "180",
        "--json",
    ]);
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

#[test]
fn batch_over_the_shared_recordings() {
    let manifest = root().join("../shared/recordings/manifest.csv");
    if !manifest.is_file() {
        eprintln!(
            "SKIP batch_over_the_shared_recordings: {} is absent",
            manifest.display()
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("results.json");
    let out = fsim(&[
        "batch",
        manifest.to_str().unwrap(),
        "--out",
        out_file.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("summary: fault kind right"), "{stdout}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 24);
    let mut wrong = Vec::new();
    for r in rows {
        assert!(r["error"].is_null(), "{}: {}", r["file"], r["error"]);
        // The manifest's kinds (outer, inner, none) are the decided kinds' names.
        let want = r["true_kind"].as_str().unwrap();
        if r["decided_kind"] != want {
            wrong.push(format!("{} ({} -> {})", r["file"], want, r["decided_kind"]));
        }
        let file = r["file"].as_str().unwrap();
        // 12 kHz CWRU: the pit is crossed in 1-4 samples: the status must say so, no size.
        if file.starts_with("cwru/12k_") {
            assert_eq!(r["status"], "interval_unresolved", "{file}");
            assert!(r["size_mm"].is_null(), "{file}");
        }
        if file == "cwru/normal_0_97.mat" {
            assert_eq!(r["status"], "no_fault_found");
        }
    }
    assert!(wrong.is_empty(), "wrong fault kind: {wrong:?}");
}

#[test]
fn batch_writes_csv() {
    let manifest = root().join("../shared/recordings/manifest.csv");
    if !manifest.is_file() {
        eprintln!("SKIP batch_writes_csv: {} is absent", manifest.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("results.csv");
    let out = fsim(&[
        "batch",
        manifest.to_str().unwrap(),
        "--out",
        out_file.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&out_file).unwrap();
    assert_eq!(text.lines().count(), 25);
    assert!(text.starts_with("file,dataset,table,true_kind,decided_kind"));
}

fn assert_clean_failure(args: &[&str], needle: &str) {
    let out = fsim(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert!(
        stderr.to_lowercase().contains(&needle.to_lowercase()),
        "{args:?}: expected {needle:?} in: {stderr}"
    );
}

#[test]
fn bad_arguments_fail_cleanly() {
    let t = "tables/NU1007.tbl";
    assert_clean_failure(&["run", "--table", t, "--recording", SAMPLE], "--speed-hz");
    assert_clean_failure(
        &[
            "run",
            "--table",
            t,
            "--recording",
            "nope.wav",
            "--speed-hz",
            "3",
        ],
        "nope.wav",
    );
    assert_clean_failure(
        &[
            "run",
            "--table",
            "nope.tbl",
            "--recording",
            SAMPLE,
            "--speed-hz",
            "3",
        ],
        "cannot read table",
    );
    assert_clean_failure(
        &[
            "run",
            "--table",
            SAMPLE,
            "--recording",
            SAMPLE,
            "--speed-hz",
            "3",
        ],
        "invalid table",
    );
    assert_clean_failure(
        &[
            "run",
            "--table",
            t,
            "--recording",
            SAMPLE,
            "--speed-hz",
            "3",
            "--block",
            "0",
        ],
        "at least 1",
    );
    assert_clean_failure(
        &["run", "--table", t, "--recording", SAMPLE, "--speed-hz=-3"],
        "--speed-hz must be finite and positive",
    );
    assert_clean_failure(
        &[
            "run",
            "--table",
            t,
            "--recording",
            SAMPLE,
            "--speed-hz",
            "3",
            "--speed-rpm",
            "180",
        ],
        "cannot be used with",
    );
    assert_clean_failure(
        &[
            "run",
            "--table",
            t,
            "--recording",
            SAMPLE,
            "--speed-hz",
            "3",
            "--fault",
            "ball",
        ],
        "invalid value",
    );
    assert_clean_failure(&["batch", "no/such/manifest.csv"], "cannot read manifest");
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
        &[
            "run",
            "--table",
            "tables/NU1007.tbl",
            "--recording",
            csv.to_str().unwrap(),
            "--speed-hz",
            "3",
        ],
        "--fs-hz",
    );
}
