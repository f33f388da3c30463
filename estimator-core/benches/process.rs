//! Throughput of [`Estimator::process`] on a synthetic 48 kHz outer-race recording (dual
//! impulses at BPFO + noise, `benches/common/mod.rs`), in samples per second (criterion's
//! `thrpt`, elem/s). Goal: ≥ 20 Msamples/s on one host core.
//!
//! * `steady state (fixed band)`: the per-sample path after band selection — band-pass,
//!   Hilbert envelope, pulse detector, envelope spectrum — plus the per-pulse timing.
//! * `learning (auto band)`: the first second with `BandSelect::Auto`, which runs only the
//!   5-band kurtogram bank.
//! * `10 s recording (auto band)`: a fresh estimator over a 10 s recording, learning
//!   included (the figure `scripts/callgrind.sh` reports as "auto").
//!
//! Run: `cargo bench -p estimator-core --bench process` (add `-- --quick` for a short run).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use estimator_core::estimator::{BandSelect, Config, Estimator};
use estimator_core::Table;
use std::hint::black_box;

fn config(fixed: bool) -> Config {
    let mut cfg = Config::new(common::FS, common::SHAFT_HZ, common::LOAD_N);
    if fixed {
        let (low_hz, high_hz) = common::FIXED_BAND_HZ;
        cfg.band = BandSelect::Fixed { low_hz, high_hz };
    }
    cfg
}

/// Feed `x` in 480-sample (10 ms) blocks, as firmware would from a DMA buffer.
fn feed(est: &mut Estimator<'_>, x: &[f32]) {
    for block in x.chunks(480) {
        est.process(black_box(block));
    }
}

fn bench(c: &mut Criterion) {
    let table = Table::from_bytes(common::TABLE).expect("tables/NU1007.tbl");
    let fs = common::FS as usize;
    let x = common::signal(10 * fs);
    let second = &x[..fs];

    let mut g = c.benchmark_group("Estimator::process");
    g.throughput(Throughput::Elements(fs as u64));

    // Warm up past the detector's adaptation time so that pulses are captured.
    let mut est: Estimator<'_> = Estimator::new(config(true), table).unwrap();
    feed(&mut est, &x[..2 * fs]);
    assert!(est.estimate().counters.pulses > 0);
    g.bench_function("steady state (fixed band), 1 s at 48 kHz", |b| {
        b.iter(|| feed(&mut est, second));
    });

    let fresh: Estimator<'_> = Estimator::new(config(false), table).unwrap();
    g.bench_function("learning (auto band), first 1 s at 48 kHz", |b| {
        b.iter_batched_ref(|| fresh.clone(), |e| feed(e, second), BatchSize::SmallInput);
    });

    g.throughput(Throughput::Elements(x.len() as u64));
    g.sample_size(20);
    g.bench_function("10 s recording (auto band) at 48 kHz", |b| {
        b.iter_batched_ref(
            || fresh.clone(),
            |e| {
                feed(e, &x);
                black_box(e.estimate())
            },
            BatchSize::SmallInput,
        );
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // plotters has no fonts on the build machines.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
