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

/// What `check` measured.
struct Worst {
    /// Points checked.
    checked: usize,
    /// Worst forward error, fraction of the crossing time.
    fwd: f64,
    /// Worst inverse (size) error, fraction.
    inv: f64,
}

/// Checks `points` of table `name` against `tol` (forward, as a fraction of the crossing time,
/// and inverse); `rig` selects the points whose relative interval error is reported
/// separately.
fn check(
    name: &str,
    label: &str,
    points: &[GridPoint],
    tol: f64,
    rig: impl Fn(&GridPoint) -> bool,
) -> Worst {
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
        if ef >= tol || ei >= tol {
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
        "{name} {label}: beyond {:.3} %:\n{}",
        tol * 100.0,
        bad.join("\n")
    );
    Worst {
        checked,
        fwd: worst_fwd,
        inv: worst_inv,
    }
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
    let w = check("HIT-SM", "whole grid", &points, 5e-3, |p| {
        p.load_n <= 175.0 && (8.5..=18.75).contains(&p.speed_hz)
    });
    assert!(
        w.checked > 1000,
        "only {} points were measurable",
        w.checked
    );
}

/// The CWRU and MFPT grids are not held to 0.5 % anywhere: between their load and speed nodes
/// their 0.1-2 mm sizes already interpolate to about 0.6 %. The 2-4 mm sizes (0.25 mm steps)
/// must be no worse than that: within the 0.1-2 mm range's worst error at the same loads and
/// speeds, or
/// 0.5 %, whichever is larger. (Below 20 Hz their speed axis, 10 then 20 Hz, is coarser still:
/// not tested here, reported in docs/fault-depth.md.)
#[test]
fn cwru_and_mfpt_sizes_beyond_2_mm_interpolate_as_well_as_those_below() {
    let below = [0.65, 0.95, 1.3, 1.7, 1.9];
    let beyond = [2.1, 2.6, 3.1, 3.6, 3.9];
    for (name, loads, speeds) in [
        (
            "6205",
            &[35.0, 175.0, 600.0, 1750.0][..],
            &[22.5, 27.5, 32.5][..],
        ),
        ("6203", &[35.0, 175.0, 600.0, 1750.0], &[22.5, 27.5, 32.5]),
        ("MFPT", &[30.0, 370.0, 700.0, 1100.0], &[17.5, 22.5, 27.5]),
    ] {
        let w_below = check(
            name,
            "0.65-1.9 mm",
            &grid(loads, speeds, &below),
            1.0,
            |_| true,
        );
        let tol = w_below.fwd.max(w_below.inv).max(5e-3) + 1e-9;
        let w_beyond = check(
            name,
            "2.1-3.9 mm",
            &grid(loads, speeds, &beyond),
            tol,
            |_| true,
        );
        assert!(
            w_beyond.checked > 80,
            "{name}: only {} points were measurable",
            w_beyond.checked
        );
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
