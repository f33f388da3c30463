//! The impact-aligned template of one case in each bank band, as CSV columns (diagnostics).
//! `cargo run --release -p spallgauge-tests --example template_dump TABLE outer|inner SIZE_MM LOAD_N [SNR]`
#![allow(clippy::unwrap_used)]

use estimator_core::estimator::{BandSelect, Config, Estimator, FaultSelect};
use estimator_core::table::{FaultKind, Table};
use spallgauge_tests::model_suite::{benches, noisy, record, Case};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let b = benches().into_iter().find(|b| b.name == a[1]).unwrap();
    let kind = if a[2] == "outer" { FaultKind::Outer } else { FaultKind::Inner };
    let c = Case { kind, size_mm: a[3].parse().unwrap(), load_n: a[4].parse().unwrap(), speed_hz: b.speed_hz, fs_hz: b.fs_hz, duration_s: 3.0 };
    let snr: Option<f64> = a.get(5).map(|s| s.parse().unwrap());
    let bytes = b.table_bytes();
    let table = Table::from_bytes(&bytes).unwrap();
    let x = noisy(&record(&b.toml(), &c), snr, 3);
    let (lo, hi) = (1000.0f32, 0.45 * b.fs_hz as f32);
    let r = (hi / lo).powf(1.0 / 6.0);
    let t = table.interval_s(c.kind, c.load_n, c.speed_hz, c.size_mm * 1e-3).ok();
    eprintln!("true T {:?} ms = {:?} samples", t.map(|t| t * 1e3), t.map(|t| t * b.fs_hz));
    let mut cols = Vec::new();
    for i in 0..5 {
        let (l, h) = (lo * r.powi(i), lo * r.powi(i + 2));
        let mut cfg = Config::new(c.fs_hz as f32, c.speed_hz as f32, c.load_n as f32);
        cfg.band = BandSelect::Fixed { low_hz: l, high_hz: h };
        cfg.fault = if kind == FaultKind::Outer { FaultSelect::Outer } else { FaultSelect::Inner };
        let mut est: Estimator<'_, 1024> = Estimator::new(cfg, table).unwrap();
        est.process(&x);
        let mut out = [0.0f32; 256];
        let v = est.template(&mut out).to_vec();
        let e = est.estimate();
        eprintln!("band {:.0}-{:.0}: entry {:?} T {:?}", l, h, est.entry(), e.interval_s.map(|t| t * 1e3));
        cols.push(v);
    }
    let n = cols.iter().map(|c| c.len()).max().unwrap();
    for k in 0..n {
        let row: Vec<String> = cols.iter().map(|c| c.get(k + c.len() - c.len().min(n)).map_or(String::new(), |v| format!("{v:.3}"))).collect();
        println!("{k},{}", row.join(","));
    }
}
