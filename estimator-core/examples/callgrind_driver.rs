//! Driver for `scripts/callgrind.sh`: generates a deterministic synthetic recording at
//! 48 kHz (the NU1007 or the 6205 scenario, `benches/common/mod.rs`) and runs [`Estimator::process`] over it, so that callgrind can count the
//! instructions per sample.
//!
//! ```text
//! callgrind_driver <mode> [seconds]
//!   mode = gen    generate the signal and build the estimator only (the baseline)
//!          auto   + process with automatic band selection (1 s kurtogram learning first)
//!          fixed  + process with a fixed 3–6 kHz band (steady state, no learning)
//!          long   the same fault at 1 Hz, fixed band: the capture in cells (a long
//!                 capture, `estimator_core::long_capture`)
//!          gen-long  the baseline of `long`
//!          ball-fixed, ball-auto  the ball-bearing scenario (6205, 3 mm outer fault,
//!                 25 Hz, 1000 N), fixed 3–7 kHz band / band learning
//!          gen-ball  the baseline of `ball-fixed` and `ball-auto`
//!          sizes  print size_of of the estimator and its parts (default capacities), exit
//!          time   wall-clock throughput, best and median of 30 × 1 s (fixed band, warmed
//!                 up): best-of is robust to a loaded machine, unlike a mean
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

/// Best and median wall-clock throughput of the steady state over 30 runs of 1 s.
fn wall_clock() {
    let fs = common::FS as usize;
    let x = common::signal(3 * fs);
    let table = Table::from_bytes(common::TABLE).expect("table");
    let mut cfg = Config::new(common::FS, common::SHAFT_HZ, common::LOAD_N);
    let (low_hz, high_hz) = common::FIXED_BAND_HZ;
    cfg.band = BandSelect::Fixed { low_hz, high_hz };
    let mut est: Estimator<'_> = Estimator::new(cfg, table).expect("estimator");
    run(&mut est, &x[..2 * fs]);
    let mut rates: Vec<f64> = (0..30)
        .map(|_| {
            let t = std::time::Instant::now();
            run(&mut est, &x[2 * fs..]);
            fs as f64 / t.elapsed().as_secs_f64()
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    println!(
        "steady state (fixed band): best {:.2} Msamples/s, median {:.2} Msamples/s ({} pulses)",
        rates[rates.len() - 1] / 1e6,
        rates[rates.len() / 2] / 1e6,
        est.estimate().counters.pulses
    );
}

/// RAM of the estimator at the default capacities (it lives in one place: no heap).
fn sizes() {
    use core::mem::size_of;
    use estimator_core::biquad::Cascade;
    use estimator_core::capture::SignalRing;
    use estimator_core::envelope::HilbertTaps;
    use estimator_core::estimator::{
        BANK_BANDS, DEFAULT_HIST, DEFAULT_PULSE, DEFAULT_TEMPLATE, HILBERT_TAPS,
    };
    use estimator_core::fault_kind::FaultAnalyzer;
    use estimator_core::impulse::Trigger;
    use estimator_core::kurtosis::BandBank;
    use estimator_core::speed::SpeedSearch;
    use estimator_core::stats::History;
    use estimator_core::template::ImpactTemplate;
    let rows = [
        (
            "Estimator<'_> (PULSE = 512, HIST = 64)",
            size_of::<Estimator<'_>>(),
        ),
        (
            "  BandBank<5> (Option, learning only)",
            size_of::<Option<BandBank<BANK_BANDS>>>(),
        ),
        ("  Cascade<4> band-pass", size_of::<Cascade<4>>()),
        (
            "  SignalRing<512> (band-passed history)",
            size_of::<SignalRing<DEFAULT_PULSE>>(),
        ),
        (
            "  capture [f32; 512] (envelope of a pulse)",
            size_of::<[f32; DEFAULT_PULSE]>(),
        ),
        (
            "  SpeedSearch<16> (shares the capture's memory)",
            size_of::<SpeedSearch>(),
        ),
        (
            "  ImpactTemplate<256> (impact-aligned average)",
            size_of::<ImpactTemplate<DEFAULT_TEMPLATE>>(),
        ),
        ("  HilbertTaps<63>", size_of::<HilbertTaps<HILBERT_TAPS>>()),
        ("  Trigger", size_of::<Trigger>()),
        ("  FaultAnalyzer", size_of::<FaultAnalyzer>()),
        (
            "  History<64> (x2: outer, inner)",
            size_of::<History<DEFAULT_HIST>>(),
        ),
        (
            "  TimingRing<0> (no timing band apart)",
            size_of::<estimator_core::capture::TimingRing<0>>(),
        ),
        (
            "Estimator<'_, 1024> (48 kHz, intervals to 16 ms)",
            size_of::<Estimator<'_, 1024>>(),
        ),
        (
            "Estimator<'_, 512, 64, 256, 512> (a timing band apart)",
            size_of::<Estimator<'_, 512, 64, 256, 512>>(),
        ),
        (
            "Table<'_> (a view; the bytes stay in flash)",
            size_of::<Table<'_>>(),
        ),
    ];
    for (name, bytes) in rows {
        println!("{name:<48} {bytes:>6} B");
    }
}

/// The recording, the table and the configuration of `mode` (`seconds` long).
fn setup(mode: &str, seconds: f32) -> (Vec<f32>, &'static [u8], Config) {
    let n = (seconds * common::FS) as usize;
    let (x, table, shaft_hz, load_n) = match mode {
        "long" | "gen-long" => (
            common::slow_signal(n),
            common::TABLE,
            common::SLOW_SHAFT_HZ,
            common::LOAD_N,
        ),
        "ball-fixed" | "ball-auto" | "gen-ball" => (
            common::ball_signal(n),
            common::BALL_TABLE,
            common::BALL_SHAFT_HZ,
            common::BALL_LOAD_N,
        ),
        _ => (
            common::signal(n),
            common::TABLE,
            common::SHAFT_HZ,
            common::LOAD_N,
        ),
    };
    let mut cfg = Config::new(common::FS, shaft_hz, load_n);
    let fixed = match mode {
        "gen" | "auto" | "gen-long" | "gen-ball" | "ball-auto" => None,
        "fixed" | "long" => Some(common::FIXED_BAND_HZ),
        "ball-fixed" => Some(common::BALL_FIXED_BAND_HZ),
        m => panic!(
            "unknown mode {m:?} (gen, auto, fixed, long, gen-long, gen-ball, ball-fixed, ball-auto)"
        ),
    };
    if let Some((low_hz, high_hz)) = fixed {
        cfg.band = BandSelect::Fixed { low_hz, high_hz };
    }
    (x, table, cfg)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "auto".into());
    if mode == "sizes" {
        sizes();
        return;
    }
    if mode == "time" {
        wall_clock();
        return;
    }
    let seconds: f32 = args.next().map_or(10.0, |s| s.parse().expect("seconds"));
    let (x, table, cfg) = setup(&mode, seconds);
    let n = x.len();
    let table = Table::from_bytes(table).expect("table");
    let mut est: Estimator<'_> = Estimator::new(cfg, table).expect("estimator");
    if !mode.starts_with("gen") {
        run(&mut est, &x);
    }
    let e = black_box(est.estimate());
    println!(
        "mode {mode}: {n} samples, {} pulses ({} unpaired), status {:?}, kind {:?}, interval {:?} s, size {:?} m, band {:?}, capture cell {}",
        e.counters.pulses,
        e.counters.unpaired_pulses,
        e.status,
        e.kind,
        e.interval_s,
        e.size_m,
        e.band_hz,
        e.capture_cell_samples
    );
}
