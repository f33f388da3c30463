//! A compressed month at full rate through the estimator (issue 34; docs/scenarios.md, "A
//! 30-day stream"): `cargo run --release -p spallgauge-tests --example soak -- --days 30`
//! (or `--hours H`; `--seed S`, default 1). NU1007's table at 20 kHz, an outer spall growing
//! 0.5 → 1.4 mm in 1 % steps over the run, three shifts a day (1200 N 3 Hz, 800 N 3.5 Hz,
//! 1600 N 2.5 Hz) told by a load signal and a tachometer (every 0.5 s, ±0.5 %), the gain
//! drifting (±1 dB a day, ±3 dB over the run), and each day three knocks, 5 s of zeros, 3 s
//! of NaN and two 50 ms NaN bursts. The estimate is read every simulated second and checked
//! against the truth of its moment; a progress line a day (a tenth of the run where shorter)
//! and a markdown summary at the end. Exits non-zero on any wrong or stale `ok`, or where the
//! resident set grew by more than `RSS_MARGIN_KIB` after the warm-up.

use std::process::ExitCode;

use spallgauge_tests::scenario::bearing;
use spallgauge_tests::soak::plan::{Plan, DAY_S};
use spallgauge_tests::soak::stream::{rss_kib, run as stream, Feed, Progress, Summary};

type Error = Box<dyn std::error::Error + Send + Sync>;

/// Growth of the resident set allowed after the warm-up checkpoint, KiB. The estimator and
/// the chunks are fixed; what the process may still move is the allocator's reuse of the
/// freed tiles (three of 320 KiB each, re-rendered at every size step) and of the tile
/// render's own buffers: 2 MiB covers that twice, and a leak of one allocation per estimate
/// (2.6 M over a month) or per block would exceed it many times over.
const RSS_MARGIN_KIB: u64 = 2048;

/// The command line: the run's length, s, and the seed.
fn args() -> Result<(f64, u64), Error> {
    let mut duration_s = DAY_S;
    let mut seed = 1;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let v = it.next().ok_or_else(|| format!("{a} needs a value"));
        let bad = |e: &dyn std::fmt::Display| format!("{a}: {e}");
        match a.as_str() {
            "--days" => duration_s = v?.parse::<f64>().map_err(|e| bad(&e))? * DAY_S,
            "--hours" => duration_s = v?.parse::<f64>().map_err(|e| bad(&e))? * 3600.0,
            "--seed" => seed = v?.parse().map_err(|e| bad(&e))?,
            _ => {
                return Err(format!("unknown argument {a} (--days D | --hours H, --seed S)").into())
            }
        }
    }
    if !(duration_s.is_finite() && duration_s >= 60.0) {
        return Err(format!("the run must last at least a minute, not {duration_s} s").into());
    }
    Ok((duration_s, seed))
}

/// KiB as MiB, or `-` where unknown.
fn mib(kib: Option<u64>) -> String {
    kib.map_or("-".into(), |k| format!("{:.1} MiB", k as f64 / 1024.0))
}

fn line(p: &Progress<'_>) {
    let t = p.tally;
    println!(
        "day {:6.2}: {:.3e} samples in {:7.1} s ({:5.1} Msamples/s), RSS {}, {} checked, \
         {} ok, {} wrong, {} stale, {} slow",
        p.t_s / DAY_S,
        p.samples as f64,
        p.wall_s,
        p.samples as f64 / p.wall_s / 1e6,
        mib(p.rss_kib),
        t.checked,
        t.ok,
        t.wrong,
        t.stale,
        t.slow
    );
}

