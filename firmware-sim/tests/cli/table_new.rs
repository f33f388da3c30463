//! `table-gen new` end to end (issue 23's done-when): a definition from the catalogue, `build`
//! of it, and recordings simulated for it (`simulate --bearing`) at off-grid sizes, loads and
//! speeds, sized within 3 % by the firmware-sim replay (`firmware_sim::run::run`, what
//! `firmware-sim run` calls), for a ball and a roller bearing; and the CLI's refusals.

use std::path::{Path, PathBuf};
use std::process::Output;

use super::tgen;

use firmware_sim::run::{run, RunOptions};

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("table-gen-new-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `new` then `build`: the definition and table paths.
fn new_and_build(dir: &Path, designation: &str, name: &str) -> (PathBuf, PathBuf) {
    let def = dir.join(format!("{name}.toml"));
    let d = def.to_str().unwrap();
    ok(&tgen(&[
        "new",
        designation,
        "--name",
        name,
        "--load-n",
        "200..5000",
        "--speed-hz",
        "1..30",
        "--size-mm",
        "0.2..5",
        "--out",
        d,
    ]));
    // The definition says which unknowns matter: every rig parameter halved and doubled and
    // the other clearance groups, each with the interval's largest change.
    let text = std::fs::read_to_string(&def).unwrap();
    let sens: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("# Sensitivity"))
        .skip(2)
        .take_while(|l| l.starts_with("#   "))
        .collect();
    assert_eq!(sens.len(), 14 + 3, "{text}");
    for what in [
        "rotor mass x0.5",
        "seat stiffness x2",
        "bearing damping x2",
        "clearance C3",
    ] {
        assert!(
            sens.iter().any(|l| l.contains(what) && l.contains(" %")),
            "{what}: {sens:#?}"
        );
    }
    ok(&tgen(&["build", d, "--quiet"]));
    let tbl = dir.join(format!("{name}.tbl"));
    assert!(tbl.exists());
    (def, tbl)
}

