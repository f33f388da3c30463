//! The `table-gen` command line: JSON output, bad arguments, and reproducible table builds.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_table-gen"));
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."));
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("table-gen-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn simulate_json_has_the_documented_fields() {
    let out = run(&[
        "simulate",
        "--fault",
        "outer",
        "--size-mm",
        "0.48",
        "--load-n",
        "1000",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "bpfo_hz",
        "bpfi_hz",
        "ftf_hz",
        "bsf_hz",
        "surface_speed_m_s",
        "interval_s",
        "static_compression_m",
    ] {
        assert!(v[k].is_number(), "{k} missing in {v}");
    }
    for e in ["enter", "lose", "regain", "leave"] {
        assert!(v["events_s"][e].is_number(), "event {e}");
    }
    let t = v["interval_s"].as_f64().unwrap();
    assert!((t - 0.73e-3).abs() < 0.03e-3, "{t}");
    assert!(
        v.get("dominant_frequency_hz").is_none(),
        "a 9 ms window has no spectrum"
    );
}

#[test]
fn simulate_json_null_events_when_the_roller_never_unloads() {
    let out = run(&["simulate", "--size-mm", "0.2", "--load-n", "2000", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["interval_s"].is_null());
    assert!(v["events_s"]["lose"].is_null() && v["events_s"]["regain"].is_null());
    assert!(v["events_s"]["enter"].is_number());
}

#[test]
fn simulate_full_record_reports_the_dominant_frequency_and_writes_signals() {
    let d = tmp("rec");
    for ext in ["wav", "csv", "npy"] {
        let f = d.join(format!("seat.{ext}"));
        let out = run(&[
            "simulate",
            "--duration-s",
            "0.2",
            "--json",
            "--noise-snr-db",
            "10",
            "--out",
            f.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let f_hz = v["dominant_frequency_hz"].as_f64().unwrap();
        assert!((2700.0..2900.0).contains(&f_hz), "{f_hz}");
        assert!(std::fs::metadata(&f).unwrap().len() > 1000);
    }
    let r = hound::WavReader::open(d.join("seat.wav")).unwrap();
    assert_eq!(r.spec().sample_rate, 20_000);
    assert_eq!(r.len(), 4000);
}

/// Each bad argument exits with clap's usage code (2) when it does not parse, or the
/// tool's error code (1) when it parses but is out of range; either way stderr names the
/// argument or its value, and nothing panics.
#[test]
fn bad_arguments_fail_cleanly() {
    // (arguments, exit code, what stderr must contain)
    let rows: [(&[&str], i32, &[&str]); 18] = [
        (
            &["simulate", "--size-mm", "-1"],
            1,
            &["fault size", "-1 mm"],
        ),
        (
            &["simulate", "--size-mm", "20"],
            1,
            &["fault size", "20.000 mm"],
        ),
        (&["simulate", "--load-n", "nan"], 1, &["load", "NaN"]),
        (&["simulate", "--load-n", "0"], 1, &["load", "got 0"]),
        (
            &["simulate", "--speed-hz", "-4"],
            1,
            &["shaft speed", "-4 Hz"],
        ),
        (&["simulate", "--fault", "cage"], 2, &["'cage'", "--fault"]),
        (
            &["simulate", "--bearing", "tables/none.toml"],
            1,
            &["tables/none.toml", "No such file"],
        ),
        (&["simulate", "--dt-s", "1"], 1, &["step", "got 1"]),
        (&["simulate", "--fs-hz", "0"], 1, &["sample rate", "0 Hz"]),
        (
            &["simulate", "--out", "/tmp/x.xyz"],
            1,
            &["/tmp/x.xyz", ".xyz"],
        ),
        (
            &[
                "simulate",
                "--excitation",
                "half-sine",
                "--half-sine-amplitude-um",
                "-3",
            ],
            1,
            &["amplitude", "-3 µm"],
        ),
        (
            &["build", "tables/none.toml"],
            1,
            &[
                "table-gen: error: building the table for tables/none.toml",
                "\n  caused by: ",
            ],
        ),
        (&["inspect", "tables/none.tbl"], 1, &["tables/none.tbl"]),
        // --shard and --fault are parsed by clap: usage errors, with the reason.
        (
            &["build", "tables/MFPT.toml", "--shard", "5/4"],
            2,
            &["'5/4'", "--shard", "need 1 <= K <= N, got 5/4"],
        ),
        (
            &["build", "tables/MFPT.toml", "--shard", "2"],
            2,
            &["--shard", "expected K/N"],
        ),
        (
            &[
                "inspect",
                "tables/MFPT.tbl",
                "--size-mm",
                "1",
                "--load-n",
                "100",
                "--speed-hz",
                "20",
                "--fault",
                "ball",
            ],
            2,
            &["'ball'", "--fault", "outer, inner"],
        ),
        (
            &[
                "plot",
                "tables/MFPT.tbl",
                "--out",
                "/tmp/x.png",
                "--fault",
                "cage",
            ],
            2,
            &["'cage'", "--fault"],
        ),
        (&["frobnicate"], 2, &["unrecognized subcommand"]),
    ];
    for (args, code, names) in rows {
        let out = run(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        for n in names {
            assert!(
                err.contains(n),
                "{args:?}: stderr does not name {n:?}: {err}"
            );
        }
    }
}

#[test]
fn inspect_rejects_a_corrupt_table_with_the_readers_error() {
    let d = tmp("corrupt");
    let mut bytes =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/MFPT.tbl")).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x10;
    let f = d.join("bad.tbl");
    std::fs::write(&f, &bytes).unwrap();
    let out = run(&["inspect", f.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.to_lowercase().contains("crc"), "{err}");
    let ok = run(&["inspect", "tables/MFPT.tbl", "--json"]);
    assert!(ok.status.success());
    let v: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(v["bearing"], "MFPT");
}

#[test]
fn builds_are_identical_across_threads_and_shards() {
    let d = tmp("build");
    let b = "tables/MFPT.toml";
    let one = d.join("one");
    let two = d.join("two");
    let sh = d.join("sh");
    for (dir, threads) in [(&one, "1"), (&two, "2")] {
        let out = run(&[
            "build",
            b,
            "--quiet",
            "--threads",
            threads,
            "--out-dir",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for k in ["1/3", "2/3", "3/3"] {
        let out = run(&[
            "build",
            b,
            "--quiet",
            "--shard",
            k,
            "--out-dir",
            sh.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let merged = sh.join("MFPT.tbl");
    let mut args = vec!["merge", "--bearing", b, "--out", merged.to_str().unwrap()];
    let shards: Vec<String> = (1..=3)
        .rev()
        .map(|k| {
            sh.join(format!("MFPT.shard-{k}-of-3"))
                .display()
                .to_string()
        })
        .collect();
    args.extend(shards.iter().map(String::as_str));
    let out = run(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let a = std::fs::read(one.join("MFPT.tbl")).unwrap();
    assert_eq!(
        a,
        std::fs::read(two.join("MFPT.tbl")).unwrap(),
        "thread count changed the bytes"
    );
    assert_eq!(
        a,
        std::fs::read(&merged).unwrap(),
        "merged shards differ from a full build"
    );
    let committed =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/MFPT.tbl")).unwrap();
    assert_eq!(a, committed, "the committed MFPT table is stale");
    // A missing shard is an error, not a short table.
    let out = run(&[
        "merge",
        "--bearing",
        b,
        "--out",
        merged.to_str().unwrap(),
        &shards[0],
        &shards[1],
    ]);
    assert!(!out.status.success());
}

#[test]
fn simulate_fault_depth_overrides_the_definition_and_reports_bottoming() {
    let at = |depth: &str| {
        let out = run(&[
            "simulate",
            "--bearing",
            "tables/HIT-SM.toml",
            "--size-mm",
            "3.3",
            "--load-n",
            "50",
            "--speed-hz",
            "10",
            "--dt-s",
            "1e-6",
            "--fault-depth-mm",
            depth,
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let (shallow, deep) = (at("0.1"), at("1"));
    assert_eq!(shallow["fault_depth_m"].as_f64(), Some(1e-4));
    assert_eq!(shallow["bottoms_out"], true);
    assert_eq!(deep["bottoms_out"], false);
    let p = deep["pivot_path_depth_m"].as_f64().unwrap();
    assert!((p - 300.6e-6).abs() < 1e-6, "{p}");
    // docs/fault-depth.md: the interval does not depend on a depth the ball cannot feel.
    assert_eq!(shallow["interval_s"], deep["interval_s"]);
    let bad = run(&["simulate", "--fault-depth-mm", "0"]);
    assert!(!bad.status.success());
}

#[test]
fn inspect_looks_the_table_up() {
    let out = run(&[
        "inspect",
        "tables/HIT-SM.tbl",
        "--json",
        "--fault",
        "outer",
        "--size-mm",
        "3.28,0.1",
        "--load-n",
        "50",
        "--speed-hz",
        "10",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let l = v["lookups"].as_array().unwrap();
    assert_eq!(l.len(), 2);
    // What the reader itself gives (the interval × the raceway surface speed), and a few
    // tenths of a mm short of the 3.28 mm fault at 50 N (the offset).
    let e = l[0]["effective_arc_mm"].as_f64().unwrap();
    let bytes =
        std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../tables/HIT-SM.tbl")).unwrap();
    let table = estimator_core::table::Table::from_bytes(&bytes).unwrap();
    let t = table
        .interval_s(estimator_core::table::FaultKind::Outer, 50.0, 10.0, 3.28e-3)
        .unwrap();
    let want = t * table.geometry().surface_speed_m_s(10.0) * 1e3;
    assert!((e - want).abs() < 1e-6, "{e} vs {want}");
    assert!(e > 2.7 && e < 3.2, "{e}");
    assert!(l[1]["interval_s"].is_null() && l[1]["error"].is_string());
    let out = run(&["inspect", "tables/HIT-SM.tbl", "--size-mm", "1"]);
    assert!(!out.status.success(), "--size-mm without --load-n");
}

/// README's figures for the `6205-pump` of "A table for your bearing" (`table-gen new 6205
/// --name 6205-pump --load-n 200..5000 --speed-hz 1..30 --size-mm 0.2..5`), each at its stated
/// precision (half a unit of its last digit): the seat and the damping move the interval by at
/// most 1.9 % (the largest at 30 Hz), the rotor's mass by 10 % and its stiffness by 24 %, the
/// clearance group by 36-62 %, these three at 0.65 mm, 200 N and 1 Hz.
#[test]
fn new_prints_the_readmes_sensitivity_figures_for_the_pump() {
    let dir = tmp("pump-sensitivity");
    let def = dir.join("6205-pump.toml");
    let out = run(&[
        "new",
        "6205",
        "--name",
        "6205-pump",
        "--load-n",
        "200..5000",
        "--speed-hz",
        "1..30",
        "--size-mm",
        "0.2..5",
        "--out",
        def.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&def).unwrap();
    // `#   rotor mass x2               10.38 % (at outer 0.65 mm, 200 N, 1 Hz)`
    let rows: Vec<(String, f64, String)> = text
        .lines()
        .skip_while(|l| !l.starts_with("# Sensitivity"))
        .skip(2)
        .take_while(|l| l.starts_with("#   "))
        .map(|l| {
            let (head, at) = l.split_once(" % (at ").unwrap_or_else(|| panic!("{l}"));
            let (change, pct) = head[4..].trim_end().rsplit_once(' ').unwrap();
            let pct: f64 = pct.trim().parse().unwrap_or_else(|_| panic!("{l}"));
            (change.trim().to_string(), pct, at.to_string())
        })
        .collect();
    assert_eq!(rows.len(), 14 + 3, "{text}");
    let of = |what: &[&str]| -> Vec<&(String, f64, String)> {
        rows.iter()
            .filter(|(c, _, _)| what.iter().any(|w| c.starts_with(w)))
            .collect()
    };
    let max = |r: &[&(String, f64, String)]| r.iter().map(|x| x.1).fold(f64::MIN, f64::max);
    let min = |r: &[&(String, f64, String)]| r.iter().map(|x| x.1).fold(f64::MAX, f64::min);
    let stated = |what: &str, got: f64, readme: f64, half_unit: f64| {
        assert!(
            (got - readme).abs() <= half_unit,
            "{what}: {got} %, README.md states {readme} %\n{text}"
        );
    };
    let seat_and_damping = of(&["seat ", "rotor damping", "bearing damping"]);
    assert_eq!(seat_and_damping.len(), 10, "{rows:#?}");
    stated("seat and damping", max(&seat_and_damping), 1.9, 0.05);
    let mass = of(&["rotor mass"]);
    let stiffness = of(&["rotor stiffness"]);
    let clearance = of(&["clearance "]);
    assert_eq!((mass.len(), stiffness.len(), clearance.len()), (2, 2, 3));
    stated("rotor mass", max(&mass), 10.0, 0.5);
    stated("rotor stiffness", max(&stiffness), 24.0, 0.5);
    stated("clearance, least", min(&clearance), 36.0, 0.5);
    stated("clearance, most", max(&clearance), 62.0, 0.5);
    // Where: the largest of each of the three at 0.65 mm, 200 N and 1 Hz; the seat's at 30 Hz.
    for group in [&mass, &stiffness, &clearance] {
        let top = group.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert!(top.2.contains("0.65 mm, 200 N, 1 Hz"), "{top:?}");
    }
    let top = seat_and_damping
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(top.2.contains("30 Hz"), "{top:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
