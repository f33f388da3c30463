//! The committed ball-bearing tables against direct simulation at off-grid points:
//! the HIT-SM table over its whole grid, and the sizes from 2 to 4 mm of the CWRU and MFPT
//! tables. The criterion is that of `tests/tests/table_accuracy.rs` (0.5 %, inverse and
//! forward), with the forward error measured against the time the ball takes to cross the
//! fault (`L / v`), i.e. as the size error it makes: near the detection limit at heavy load
//! the interval is a small part of the crossing and its own relative error, reported, is
//! larger. The HIT-SM rig's documented faults (2, 5 and 8 degrees of raceway) must be
//! measurable over the plausible loads at the recorded speeds.

use estimator_core::table::{FaultKind, Table};
use table_gen::bearing::Bearing;
use table_gen::model::Model;
use table_gen::sweep::{table_interval, GridPoint};

fn root(p: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(p)
}

fn load(name: &str) -> (Bearing, Vec<u8>) {
    let b = Bearing::load(&root(&format!("tables/{name}.toml"))).unwrap();
    let bytes = std::fs::read(root(&format!("tables/{name}.tbl"))).unwrap();
    (b, bytes)
}

fn grid(loads: &[f64], speeds: &[f64], sizes_mm: &[f64]) -> Vec<GridPoint> {
    let mut v = Vec::new();
    for kind in FaultKind::ALL {
        for &load_n in loads {
            for &speed_hz in speeds {
                for &size_mm in sizes_mm {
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

/// Checks `points` of table `name` against `tol`: the forward error (as a fraction of the
/// crossing time) and the inverse error, each a fraction; `rig` selects the points whose
/// relative interval error is reported separately. Returns the number of points checked.
fn check(
    name: &str,
    label: &str,
    points: &[GridPoint],
    tol: (f64, f64),
    rig: impl Fn(&GridPoint) -> bool,
) -> usize {
    let (b, bytes) = load(name);
    let table = Table::from_bytes(&bytes).unwrap();
    table.check_bearing(&b.name, b.definition_hash()).unwrap();
    let model = Model::new(&b);
    let (mut checked, mut worst_fwd, mut worst_inv) = (0, 0.0f64, 0.0f64);
    let (mut worst_rel, mut worst_rig) = (0.0f64, 0.0f64);
    let mut bad = Vec::new();
    for p in points {
        let Some(sim) = table_interval(&model, p).unwrap() else {
            continue;
        };
        let limit = table
            .detection_limit_m(p.kind, p.load_n, p.speed_hz)
            .unwrap();
        // As tests/tests/table_accuracy.rs: within 0.05 mm of the detection limit, and under
        // 0.2 ms, a relative figure means nothing.
        if p.size_m < limit + 0.05e-3 || sim < 0.2e-3 {
            continue;
        }
        let fwd = table
            .interval_s(p.kind, p.load_n, p.speed_hz, p.size_m)
            .unwrap();
        let inv = table
            .size_m(p.kind, p.load_n, p.speed_hz, sim)
            .unwrap()
            .size_m;
        let crossing = p.size_m / b.geometry.surface_speed_m_s(p.speed_hz);
        let ef = (fwd - sim).abs() / crossing;
        let ei = (inv / p.size_m - 1.0).abs();
        let rel = (fwd / sim - 1.0).abs();
        worst_rel = worst_rel.max(rel);
        if rig(p) {
            worst_rig = worst_rig.max(rel);
        }
        if ef >= tol.0 || ei >= tol.1 {
            bad.push(format!(
                "{} {:.3} mm, {} N, {} Hz: table {:.4} ms vs simulated {:.4} ms ({:+.3} % of the \
                 crossing), inverse {:.4} mm ({:+.3} %)",
                p.kind,
                p.size_m * 1e3,
                p.load_n,
                p.speed_hz,
                fwd * 1e3,
                sim * 1e3,
                (fwd - sim) / crossing * 100.0,
                inv * 1e3,
                (inv / p.size_m - 1.0) * 100.0
            ));
        }
        worst_fwd = worst_fwd.max(ef);
        worst_inv = worst_inv.max(ei);
        checked += 1;
    }
    eprintln!(
        "{name} {label}: {checked} off-grid points: worst forward error {:.3} % of the crossing time \
         ({:.3} % of the interval; {:.3} % in the selected range), worst inverse error {:.3} %",
        worst_fwd * 100.0,
        worst_rel * 100.0,
        worst_rig * 100.0,
        worst_inv * 100.0
    );
    assert!(
        bad.is_empty(),
        "{name} {label}: beyond {:.3} % forward or {:.3} % inverse:\n{}",
        tol.0 * 100.0,
        tol.1 * 100.0,
        bad.join("\n")
    );
    checked
}

#[test]
fn hitsm_table_interpolates_within_half_a_percent() {
    let points = grid(
        // Between the load nodes (5 to 17.5 N every 1.25 N, then 20, 22.5, 25, 30, 35, 40,
        // 50, 65, 80, 100, 125, 150, 200, ... N): the light end is curved, with the 10 µm
        // clearance most of all, where the load first closes the gap.
        &[
            5.625, 8.125, 13.125, 16.875, 18.75, 23.75, 32.5, 45.0, 72.5, 112.5, 175.0, 225.0,
            325.0, 375.0,
        ],
        &[5.25, 5.75, 6.75, 8.5, 11.5, 12.75, 16.25, 18.75, 23.75],
        &[0.375, 0.543, 0.82, 1.357, 2.171, 3.28, 4.5, 6.5],
    );
    // Reported separately: the recordings' range, 10-20 Hz and up to about 150 N.
    let checked = check("HIT-SM", "whole grid", &points, (5e-3, 5e-3), |p| {
        p.load_n <= 175.0 && (8.5..=18.75).contains(&p.speed_hz)
    });
    assert!(checked > 1000, "only {checked} points were measurable");
}

/// The CWRU and MFPT grids are not held to 0.5 % anywhere: between their load and speed nodes
/// their sizes interpolate to 0.5-2.1 %. Each table and size range is held to the worst
/// forward and inverse errors docs/fault-depth.md states for it ("The other ball tables"),
/// plus half the last digit they are stated with (0.005 points; 0.05 for MFPT's 2.1 %):
/// the model and the points are deterministic, so rounding is the only margin. (Below 20 Hz
/// their speed axis, 10 then 20 Hz, is coarser still: not tested here, reported there.)
#[test]
fn cwru_and_mfpt_sizes_interpolate_as_documented() {
    let below = [0.65, 0.95, 1.3, 1.7, 1.9];
    let beyond = [2.1, 2.6, 3.1, 3.6, 3.9];
    // Per table: loads, speeds, and the documented worst (forward, inverse) error in %
    // for 0.65-1.9 mm and for 2.1-3.9 mm.
    type Documented = ((f64, f64), (f64, f64));
    let rows: [(&str, &[f64], &[f64], Documented); 3] = [
        (
            "6205",
            &[35.0, 175.0, 600.0, 1750.0],
            &[22.5, 27.5, 32.5],
            ((0.49, 0.49), (0.49, 0.45)),
        ),
        (
            "6203",
            &[35.0, 175.0, 600.0, 1750.0],
            &[22.5, 27.5, 32.5],
            ((0.59, 0.53), (0.50, 0.52)),
        ),
        (
            "MFPT",
            &[30.0, 370.0, 700.0, 1100.0],
            &[17.5, 22.5, 27.5],
            ((2.1, 2.1), (0.81, 0.81)),
        ),
    ];
    // Half the last stated digit, as a fraction.
    let tol = |(f, i): (f64, f64), half_unit: f64| ((f + half_unit) * 1e-2, (i + half_unit) * 1e-2);
    for (name, loads, speeds, (doc_below, doc_beyond)) in rows {
        let half_unit = if name == "MFPT" { 0.05 } else { 0.005 };
        let n_below = check(
            name,
            "0.65-1.9 mm",
            &grid(loads, speeds, &below),
            tol(doc_below, half_unit),
            |_| true,
        );
        let n_beyond = check(
            name,
            "2.1-3.9 mm",
            &grid(loads, speeds, &beyond),
            tol(doc_beyond, 0.005),
            |_| true,
        );
        for (range, n) in [("0.65-1.9 mm", n_below), ("2.1-3.9 mm", n_beyond)] {
            assert!(n > 80, "{name} {range}: only {n} points were measurable");
        }
    }
}

#[test]
fn hitsm_documented_faults_are_measurable() {
    let (b, bytes) = load("HIT-SM");
    let table = Table::from_bytes(&bytes).unwrap();
    let g = b.geometry;
    // 2, 5 and 8 degrees of the outer (Dp + d) and inner (Dp - d) raceway circles.
    let arc = |deg: f64, dia: f64| deg.to_radians() * 0.5 * dia;
    for deg in [2.0, 5.0, 8.0] {
        for (kind, dia) in [
            (FaultKind::Outer, g.pitch_diameter_m + g.element_diameter_m),
            (FaultKind::Inner, g.pitch_diameter_m - g.element_diameter_m),
        ] {
            let l = arc(deg, dia);
            for load_n in [20.0, 50.0, 100.0, 150.0] {
                for speed_hz in [10.0, 15.0, 20.0] {
                    let t = table
                        .interval_s(kind, load_n, speed_hz, l)
                        .unwrap_or_else(|e| {
                            panic!("{kind} {:.3} mm, {load_n} N, {speed_hz} Hz: {e:?}", l * 1e3)
                        });
                    let e = t * g.surface_speed_m_s(speed_hz);
                    // The effective arc is shorter than the fault by the load's offset (up
                    // to 0.45 mm for 2 degrees of outer race at 150 N).
                    assert!(
                        e > 0.0 && e < l,
                        "{kind} {:.3} mm, {load_n} N, {speed_hz} Hz: effective arc {:.3} mm",
                        l * 1e3,
                        e * 1e3
                    );
                }
            }
        }
    }
}
