//! The model-recording accuracy suite, printed per table and per case.
//!
//! * Every shipped table, or one: `cargo run --release -p spallgauge-tests --example
//!   model_accuracy [TABLE|all] [SEED]`.
//! * Any table and its definition (one `table-gen new` wrote): `... --example model_accuracy
//!   -- --definition my.toml --table my.tbl --fs-hz 48000 [--speed-hz 13] [--seed 5000]
//!   [--duration-s 16]`
//!   (loads, sizes and the seat mode from the table and the definition,
//!   `Bench::for_definition`).
//! * `--timing-apart` (either form): each capture timed in a timing band apart from the
//!   demodulation band, band-passed after capture (`Config::timing_band`'s `Auto`, an
//!   estimator with a raw ring; docs/design.md, "Detection and timing apart").
#![allow(clippy::unwrap_used)]

use spallgauge_tests::model_suite::{benches, run_bench_in, Bench};

/// The benches asked for, and the seed.
fn benches_asked(args: &[String]) -> Result<(Vec<Bench>, u64), String> {
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let number = |name: &str| -> Result<Option<f64>, String> {
        flag(name)
            .map(|v| v.parse::<f64>().map_err(|e| format!("{name} {v:?}: {e}")))
            .transpose()
    };
    if let Some(def) = flag("--definition") {
        let table = flag("--table").ok_or("--definition needs --table")?;
        let fs_hz = number("--fs-hz")?.ok_or("--definition needs --fs-hz")?;
        let bench = Bench::for_definition(
            std::path::Path::new(&def),
            std::path::Path::new(&table),
            fs_hz,
            number("--speed-hz")?,
        )?;
        let seed = number("--seed")?.map_or(1000, |s| s as u64);
        return Ok((vec![bench], seed));
    }
    let args: Vec<String> = args
        .iter()
        .filter(|a| a.as_str() != "--timing-apart")
        .cloned()
        .collect();
    let only = args.get(1).cloned();
    let seed = args.get(2).map_or(Ok(1000), |s| {
        s.parse().map_err(|e| format!("seed {s:?}: {e}"))
    })?;
    let all = benches()
        .into_iter()
        .filter(|b| only.as_deref().is_none_or(|o| o == b.name || o == "all"))
        .collect();
    Ok((all, seed))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // Each recording's length, s (`--duration-s`, default 4): at a slow shaft an inner fault
    // passes the load zone once a revolution, and the kind and `min_pulses` need some 20.
    let duration_s = match args.iter().position(|a| a == "--duration-s") {
        Some(i) => match args.get(i + 1).map(|v| v.parse::<f64>()) {
            Some(Ok(d)) if d > 0.0 => d,
            _ => {
                eprintln!("model_accuracy: --duration-s needs a positive number of seconds");
                std::process::exit(2);
            }
        },
        None => 4.0,
    };
    let (benches, seed) = match benches_asked(&args) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("model_accuracy: {e}");
            std::process::exit(2);
        }
    };
    let snrs = [None, Some(20.0), Some(10.0)];
    let apart = args.iter().any(|a| a == "--timing-apart");
    for b in benches {
        let out = run_bench_in(&b, duration_s, &snrs, seed, apart);
        let bytes = b.table_bytes();
        let table = estimator_core::table::Table::from_bytes(&bytes).unwrap();
        let v = table.geometry().surface_speed_m_s(b.speed_hz);
        println!(
            "== {} at {} Hz, {} Hz shaft, loads {:?} N, sizes {:?} mm, seat mode {:.0} Hz",
            b.name, b.fs_hz, b.speed_hz, b.loads_n, b.sizes_mm, b.seat_mode_hz
        );
        for o in &out {
            let e = &o.est;
            println!(
                "{:>5} {:5.2}mm {:6.0}N snr {:>4} | T {:7.3} ms ({:5.1} samp) | {:>22} kind {:?} T {:>7} size {:>7} [{:>5}, {:>5}]{} err {:>7} band {:?} tband {:?} pulses {}/{} used {} naive {:.3} limit {:.3} prom {:.3} tgap {:.3}ms",
                format!("{:?}", o.case.kind),
                o.case.size_mm,
                o.case.load_n,
                o.snr_db.map_or("inf".into(), |s| format!("{s:.0}")),
                o.true_interval_s.unwrap_or(f64::NAN) * 1e3,
                o.true_interval_s.unwrap_or(f64::NAN) * o.case.fs_hz,
                e.status.as_str(),
                e.kind,
                e.interval_s.map_or("-".into(), |t| format!("{:.3}", t * 1e3)),
                e.size_m.map_or("-".into(), |s| format!("{:.3}", s * 1e3)),
                e.size_low_m.map_or("-".into(), |s| format!("{:.3}", s * 1e3)),
                e.size_high_m.map_or("-".into(), |s| format!("{:.3}", s * 1e3)),
                if o.bounds_miss() { " MISS" } else { "" },
                o.ok_error().map_or("-".into(), |x| format!("{:+.1}%", x * 100.0)),
                e.band_hz.map(|(a, b)| (a as i32, b as i32)),
                e.timing_band_hz.map(|(a, b)| (a as i32, b as i32)),
                e.counters.pulses - e.counters.unpaired_pulses,
                e.counters.pulses,
                e.pulses_used,
                e.interval_s.map_or(f64::NAN, |t| f64::from(t) * v * 1e3),
                table.detection_limit_m(o.case.kind, o.case.load_n, o.case.speed_hz).unwrap_or(f64::NAN) * 1e3,
                match o.entry { estimator_core::template::Entry::Found { prominence, .. } => prominence, _ => f32::NAN },
                match o.entry { estimator_core::template::Entry::Found { gap, .. } => f64::from(gap) / o.case.fs_hz * 1e3, _ => f64::NAN },
            );
        }
        for snr in snrs {
            let s: Vec<_> = out.iter().filter(|o| o.snr_db == snr).collect();
            let ok: Vec<f64> = s
                .iter()
                .filter_map(|o| o.ok_error())
                .map(f64::abs)
                .collect();
            let res: Vec<_> = s.iter().filter(|o| o.resolved()).collect();
            let res_ok = res
                .iter()
                .filter(|o| o.ok_error().is_some_and(|e| e.abs() <= 0.05))
                .count();
            println!(
                "   snr {:>4}: ok {}/{}, within 5% {}, >10% {}, max {:.1}%; resolved {} within 5% {}; wrong kind {}; bounds miss {}",
                snr.map_or("inf".into(), |s| format!("{s:.0}")),
                ok.len(),
                s.len(),
                ok.iter().filter(|e| **e <= 0.05).count(),
                ok.iter().filter(|e| **e > 0.10).count(),
                ok.iter().cloned().fold(0.0, f64::max) * 100.0,
                res.len(),
                res_ok,
                s.iter().filter(|o| o.wrong_kind()).count(),
                s.iter().filter(|o| o.bounds_miss()).count()
            );
        }
    }
}
