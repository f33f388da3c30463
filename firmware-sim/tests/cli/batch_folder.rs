//! `batch` on a folder or a glob (issue 36): one row per recording file, its conditions from
//! its sidecar `<file>.json` or from the flags.

use serde_json::Value;

use super::{fsim, root, NU1007, SAMPLE};

/// `batch <what> --out r.json`, plus `extra`: the exit code, stderr and the JSON.
fn batch_json(what: &str, extra: &[&str], out: &std::path::Path) -> (Option<i32>, String, Value) {
    let mut args = vec!["batch", what, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = fsim(&args);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    let v = std::fs::read_to_string(out)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    (o.status.code(), stderr, v)
}

#[test]
fn a_folder_runs_every_recording_with_its_sidecar_or_the_flags() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for name in ["a.wav", "b.wav"] {
        std::fs::copy(root().join(SAMPLE), d.join(name)).unwrap();
    }
    std::fs::write(d.join("notes.txt"), "not a recording").unwrap();
    // b's own load; a has none: the flags give the speed, the load stays unknown.
    std::fs::write(
        d.join("b.wav.json"),
        r#"{"radial_load_n": 1200, "fault": "outer", "size_mm": 0.62, "dataset": "rig"}"#,
    )
    .unwrap();
    let table = root().join(NU1007);
    let flags = [
        "--table",
        table.to_str().unwrap(),
        "--speed-hz",
        "3",
        "--quiet",
    ];
    let out = d.join("r.json");
    let (code, stderr, v) = batch_json(d.to_str().unwrap(), &flags, &out);
    assert_eq!(code, Some(0), "{stderr}");
    let rows = v["rows"].as_array().unwrap();
    let files: Vec<&str> = rows.iter().map(|r| r["file"].as_str().unwrap()).collect();
    assert_eq!(files, ["a.wav", "b.wav"]);
    assert_eq!(rows[0]["load_source"], "unknown: rig load from table");
    assert_eq!(rows[1]["load_source"], "given");
    assert_eq!(rows[1]["load_n"].as_f64(), Some(1200.0));
    assert_eq!(
        (rows[1]["status"].as_str(), rows[1]["dataset"].as_str()),
        (Some("ok"), Some("rig"))
    );
    // The size is the one `run` gives on the file at 3 Hz and 1200 N (README: 0.617 mm).
    let size = rows[1]["size_mm"].as_f64().unwrap();
    assert!((size - 0.617).abs() < 0.0005, "{size}");
    assert!(rows[1]["size_error_pct"].is_number());
    // A glob: the matching files only (the sidecar still applies).
    let glob = d.join("b*.wav");
    let (code, stderr, v) = batch_json(glob.to_str().unwrap(), &flags, &d.join("g.json"));
    assert_eq!(code, Some(0), "{stderr}");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["load_source"], "given");
}

#[test]
fn a_folder_without_recordings_or_with_a_bad_sidecar_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let table = root().join(NU1007);
    let flags = ["--table", table.to_str().unwrap(), "--speed-hz", "3"];
    let (code, stderr, _) =
        batch_json(d.join("*.wav").to_str().unwrap(), &flags, &d.join("r.json"));
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains("no recordings (.wav, .csv, .npy, .mat) in"),
        "{stderr}"
    );
    std::fs::copy(root().join(SAMPLE), d.join("a.wav")).unwrap();
    std::fs::write(d.join("a.wav.json"), r#"{"speed": 3}"#).unwrap();
    let (code, stderr, _) = batch_json(d.to_str().unwrap(), &flags, &d.join("r.json"));
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains("a.wav.json") && stderr.contains("\"speed\" is not a manifest column"),
        "{stderr}"
    );
}
