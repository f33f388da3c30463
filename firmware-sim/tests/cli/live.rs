//! `run --recording -` (issue 36): raw little-endian samples from stdin through the
//! estimator, one JSON line per `--every-s`; the same final estimate as `run` on the file;
//! bad input gives a clear error or the documented `input_problem`, never a hang.

use std::io::{BufRead as _, BufReader, Write as _};
use std::process::{Command, Output, Stdio};

use serde_json::Value;

use super::{fsim, recordings, root, run_args, BIN, NU1007, SAMPLE};

/// The fields that name the input, not the estimate: they differ between a file and a
/// stream of its samples (and `t_s` is the stream's own).
const NAMING: [&str; 5] = ["recording", "signal", "fs_source", "file_fs_hz", "t_s"];

/// A recording's samples (as the harness reads them) as f32le bytes.
fn f32le_of(path: &std::path::Path, signal: Option<&str>) -> Vec<u8> {
    let opts = firmware_sim::OpenOptions {
        signal: signal.map(str::to_string),
        fs_hz: None,
    };
    let (_, x) = firmware_sim::read_all(path, &opts)
        .or_else(|_| {
            firmware_sim::read_all(
                path,
                &firmware_sim::OpenOptions {
                    fs_hz: Some(1.0),
                    ..opts.clone()
                },
            )
        })
        .unwrap();
    x.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// `firmware-sim` with `args`, `input` on stdin (written from a thread, so a child that
/// stops reading cannot block the test).
fn piped(args: &[&str], input: Vec<u8>) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || {
        // A child that has ended (or closed stdin) makes this fail: that is its business.
        let _ = stdin.write_all(&input);
    });
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    out
}

/// The JSON lines of `out`'s stdout.
fn lines(out: &Output) -> Vec<Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

