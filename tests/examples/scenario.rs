//! Stream a schedule (docs/scenarios.md) through the estimator and print every estimate
//! against the truth of its moment, then the verdict:
//! `cargo run --release -p spallgauge-tests --example scenario -- BEARING SCHEDULE.toml
//! [TACHO_EVERY_S JITTER]` (the schedule's first stretch sets the configured speed and load;
//! without a tachometer the speed is told exactly when it changes).
#![allow(clippy::unwrap_used)]

use estimator_core::estimator::Config;
use estimator_core::table::Table;
use spallgauge_tests::scenario::{bearing, judge, render, stream, Feed};
use table_gen::schedule::Schedule;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (b, bytes) = bearing(&a[1]);
    let table = Table::from_bytes(&bytes).unwrap();
    let s = Schedule::from_toml(&std::fs::read_to_string(&a[2]).unwrap()).unwrap();
    let r = render(&b, &s);
    let peak = r.signal.iter().fold(
        0.0f64,
        |m, v| if v.is_finite() { m.max(v.abs()) } else { m },
    );
    println!("signal peak {peak:.3e}");
    let t0 = r.truth[0];
    let feed = Feed {
        tacho_every_s: a.get(3).map(|v| v.parse().unwrap()),
        tacho_jitter: a.get(4).map_or(0.0, |v| v.parse().unwrap()),
        ..Feed::default()
    };
    let cfg = Config::new(s.fs_hz as f32, t0.speed_hz as f32, t0.load_n as f32);
    let reps = stream(table, cfg, &r, s.fs_hz, &feed);
    for r in &reps {
        println!(
            "{:7.1} s truth {:.3} mm {:5.0} N {:.2} Hz g {:.2} | {:>18} {:>7} age {:>6} pulses {}/{}",
            r.t_s,
            r.truth.size_m * 1e3,
            r.truth.load_n,
            r.truth.speed_hz,
            r.truth.gain,
            r.est.status.as_str(),
            r.ok_error().map_or("-".into(), |e| format!("{:+.1}%", e * 100.0)),
            r.est.evidence_age_s.map_or("-".into(), |a| format!("{a:.2}")),
            r.est.counters.pulses - r.est.counters.unpaired_pulses,
            r.est.counters.pulses,
        );
    }
    let v = judge(&reps, &table, s.fault, 0.05, 100.0, 32.0, &[]);
    println!(
        "first ok {:?} s, ok fraction after it {:.2}",
        v.first_ok_s, v.ok_fraction
    );
    for f in v.failures() {
        println!("FAIL {f}");
    }
}
