//! Interval bias per demodulation band: every case of every bench, noise-free and at 20 dB,
//! with the band fixed to each of the bank's five bands and the kind given.
//! `cargo run --release -p spallgauge-tests --example band_bias [TABLE]`
#![allow(clippy::unwrap_used)]

use estimator_core::estimator::{BandSelect, FaultSelect};
use estimator_core::table::{FaultKind, Table};
use spallgauge_tests::model_suite::{benches, noisy, record, run_with};

fn main() {
    let only = std::env::args().nth(1);
    for b in benches() {
        if only.as_deref().is_some_and(|o| o != b.name) {
            continue;
        }
        let bytes = b.table_bytes();
        let table = Table::from_bytes(&bytes).unwrap();
        let (lo, hi) = (1000.0f32, 0.45 * b.fs_hz as f32);
        let r = (hi / lo).powf(1.0 / 6.0);
        let bands: Vec<(f32, f32)> = (0..5)
            .map(|i| (lo * r.powi(i), lo * r.powi(i + 2)))
            .collect();
        println!(
            "== {} bands {:?}",
            b.name,
            bands
                .iter()
                .map(|(a, c)| (*a as i32, *c as i32))
                .collect::<Vec<_>>()
        );
        for c in b.cases(3.0) {
            let t = table
                .interval_s(c.kind, c.load_n, c.speed_hz, c.size_mm * 1e-3)
                .ok();
            let x = record(&b.toml(), &c);
            let mut line = format!(
                "{:>5} {:4.2}mm {:5.0}N T {:6.3}ms |",
                format!("{:?}", c.kind),
                c.size_mm,
                c.load_n,
                t.unwrap_or(f64::NAN) * 1e3
            );
            for snr in [None, Some(20.0)] {
                let xs = noisy(&x, snr, 7);
                for &(a, h) in &bands {
                    let e = run_with(table, &c, &xs, |cfg| {
                        cfg.band = BandSelect::Fixed {
                            low_hz: a,
                            high_hz: h,
                        };
                        cfg.fault = match c.kind {
                            FaultKind::Outer => FaultSelect::Outer,
                            FaultKind::Inner => FaultSelect::Inner,
                        };
                    });
                    let s = match (e.interval_s, t) {
                        (Some(m), Some(t)) => format!(
                            "{:+6.0}{}",
                            (f64::from(m) - t) * 1e6,
                            if e.status.as_str() == "ok" { " " } else { "?" }
                        ),
                        _ => format!(
                            "{:>7}",
                            &e.status.as_str()[..6.min(e.status.as_str().len())]
                        ),
                    };
                    line.push_str(&s);
                }
                line.push_str(" |");
            }
            println!("{line}");
        }
    }
}