/// (fault, size mm, load N, speed Hz, duration s, sampling rate Hz)
type Case = (&'static str, f64, f64, f64, f64, f64);

/// Each case simulated and replayed: every one sized `ok` in kind within 3 %; returns each
/// case's (relative size error, capture cell in samples).
fn size_each(dir: &Path, def: &Path, tbl: &Path, cases: &[Case]) -> Vec<(f64, u32)> {
    let mut failures = Vec::new();
    let mut measured = Vec::new();
    for (i, &(fault, size, load, speed, secs, fs)) in cases.iter().enumerate() {
        let rec = dir.join(format!("rec{i}.wav"));
        let a = |v: f64| v.to_string();
        ok(&tgen(&[
            "simulate",
            "--bearing",
            def.to_str().unwrap(),
            "--fault",
            fault,
            "--size-mm",
            &a(size),
            "--load-n",
            &a(load),
            "--speed-hz",
            &a(speed),
            "--duration-s",
            &a(secs),
            "--fs-hz",
            &a(fs),
            "--out",
            rec.to_str().unwrap(),
        ]));
        let mut o = RunOptions::new(tbl, &rec);
        o.speed_hz = Some(speed);
        o.load_n = Some(load);
        let out = run(&o).unwrap();
        let got = out.report.size_mm;
        let err = got.map(|g| (g - size) / size);
        eprintln!("{fault} {size} mm {load} N {speed} Hz at {fs} Hz: {got:?} mm ({err:?})");
        measured.push((err.unwrap_or(f64::NAN), out.report.capture_cell_samples));
        if !(out.report.fault_kind.as_str() == fault && err.is_some_and(|e| e.abs() <= 0.03)) {
            failures.push(format!(
                "{fault} {size} mm {load} N {speed} Hz: {} {:?} mm",
                out.report.fault_kind.as_str(),
                got
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    measured
}

#[test]
fn new_ball_bearing_builds_and_sizes_within_3_percent() {
    let dir = tmp("ball");
    let (def, tbl) = new_and_build(&dir, "6205", "6205-pump");
    let text = std::fs::read_to_string(&def).unwrap();
    for s in [
        "ISO 5753-1",
        "group CN",
        "Hertz",
        "docs/fault-depth.md",
        "s^3",
    ] {
        assert!(text.contains(s), "{s} missing:\n{text}");
    }
    // At the CWRU rate (48 kHz) across the speed range, 1 Hz to 29 Hz (at the slow end the
    // intervals, up to 0.1 s, are longer than the full-rate capture holds: a long capture),
    // and at 2.7 Hz at 20 kHz.
    let measured = size_each(
        &dir,
        &def,
        &tbl,
        &[
            ("outer", 4.1, 900.0, 1.0, 20.0, 48_000.0),
            ("inner", 3.3, 1500.0, 1.0, 30.0, 48_000.0),
            ("outer", 1.37, 1730.0, 13.3, 4.0, 48_000.0),
            ("inner", 0.83, 640.0, 23.7, 3.0, 48_000.0),
            ("outer", 1.87, 2300.0, 29.1, 2.0, 48_000.0),
            ("outer", 2.6, 3100.0, 2.7, 12.0, 20_000.0),
        ],
    );
    // The README's figure: at 1 Hz and 48 kHz a long capture in cells of 10 samples, sized
    // within 0.5 % (docs/design.md, "Long intervals": +0.01 % and +0.43 %).
    for &(err, cell) in &measured[..2] {
        assert_eq!(cell, 10, "{measured:?}");
        assert!(err.abs() <= 0.005, "{measured:?}");
    }
}

#[test]
fn new_roller_bearing_builds_and_sizes_within_3_percent() {
    let dir = tmp("roller");
    let (def, tbl) = new_and_build(&dir, "NU1007", "NU1007-pump");
    let text = std::fs::read_to_string(&def).unwrap();
    assert!(text.contains("Palmgren") && text.contains("roller_length_mm = 10"));
    // 20 kHz (the paper's rate) from 1 Hz (a long capture) to 12 Hz; at 48 kHz from 1 Hz to
    // 29 Hz (at 20 kHz the band the estimator picks cannot time a 1.2 ms crossing:
    // `band_limited`).
    size_each(
        &dir,
        &def,
        &tbl,
        &[
            ("outer", 3.7, 1200.0, 1.0, 20.0, 20_000.0),
            ("inner", 0.97, 900.0, 1.4, 20.0, 20_000.0),
            ("outer", 0.77, 1730.0, 3.3, 8.0, 20_000.0),
            ("outer", 1.13, 2100.0, 11.7, 3.0, 20_000.0),
            ("outer", 3.7, 1200.0, 1.0, 20.0, 48_000.0),
            ("inner", 1.1, 900.0, 1.0, 30.0, 48_000.0),
            ("inner", 2.3, 3700.0, 25.3, 2.0, 48_000.0),
            ("outer", 1.6, 2800.0, 29.3, 2.0, 48_000.0),
        ],
    );
}

#[test]
fn new_refuses_with_the_reason() {
    let dir = tmp("refuse");
    let out = dir.join("x.toml");
    let o = out.to_str().unwrap();
    let base = [
        "--load-n",
        "200..5000",
        "--speed-hz",
        "1..30",
        "--size-mm",
        "0.2..5",
    ];
    let with = |pre: &[&str], post: &[&str]| -> Output {
        let mut a: Vec<&str> = vec!["new"];
        a.extend_from_slice(pre);
        a.extend_from_slice(&base);
        a.extend_from_slice(post);
        tgen(&a)
    };
    // (exit code, stderr must contain)
    let rows: Vec<(Output, i32, &str)> = vec![
        (with(&["6206"], &["--out", o]), 1, "not in the catalogue"),
        (
            with(&["ZA-2115"], &["--clearance-um", "10", "--out", o]),
            1,
            "--roller-length-mm",
        ),
        (with(&["MFPT-NICE"], &["--out", o]), 1, "--bore-mm"),
        (with(&["6205", "--clearance", "C9"], &["--out", o]), 2, "C9"),
        (
            tgen(&[
                "new",
                "6205",
                "--load-n",
                "5000..200",
                "--speed-hz",
                "1..30",
                "--size-mm",
                "0.2..5",
            ]),
            2,
            "need LOW < HIGH",
        ),
        (
            tgen(&[
                "new",
                "6205",
                "--load-n",
                "200..5000",
                "--speed-hz",
                "1..30",
                "--size-mm",
                "0.2..9",
            ]),
            1,
            "--size-mm",
        ),
        (with(&["--element", "ball"], &["--out", o]), 2, "--elements"),
    ];
    for (i, (r, code, why)) in rows.iter().enumerate() {
        let e = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(*code), "row {i}: {e}");
        assert!(e.contains(why), "row {i}: {e}");
    }
    // By flags, then refused again without --force.
    let flags = [
        "--name",
        "custom",
        "--element",
        "ball",
        "--elements",
        "9",
        "--element-diameter-mm",
        "9.525",
        "--pitch-diameter-mm",
        "46.5",
        "--bore-mm",
        "30",
        "--clearance",
        "C3",
        "--out",
        o,
    ];
    ok(&with(&[], &flags));
    let again = with(&[], &flags);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let mut forced = flags.to_vec();
    forced.push("--force");
    ok(&with(&[], &forced));
    let text = std::fs::read_to_string(&out).unwrap();
    // C3, bore 24-30 mm: 13-28 um total, so 10.25 um in the model's convention.
    assert!(text.contains("clearance_um = 10.25"), "{text}");
    assert!(text.contains("given by flags"));
}
