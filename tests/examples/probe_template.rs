//! One model case's impact-aligned average (the template the entry is searched in), one cell
//! a line as `gap_cells value` (the impact last, 1), after a header with the truth and the
//! estimate: `cargo run --release -p spallgauge-tests --example probe_template -- TABLE
//! outer|inner SIZE_MM LOAD_N SNR_DB SEED` (an SNR above 200 dB: no noise). The evidence
//! behind docs/design.md, "The entering and the loss".
#![allow(clippy::unwrap_used)]
use estimator_core::estimator::{Config, Estimator};
use estimator_core::FaultKind;
use spallgauge_tests::model_suite::{benches, noisy, record, Case};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let b = benches().into_iter().find(|b| b.name == a[1]).unwrap();
    let kind = if a[2] == "outer" {
        FaultKind::Outer
    } else {
        FaultKind::Inner
    };
    let c = Case {
        kind,
        size_mm: a[3].parse().unwrap(),
        load_n: a[4].parse().unwrap(),
        speed_hz: b.speed_hz,
        fs_hz: b.fs_hz,
        duration_s: 4.0,
    };
    let snr: f64 = a[5].parse().unwrap();
    let x = noisy(
        &record(&b.definition, &c),
        if snr > 200.0 { None } else { Some(snr) },
        a[6].parse().unwrap(),
    );
    let bytes = b.table_bytes();
    let table = estimator_core::table::Table::from_bytes(&bytes).unwrap();
    let t = table
        .interval_s(kind, c.load_n, c.speed_hz, c.size_mm * 1e-3)
        .unwrap();
    let cfg = Config::new(c.fs_hz as f32, c.speed_hz as f32, c.load_n as f32);
    // `--timing-apart` (7th argument): each capture timed in the timing band apart
    // (`Config::timing_band`'s `Auto`: the band the evidence asks for where the demodulation
    // band is `band_limited`, dropped for the demodulation band where its average is noise).
    if a.get(7).is_some_and(|f| f == "--timing-apart") {
        probe::<1024>(cfg, table, &x, t, c.fs_hz);
    } else {
        probe::<0>(cfg, table, &x, t, c.fs_hz);
    }
}

/// Stream `x` through an estimator with a raw ring of `TIMING` samples, then print it.
fn probe<const TIMING: usize>(
    cfg: Config,
    table: estimator_core::table::Table<'_>,
    x: &[f32],
    t: f64,
    fs_hz: f64,
) {
    let mut est: Estimator<'_, 1024, 64, 256, TIMING> = Estimator::new(cfg, table).unwrap();
    x.chunks(512).for_each(|blk| est.process(blk));
    let mut buf = [0f32; 1024];
    print_template(
        &est.estimate(),
        est.entry(),
        est.template(&mut buf),
        t,
        fs_hz,
    );
}

/// The header (truth and estimate) and the template, one cell a line.
fn print_template(
    e: &estimator_core::estimator::Estimate,
    entry: estimator_core::template::Entry,
    tp: &[f32],
    t: f64,
    fs_hz: f64,
) {
    println!(
        "# true T {:.4} ms = {:.1} samp; est {:?} T {:?} band {:?} timing band {:?} entry {:?}",
        t * 1e3,
        t * fs_hz,
        e.status,
        e.interval_s,
        e.band_hz,
        e.timing_band_hz,
        entry,
    );
    let n = tp.len();
    for (i, v) in tp.iter().enumerate() {
        println!("{} {:.4}", i as i64 - (n as i64 - 1), v);
    }
}
