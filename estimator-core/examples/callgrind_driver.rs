//! Driver for `scripts/callgrind.sh`: generates a deterministic synthetic recording at
//! 48 kHz and runs [`Estimator::process`] over it, so that callgrind can count the
//! instructions per sample.
//!
//! ```text
//! callgrind_driver <mode> [seconds]
//!   mode = gen    generate the signal and build the estimator only (the baseline)
//!          auto   + process with automatic band selection (1 s kurtogram learning first)
//!          fixed  + process with a fixed 2–5 kHz band (steady state, no learning)
//! ```
//!
//! The processing itself is in the non-inlined [`run`], so callgrind's `--toggle-collect`
//! can also isolate it; the script uses the difference `mode − gen`, which needs no symbol
//! names.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../benches/common/mod.rs"]
mod common;

use estimator_core::estimator::{BandSelect, Config, Estimator};
use estimator_core::Table;
use std::hint::black_box;

/// Feed the recording in 480-sample (10 ms) blocks, as firmware would from a DMA buffer.
#[inline(never)]
fn run(est: &mut Estimator<'_>, x: &[f32]) {
    for block in x.chunks(480) {
        est.process(black_box(block));
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "auto".into());
    let seconds: f32 = args.next().map_or(10.0, |s| s.parse().expect("seconds"));
    let n = (seconds * common::FS) as usize;
    let x = common::signal(n);
    let table = Table::from_bytes(common::TABLE).expect("table");
    let mut cfg = Config::new(common::FS, common::SHAFT_HZ, common::LOAD_N);
    match mode.as_str() {
        "gen" | "auto" => {}
        "fixed" => {
            let (low_hz, high_hz) = common::FIXED_BAND_HZ;
            cfg.band = BandSelect::Fixed { low_hz, high_hz };
        }
        m => panic!("unknown mode {m:?} (gen, auto, fixed)"),
    }
    let mut est: Estimator<'_> = Estimator::new(cfg, table).expect("estimator");
    if mode != "gen" {
        run(&mut est, &x);
    }
    let e = black_box(est.estimate());
    println!(
        "mode {mode}: {n} samples, {} pulses ({} unpaired), status {:?}, kind {:?}, interval {:?} s, size {:?} m, band {:?}",
        e.counters.pulses,
        e.counters.unpaired_pulses,
        e.status,
        e.kind,
        e.interval_s,
        e.size_m,
        e.band_hz
    );
}
