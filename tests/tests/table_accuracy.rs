//! The committed NU1007 table against direct simulation at off-grid points: forward
//! interpolation within 0.5 % of the simulated interval, and the inverse lookup returning the
//! simulated size within 0.5 %.

use estimator_core::table::FaultKind;
use table_gen::model::Model;
use table_gen::sweep::{table_interval, GridPoint};

use crate::fixtures::{nu1007, nu1007_table};

/// Off-grid points: every combination of a few loads, speeds and sizes between the nodes.
fn off_grid() -> Vec<GridPoint> {
    let mut v = Vec::new();
    for kind in FaultKind::ALL {
        for load_n in [75.0, 350.0, 1100.0, 1900.0, 2600.0] {
            for speed_hz in [1.5, 3.5, 5.5, 7.5] {
                for size_mm in [0.37, 0.55, 0.74, 0.93, 1.27] {
                    v.push(GridPoint {
                        kind,
                        load_n,
                        speed_hz,
                        size_m: size_mm * 1e-3,
                    });
                }
            }
        }
    }
    v
}

#[test]
fn nu1007_table_interpolates_within_half_a_percent() {
    let b = nu1007();
    let table = nu1007_table();
    table.check_bearing(&b.name, b.definition_hash()).unwrap();
    let model = Model::new(&b);
    let (mut checked, mut worst_fwd, mut worst_inv, mut worst_short) = (0, 0.0f64, 0.0f64, 0.0f64);
    for p in off_grid() {
        let Some(sim) = table_interval(&model, &p).unwrap() else {
            continue;
        };
        // Within 0.05 mm of the detection limit the interval tends to zero and a relative
        // figure means nothing; the estimator reports such faults as near the limit.
        let limit = table
            .detection_limit_m(p.kind, p.load_n, p.speed_hz)
            .unwrap();
        let fwd = table
            .interval_s(p.kind, p.load_n, p.speed_hz, p.size_m)
            .unwrap();
        // Intervals under 0.2 ms (4 samples at 20 kHz) are below what a recording resolves;
        // there the error is reported, not asserted.
        if p.size_m < limit + 0.05e-3 || sim < 0.2e-3 {
            worst_short = worst_short.max((fwd / sim - 1.0).abs());
            continue;
        }
        let inv = table
            .size_m(p.kind, p.load_n, p.speed_hz, sim)
            .unwrap()
            .size_m;
        let ef = (fwd / sim - 1.0).abs();
        let ei = (inv / p.size_m - 1.0).abs();
        assert!(
            ef < 5e-3,
            "{p:?}: table {fwd} s vs simulated {sim} s ({:.3} %)",
            ef * 100.0
        );
        assert!(
            ei < 5e-3,
            "{p:?}: inverse {inv} m vs {} m ({:.3} %)",
            p.size_m,
            ei * 100.0
        );

        worst_fwd = worst_fwd.max(ef);
        worst_inv = worst_inv.max(ei);
        checked += 1;
    }
    eprintln!(
        "{checked} off-grid points: worst forward error {:.3} %, worst inverse error {:.3} %; \
         worst forward error where the interval is under 0.2 ms: {:.3} %",
        worst_fwd * 100.0,
        worst_inv * 100.0,
        worst_short * 100.0
    );
    assert!(checked > 150, "only {checked} points were measurable");
}
