//! The table's integrator (error-controlled Dormand–Prince 5(4) with exact events)
//! against the fixed-step RK4 reference at dt = 0.2 µs, over a spread of NU1007 grid points:
//! every interval within 0.1 % or 0.5 µs (whichever is larger), and the same points where the
//! element never unloads.

use estimator_core::table::FaultKind;
use table_gen::model::{Integrator, Model, StepCount};
use table_gen::sweep::{grid, grid_scenario, GridPoint};

use crate::fixtures::bearing;

/// Reference RK4 step, s.
const REFERENCE_DT_S: f64 = 0.2e-6;

/// The interval at `p` and the steps taken (`Some` where the element unloads), s.
fn interval(
    model: &Model,
    p: &GridPoint,
    dt_s: f64,
    integrator: Integrator,
) -> (Option<f64>, StepCount) {
    let sc = grid_scenario(p, dt_s, integrator);
    let (events, steps) = model.passage_events_counted(&sc).unwrap();
    (events.interval_s(), steps)
}

fn check(def: &str, points: usize) {
    let b = bearing(def);
    assert!(matches!(b.table_integrator, Integrator::Adaptive(_)));
    let model = Model::new(&b);
    let all = grid(&b);
    // A deterministic spread over the storage order (kind, load, speed, size): the stride is
    // prime to every axis length, so kinds, loads, speeds and sizes all vary.
    let stride = all.len() / points + 7;
    let (mut worst_rel, mut worst_abs, mut compared) = (0.0f64, 0.0f64, 0);
    let (mut fast_steps, mut fast_evals, mut kinds) = (0u64, 0u64, [0usize; 2]);
    for k in 0..points {
        let p = all[(k * stride + 11) % all.len()];
        kinds[usize::from(p.kind == FaultKind::Inner)] += 1;
        let (fast, count) = interval(&model, &p, b.table_dt_s, b.table_integrator);
        fast_steps += count.accepted + count.rejected;
        fast_evals += count.rhs_evals;
        let (reference, _) = interval(&model, &p, REFERENCE_DT_S, Integrator::Rk4);
        match (fast, reference) {
            (Some(f), Some(r)) => {
                let err = (f - r).abs();
                assert!(
                    err <= (1e-3 * r).max(0.5e-6),
                    "{p:?}: adaptive {f:.9} s vs RK4 0.2 µs {r:.9} s ({:.4} %, {:.3} µs)",
                    100.0 * err / r,
                    err * 1e6
                );
                worst_rel = worst_rel.max(err / r);
                worst_abs = worst_abs.max(err);
                compared += 1;
            }
            (None, None) => {}
            (f, r) => panic!("{p:?}: adaptive {f:?} vs RK4 0.2 µs {r:?}"),
        }
    }
    println!(
        "{def}: {compared} of {points} points compared, worst {:.4} % / {:.3} µs; \
         {:.0} trial steps and {:.0} right-hand sides per passage",
        100.0 * worst_rel,
        worst_abs * 1e6,
        fast_steps as f64 / points as f64,
        fast_evals as f64 / points as f64
    );
    assert!(compared >= points / 2, "only {compared} points unload");
    assert!(
        kinds[0] > 0 && kinds[1] > 0,
        "the spread misses a fault kind"
    );
}

#[test]
fn nu1007_intervals_match_rk4_at_0_2_us() {
    let points = std::env::var("SPALLGAUGE_ACCURACY_POINTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(32);
    check("NU1007.toml", points);
}