/// `a` and `b` are the same JSON but for `skip`, numbers equal to print precision.
fn assert_same(a: &Value, b: &Value, skip: &[&str], at: &str) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys = |m: &serde_json::Map<String, Value>| {
                let mut k: Vec<String> = m
                    .keys()
                    .filter(|k| !skip.contains(&k.as_str()))
                    .cloned()
                    .collect();
                k.sort();
                k
            };
            assert_eq!(keys(x), keys(y), "{at}: fields");
            for k in keys(x) {
                assert_same(&x[&k], &y[&k], &[], &format!("{at}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                assert_same(p, q, &[], &format!("{at}[{i}]"));
            }
        }
        (Value::Number(p), Value::Number(q)) => {
            let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
            assert!(
                p == q || (p - q).abs() <= 1e-12 * p.abs().max(q.abs()),
                "{at}: {p} != {q}"
            );
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// The stream's flags for the sample recording (20 kHz, 3 Hz, 1200 N), plus `extra`.
fn sample_stream(extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = run_args(
        NU1007,
        "-",
        &["--fs-hz", "20000", "--speed-hz", "3", "--load-n", "1200"],
    )
    .iter()
    .map(ToString::to_string)
    .collect();
    v.extend(extra.iter().map(ToString::to_string));
    v
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn the_sample_streamed_as_f32le_ends_at_the_estimate_of_run_on_the_file() {
    let bytes = f32le_of(&root().join(SAMPLE), None);
    let args = sample_stream(&["--format", "f32le", "--every-s", "2"]);
    let out = piped(&strs(&args), bytes);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got = lines(&out);
    // 10 s at one line per 2 s of stream: at the first block ends past 2, 4, 6, 8 s, and at 10.
    let t: Vec<f64> = got.iter().map(|l| l["t_s"].as_f64().unwrap()).collect();
    assert_eq!(t.len(), 5, "{t:?}");
    assert!(t.windows(2).all(|w| w[0] < w[1]), "{t:?}");
    assert!(
        (t[0] - 2.0).abs() < 0.05 && (t[4] - 10.0).abs() < 1e-9,
        "{t:?}"
    );
    let file = fsim(&run_args(
        NU1007,
        SAMPLE,
        &["--speed-hz", "3", "--load-n", "1200", "--json"],
    ));
    let file: Value = serde_json::from_slice(&file.stdout).unwrap();
    let last = got.last().unwrap();
    assert_same(last, &file, &NAMING, "final line");
    assert_eq!(last["status"], "ok");
    assert_eq!(
        (last["recording"].as_str(), last["fs_source"].as_str()),
        (Some("-"), Some("given"))
    );
    // Every line has --json's fields.
    for l in &got {
        assert_same(
            &Value::Array(
                l.as_object()
                    .unwrap()
                    .keys()
                    .filter(|k| *k != "t_s")
                    .map(|k| Value::from(k.as_str()))
                    .collect(),
            ),
            &Value::Array(
                file.as_object()
                    .unwrap()
                    .keys()
                    .map(|k| Value::from(k.as_str()))
                    .collect(),
            ),
            &[],
            "fields",
        );
    }
}

#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings (see recordings() in main.rs)"
)]
fn a_shared_recording_streamed_ends_at_the_estimate_of_run_on_the_file() {
    // HIT-SM outer 2.05 mm at 900 rpm, 51.2 kHz: sized by the table (README).
    let file = recordings("a_shared_recording_streamed_ends_at_the_estimate_of_run_on_the_file")
        .join("hitsm-sq/OR5_900.mat");
    let file_s = file.to_str().unwrap();
    let flags = [
        "--fs-hz",
        "51200",
        "--speed-rpm",
        "900",
        "--refine-speed",
        "--load-range-n",
        "20..200",
    ];
    let mut args = run_args("tables/HIT-SM.tbl", file_s, &flags);
    args.extend(["--signal", "z15_1", "--json"]);
    let on_file = fsim(&args);
    assert!(on_file.status.code().is_some_and(|c| c < 2), "{on_file:?}");
    let on_file: Value = serde_json::from_slice(&on_file.stdout).unwrap();
    let mut args = run_args("tables/HIT-SM.tbl", "-", &flags);
    args.extend(["--format", "f32le"]);
    let out = piped(&args, f32le_of(&file, Some("z15_1")));
    assert!(
        out.status.code().is_some_and(|c| c < 2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got = lines(&out);
    assert_eq!(got.len(), 6, "5.12 s: lines at 1..5 s and the end");
    assert_same(got.last().unwrap(), &on_file, &NAMING, "final line");
    assert_eq!(on_file["status"], "ok", "{on_file}");
}

#[test]
fn a_closed_stdout_ends_the_stream_cleanly() {
    // 10 s of samples, a line every 0.1 s; the reader takes one line and goes.
    let bytes = f32le_of(&root().join(SAMPLE), None);
    let args = sample_stream(&["--format", "f32le", "--every-s", "0.1"]);
    let mut child = Command::new(BIN)
        .args(strs(&args))
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || {
        let _ = stdin.write_all(&bytes);
    });
    let mut first = String::new();
    {
        let mut out = BufReader::new(child.stdout.take().unwrap());
        out.read_line(&mut first).unwrap();
    } // stdout closed here
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    let v: Value = serde_json::from_str(&first).unwrap();
    assert!(v["t_s"].as_f64().unwrap() > 0.0);
    // Ended by the closed pipe, before the 10 s: exit 1 (no size yet), no error, no panic.
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_trailing_partial_sample_is_an_error_after_the_last_line() {
    let mut bytes = f32le_of(&root().join(SAMPLE), None);
    bytes.truncate(4 * 40_000 + 3); // 2 s and 3 bytes
    let out = piped(&strs(&sample_stream(&["--format", "f32le"])), bytes);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("stdin (raw samples)")
            && stderr.contains("3 trailing bytes after 40000 whole frames")
            && stderr.contains("f32le samples are 4 bytes"),
        "{stderr}"
    );
    // Nothing is lost: the whole frames' estimate is the last line.
    let got = lines(&out);
    let last = got.last().unwrap();
    assert_eq!(last["samples"], 40_000, "{last}");
    assert_eq!(last["t_s"].as_f64(), Some(2.0));
    // Two channels, a stream cut inside a frame: the frame's error.
    let out = piped(
        &strs(&sample_stream(&[
            "--format",
            "s16le",
            "--channels",
            "2",
            "--channel",
            "1",
        ])),
        vec![0; 4 * 100 + 2],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("ends inside a frame") && stderr.contains("2 channels"),
        "{stderr}"
    );
}

#[test]
fn nan_samples_give_the_input_problem_and_a_wrong_format_no_size() {
    // 5 s of the sample, then 1 s of NaN: the estimator's non_finite check.
    let mut bytes = f32le_of(&root().join(SAMPLE), None);
    bytes.truncate(4 * 100_000);
    bytes.extend(std::iter::repeat_n(f32::NAN.to_le_bytes(), 20_000).flatten());
    let out = piped(&strs(&sample_stream(&["--format", "f32le"])), bytes.clone());
    assert_eq!(out.status.code(), Some(1));
    let last = lines(&out).pop().unwrap();
    assert_eq!(
        (last["status"].as_str(), last["input_problem"].as_str()),
        (Some("input_problem"), Some("non_finite")),
        "{last}"
    );
    assert_eq!(last["nonfinite_samples"], 20_000);
    // The sample's f32le bytes read as s16le: a stream, but no fault in it, never a size.
    let bytes = f32le_of(&root().join(SAMPLE), None);
    let out = piped(
        &strs(&sample_stream(&["--format", "s16le", "--every-s", "100"])),
        bytes,
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let last = lines(&out).pop().unwrap();
    assert_ne!(last["status"], "ok", "{last}");
    assert!(last["size_mm"].is_null());
}

#[test]
fn stream_flags_are_checked() {
    let fail = |args: &[&str], needle: &str| {
        let out = piped(args, vec![0; 64]);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    };
    let no_format = sample_stream(&[]);
    fail(&strs(&no_format), "needs --format");
    fail(
        &run_args(NU1007, "-", &["--format", "f32le", "--speed-hz", "3"]),
        "needs --fs-hz",
    );
    fail(
        &run_args(NU1007, SAMPLE, &["--format", "f32le", "--speed-hz", "3"]),
        "--format is for a raw stream",
    );
    fail(
        &strs(&sample_stream(&["--format", "f32le", "--channel", "1"])),
        "--channel must be below --channels",
    );
    fail(
        &strs(&sample_stream(&["--format", "f32le", "--every-s", "0"])),
        "--every-s must be positive",
    );
    fail(
        &strs(&sample_stream(&["--format", "f32le", "--plot", "x"])),
        "--plot needs a recording file",
    );
    fail(
        &run_args(NU1007, "-", &["--format", "f32le", "--fs-hz", "20000"]),
        "the shaft speed is unknown",
    );
}