/// The summary as a markdown table.
fn table(plan: &Plan, s: &Summary, rss_process_kib: Option<u64>) {
    let t = &s.tally;
    let pct = |a: u64, b: u64| 100.0 * a as f64 / b.max(1) as f64;
    let rows: Vec<(&str, String)> = vec![
        (
            "simulated",
            format!(
                "{:.3} days ({:.0} s)",
                plan.duration_s / DAY_S,
                plan.duration_s
            ),
        ),
        (
            "samples",
            format!("{} ({:.2} G)", s.samples, s.samples as f64 / 1e9),
        ),
        (
            "wall time",
            format!("{:.1} s ({:.1} min)", s.wall_s, s.wall_s / 60.0),
        ),
        (
            "throughput",
            format!("{:.1} Msamples/s", s.samples as f64 / s.wall_s / 1e6),
        ),
        (
            "tile renders (source thread)",
            format!("{} sizes × 3 shifts, {:.1} s", plan.sizes, s.render_s),
        ),
        (
            "estimates checked (one a simulated second)",
            t.checked.to_string(),
        ),
        ("`ok`", format!("{} ({:.2} %)", t.ok, pct(t.ok, t.checked))),
        (
            "`ok` within 5 %",
            format!("{} ({:.2} % of all)", t.good, pct(t.good, t.checked)),
        ),
        ("wrong `ok` (> 5 % off)", t.wrong.to_string()),
        (
            "stale `ok` (evidence ≥ 32 BPFO periods)",
            t.stale.to_string(),
        ),
        (
            "changes followed / not recovered in 100 passages",
            format!("{} / {}", t.changes, t.slow),
        ),
        (
            "size error of `ok`, absolute: median / p95 / max",
            format!(
                "{:.2} % / {:.2} % / {:.2} %",
                100.0 * t.error_quantile(0.5),
                100.0 * t.error_quantile(0.95),
                100.0 * t.max_error
            ),
        ),
        (
            "mean signed error of `ok`",
            format!("{:+.2} %", 100.0 * t.sum_error / t.ok.max(1) as f64),
        ),
        (
            "`size_of::<Estimator<'_, 1024>>()` start / end",
            format!("{} B / {} B", s.estimator_bytes.0, s.estimator_bytes.1),
        ),
        (
            "RSS: process start / stream start / after warm-up / end",
            format!(
                "{} / {} / {} / {}",
                mib(rss_process_kib),
                mib(s.rss_kib.0),
                mib(s.rss_kib.1),
                mib(s.rss_kib.2)
            ),
        ),
    ];
    println!("\n| figure | value |\n|---|---|");
    for (k, v) in rows {
        println!("| {k} | {v} |");
    }
    let statuses: Vec<String> = t.statuses.iter().map(|(n, c)| format!("{n} {c}")).collect();
    println!("\nstatuses: {}", statuses.join(", "));
}

fn run() -> Result<bool, Error> {
    let rss_process = rss_kib();
    let (duration_s, seed) = args()?;
    let plan = Plan::new(duration_s, seed);
    let (b, bytes) = bearing("NU1007");
    let checkpoint_s = DAY_S.min(duration_s / 10.0);
    println!(
        "soak: {:.3} days of NU1007 at 20 kHz, seed {seed}, RSS at start {}",
        duration_s / DAY_S,
        mib(rss_process)
    );
    let s = stream(b, &bytes, plan, &Feed::default(), checkpoint_s, line)?;
    table(&plan, &s, rss_process);
    let t = &s.tally;
    for f in &t.failures {
        println!("FAIL {f}");
    }
    let grew = match s.rss_kib {
        (_, Some(warm), Some(end)) => end.saturating_sub(warm),
        _ => 0,
    };
    let rss_ok = grew <= RSS_MARGIN_KIB;
    println!(
        "RSS after the warm-up grew by {grew} KiB (allowed {RSS_MARGIN_KIB} KiB): {}",
        if rss_ok { "constant" } else { "GREW" }
    );
    Ok(t.wrong == 0 && t.stale == 0 && rss_ok)
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => {
            eprintln!("soak: FAILED (wrong or stale ok, or the resident set grew)");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("soak: {e}");
            let mut source = e.source();
            while let Some(s) = source {
                eprintln!("  caused by: {s}");
                source = s.source();
            }
            ExitCode::FAILURE
        }
    }
}
