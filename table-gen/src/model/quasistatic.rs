//! The quasi-static closed form of the dual-impulse interval (docs/model.md §3.2): an independent
//! check of the dynamic model, and a fast first guess.
//!
//! As the element over the fault unloads, the others take its share, so it must drop by
//! `δ′(Q)`, the approach of the bearing with that element removed. The interval is the time
//! the contact point spends between the two pivot angles where the path has dropped by `δ′`:
//! `T = 2 (β − γ₁) / ω_rel` with `H(γ₁) = δ′`.

use std::f64::consts::PI;

use estimator_core::table::FaultKind;

use super::contact::Contact;
use super::spall_path::{Excitation, FaultPath};
use crate::bearing::Bearing;

/// The compression the element over the fault must lose, `δ′(Q)`, m, for radial load `load_n`
/// with the fault at the load-zone centre.
pub fn compression_to_lose_m(b: &Bearing, load_n: f64) -> f64 {
    let c = Contact {
        stiffness: b.stiffness,
        exponent: b.exponent,
        clearance_m: b.clearance_m,
    };
    let z = usize::from(b.geometry.elements);
    let carried = |approach: f64| -> f64 {
        (1..z)
            .map(|j| {
                let psi = 2.0 * PI * j as f64 / z as f64;
                c.force_n(approach * psi.cos() - c.clearance_m) * psi.cos()
            })
            .sum()
    };
    let mut hi = c.clearance_m + 1e-9;
    while carried(hi) < load_n {
        hi *= 2.0;
        if hi > 1.0 {
            break;
        }
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if carried(mid) < load_n {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi) - c.clearance_m
}

/// Quasi-static dual-impulse interval, s, or `None` when the element never unloads.
pub fn interval_s(
    b: &Bearing,
    kind: FaultKind,
    size_m: f64,
    load_n: f64,
    speed_hz: f64,
) -> Option<f64> {
    let g = &b.geometry;
    let path = FaultPath::new(g, kind, size_m, b.fault_depth_m, Excitation::Paper);
    let drop = compression_to_lose_m(b, load_n);
    let gamma1 = path.pivot_angle_for_drop(drop)?;
    let rel = match kind {
        FaultKind::Outer => g.cage_rad_s(speed_hz),
        FaultKind::Inner => g.inner_relative_rad_s(speed_hz),
    };
    Some(2.0 * (path.half_angle_rad - gamma1) / rel)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nu1007() -> Bearing {
        Bearing::from_toml(include_str!("../../../tables/NU1007.toml")).unwrap()
    }

    #[test]
    fn delta_prime_matches_model_md_table() {
        let b = nu1007();
        for (q, want_um) in [(10.0, 0.0369), (1000.0, 2.326), (2000.0, 4.341)] {
            let d = compression_to_lose_m(&b, q) * 1e6;
            assert!(
                (d / want_um - 1.0).abs() < 0.01,
                "Q = {q}: {d} µm vs {want_um}"
            );
        }
    }

    #[test]
    fn closed_form_intervals_match_model_md_table() {
        let b = nu1007();
        for (q, outer_ms, inner_ms) in [
            (10.0, 1.494, 1.575),
            (1000.0, 0.729, 0.906),
            (2000.0, 0.409, 0.626),
        ] {
            let to = interval_s(&b, FaultKind::Outer, 0.48e-3, q, 4.0).unwrap() * 1e3;
            let ti = interval_s(&b, FaultKind::Inner, 0.50e-3, q, 4.0).unwrap() * 1e3;
            assert!((to / outer_ms - 1.0).abs() < 0.01, "outer {q} N: {to}");
            assert!((ti / inner_ms - 1.0).abs() < 0.01, "inner {q} N: {ti}");
        }
    }

    #[test]
    fn small_fault_never_unloads_at_heavy_load() {
        let b = nu1007();
        assert_eq!(interval_s(&b, FaultKind::Outer, 0.2e-3, 1000.0, 4.0), None);
    }
}
