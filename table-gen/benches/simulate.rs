//! Cost of the model: one passage window and one simulated second with the default
//! (adaptive) integrator and with the paper's RK4 at 1e-5 s, and one table grid point as
//! `table-gen build` runs it.

use criterion::{criterion_group, criterion_main, Criterion};
use estimator_core::table::FaultKind;
use std::hint::black_box;
use table_gen::bearing::Bearing;
use table_gen::model::{Excitation, FaultSpec, Integrator, Model, Scenario};

fn scenario() -> Scenario {
    Scenario {
        fault: Some(FaultSpec {
            kind: FaultKind::Outer,
            size_m: 0.48e-3,
            excitation: Excitation::Paper,
        }),
        load_n: 1000.0,
        speed_hz: 4.0,
        impact: false,
        dt_s: 1e-5,
        integrator: Integrator::default(),
    }
}

fn bench(c: &mut Criterion) {
    let b = Bearing::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../tables/NU1007.toml").as_ref())
        .unwrap();
    let model = Model::new(&b);
    let sc = scenario();
    let rk4 = Scenario {
        integrator: Integrator::Rk4,
        ..sc
    };
    c.bench_function("passage window (NU1007, dopri5)", |bch| {
        bch.iter(|| black_box(model.passage(black_box(&sc), false).unwrap()))
    });
    c.bench_function("passage window (NU1007, RK4 1e-5 s)", |bch| {
        bch.iter(|| black_box(model.passage(black_box(&rk4), false).unwrap()))
    });
    let mut g = c.benchmark_group("full record");
    g.sample_size(10);
    g.bench_function("1 s simulated, dopri5", |bch| {
        bch.iter(|| black_box(model.simulate(black_box(&sc), 3e-3, 1.0, false).unwrap()))
    });
    g.bench_function("1 s simulated, RK4 1e-5 s", |bch| {
        bch.iter(|| black_box(model.simulate(black_box(&rk4), 3e-3, 1.0, false).unwrap()))
    });
    g.finish();
    let mut grid = sc;
    grid.dt_s = b.table_dt_s;
    grid.integrator = b.table_integrator;
    c.bench_function("table grid point (the table's integrator)", |bch| {
        bch.iter(|| black_box(model.passage_events(black_box(&grid)).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
