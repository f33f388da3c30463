//! The sampling rate given against the one the file states (issue 35): a conflict is an error
//! naming both rates unless `--fs-hz-override`; the report says which rate was used and where
//! it came from.

use serde_json::Value;

use super::{fsim, run_args, NU1007, SAMPLE};

/// `run --json` on the sample (its WAV header: 20 000 Hz) at its speed and load, plus `extra`.
fn sample(extra: &[&str]) -> std::process::Output {
    let mut args = run_args(
        NU1007,
        SAMPLE,
        &["--speed-hz", "3", "--load-n", "1200", "--json"],
    );
    args.extend_from_slice(extra);
    fsim(&args)
}

fn json(o: &std::process::Output) -> Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stderr)))
}

#[test]
fn a_rate_that_contradicts_the_wav_header_is_an_error_naming_both() {
    let o = sample(&["--fs-hz", "48000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("--fs-hz 48000 Hz")
            && stderr.contains("header says 20000 Hz")
            && stderr.contains("--fs-hz-override"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    // --fs-hz-override without --fs-hz is a usage error.
    let o = sample(&["--fs-hz-override"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_report_says_which_rate_was_used_and_where_it_came_from() {
    // The header's.
    let v = json(&sample(&[]));
    assert_eq!(
        (v["fs_hz"].as_f64(), v["fs_source"].as_str()),
        (Some(20000.0), Some("file"))
    );
    assert_eq!(v["file_fs_hz"].as_f64(), Some(20000.0));
    // The same rate given: still the file's, the same estimate.
    let same = json(&sample(&["--fs-hz", "20000"]));
    assert_eq!(same["fs_source"], "file");
    assert_eq!(same["size_mm"], v["size_mm"]);
    // Overridden: the flag's, with the header's beside it, and the time base follows it.
    let o = sample(&["--fs-hz", "48000", "--fs-hz-override"]);
    assert!(o.status.code().is_some_and(|c| c < 2), "{o:?}");
    let w = json(&o);
    assert_eq!(w["fs_hz"].as_f64(), Some(48000.0));
    assert_eq!(w["fs_source"], "given, overriding the file's");
    assert_eq!(w["file_fs_hz"].as_f64(), Some(20000.0));
    assert_ne!(w["bpfo_hz"], Value::Null);
    // The text report says it on its input line.
    let mut args = run_args(
        NU1007,
        SAMPLE,
        &["--speed-hz", "3", "--fs-hz", "48000", "--fs-hz-override"],
    );
    args.push("--load-n");
    args.push("1200");
    let text = String::from_utf8_lossy(&fsim(&args).stdout).into_owned();
    assert!(
        text.contains("fs 48000 Hz (given, overriding the file's 20000 Hz)"),
        "{text}"
    );
    let plain = fsim(&run_args(NU1007, SAMPLE, &["--speed-hz", "3"]));
    let text = String::from_utf8_lossy(&plain.stdout);
    assert!(text.contains("fs 20000 Hz (file)"), "{text}");
}

#[test]
fn a_manifest_rate_that_contradicts_the_file_fails_its_row_naming_both() {
    let dir = tempfile::tempdir().unwrap();
    let root = super::root();
    let m = dir.path().join("m.csv");
    std::fs::write(
        &m,
        format!(
            "path,table,fs_hz,speed_hz,radial_load_n\n{0},{1},48000,3,1200\n{0},{1},,3,1200\n",
            root.join(SAMPLE).display(),
            root.join(NU1007).display()
        ),
    )
    .unwrap();
    let out = dir.path().join("r.json");
    let o = fsim(&["batch", m.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let rows = v["rows"].as_array().unwrap();
    let e = rows[0]["error"].as_str().unwrap();
    assert!(
        e.contains("fs_hz column says 48000 Hz") && e.contains("header says 20000 Hz"),
        "{e}"
    );
    assert_eq!(rows[1]["status"], "ok");
    assert_eq!(rows[1]["fs_hz"].as_f64(), Some(20000.0));
}
