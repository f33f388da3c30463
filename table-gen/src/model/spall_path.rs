//! The fault *path*: the excitation a local fault (a spall) imposes on a rolling element as it
//! rolls over it. (Which kind of fault a signal shows, outer or inner race, is decided in
//! `estimator_core::fault`; this module is the geometry of the path once the kind is given.)
//!
//! The path is the *additional displacement* `H(Δ)` of docs/model.md §3 (exact pivot path
//! about the fault edges, limited by the fault depth) and the two traditional excitations of §8
//! (rectangular step, half sine) for comparison.

use std::f64::consts::PI;

use estimator_core::kinematics::Geometry;
use estimator_core::table::FaultKind;

/// How the fault displaces an element that is over it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Excitation {
    /// The paper's model: the element's centre pivots about the front edge, then the back edge.
    Paper,
    /// Rectangular step of depth `amplitude_m` over the whole fault span.
    Step {
        /// Step depth, m.
        amplitude_m: f64,
    },
    /// Half sine `A cos(πΔ / 2β)` over the fault span.
    HalfSine {
        /// Peak depth `A`, m.
        amplitude_m: f64,
    },
}

/// A local fault on one raceway: where it is, how long and deep, and its excitation law.
#[derive(Debug, Clone, Copy)]
pub struct FaultPath {
    /// Which ring carries the fault.
    pub kind: FaultKind,
    /// Fault length along the raceway (rolling direction), m.
    pub length_m: f64,
    /// Fault depth, m.
    pub depth_m: f64,
    /// Half-angle of the fault seen from the bearing centre, `β = L / (2 R_race)`, rad.
    pub half_angle_rad: f64,
    /// Excitation law.
    pub excitation: Excitation,
    race_radius_m: f64,
    element_radius_m: f64,
    pitch_radius_m: f64,
}

impl FaultPath {
    /// A fault of `length_m` and `depth_m` on the `kind` raceway of a bearing of geometry `g`.
    pub fn new(
        g: &Geometry,
        kind: FaultKind,
        length_m: f64,
        depth_m: f64,
        excitation: Excitation,
    ) -> Self {
        let race_radius_m = match kind {
            FaultKind::Outer => g.outer_race_radius_m(),
            FaultKind::Inner => g.inner_race_radius_m(),
        };
        Self {
            kind,
            length_m,
            depth_m,
            half_angle_rad: 0.5 * length_m / race_radius_m,
            excitation,
            race_radius_m,
            element_radius_m: g.element_radius_m(),
            pitch_radius_m: g.pitch_radius_m(),
        }
    }

    /// Raceway radius at the contact, m.
    pub fn race_radius_m(&self) -> f64 {
        self.race_radius_m
    }

    /// Radial position of the element centre while pivoting on an edge, as a function of the
    /// angle `γ` between the element centre and the edge (docs/model.md §3), m.
    #[inline]
    fn pivot_rho(&self, gamma: f64) -> f64 {
        let (r, rr) = (self.element_radius_m, self.race_radius_m);
        let (sin, cos) = small_sin_cos(gamma);
        let s = rr * sin;
        let root = (r * r - s * s).max(0.0).sqrt();
        match self.kind {
            FaultKind::Outer => rr * cos - root,
            FaultKind::Inner => rr * cos + root,
        }
    }

    /// Geometric additional displacement of the pivot path at pivot angle `γ`, before the depth
    /// limit, m. Zero at the edge (`γ = 0`), largest at the fault centre.
    pub fn pivot_drop_m(&self, gamma: f64) -> f64 {
        match self.kind {
            FaultKind::Outer => self.pivot_rho(gamma) - self.pitch_radius_m,
            FaultKind::Inner => self.pitch_radius_m - self.pivot_rho(gamma),
        }
    }

    /// Largest drop of the paper's pivot path (at the fault centre), limited by the depth, m.
    pub fn max_drop_m(&self) -> f64 {
        self.pivot_drop_m(self.half_angle_rad).min(self.depth_m)
    }

    /// `H(Δ)`: the additional displacement of an element whose angle relative to the fault
    /// centre is `delta_rad` (wrapped to (−π, π]), m. Zero outside the fault.
    #[inline]
    pub fn displacement_m(&self, delta_rad: f64) -> f64 {
        let beta = self.half_angle_rad;
        let a = delta_rad.abs();
        if a >= beta {
            return 0.0;
        }
        match self.excitation {
            Excitation::Paper => self.pivot_drop_m(beta - a).min(self.depth_m),
            Excitation::Step { amplitude_m } => amplitude_m,
            Excitation::HalfSine { amplitude_m } => amplitude_m * (0.5 * PI * a / beta).cos(),
        }
    }

    /// Pivot angle `γ₁` at which the path has dropped by `drop_m` (bisection on the exact
    /// path), or `None` if the path never drops that far.
    pub fn pivot_angle_for_drop(&self, drop_m: f64) -> Option<f64> {
        if drop_m <= 0.0 {
            return Some(0.0);
        }
        if self.max_drop_m() < drop_m {
            return None;
        }
        let (mut lo, mut hi) = (0.0, self.half_angle_rad);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.pivot_drop_m(mid) < drop_m {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-15 {
                break;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// Radial speed of the element centre just before it meets the back edge, per unit of
    /// relative angular speed: `|dρ/dγ|` at `γ = β`, m/rad (docs/model.md §4.1).
    pub fn edge_slope_m_per_rad(&self) -> f64 {
        let h = 1e-7 * self.half_angle_rad.max(1e-9);
        let b = self.half_angle_rad;
        ((self.pivot_rho(b) - self.pivot_rho(b - h)) / h).abs()
    }
}

/// `(sin γ, cos γ)`; for the small pivot angles of a local fault (|γ| ≤ 0.5 rad) by their
/// Taylor series to γ¹⁵ (exact to rounding, and cheaper than the library calls that
/// evaluating the path at every right-hand side would otherwise cost).
#[inline]
pub fn small_sin_cos(g: f64) -> (f64, f64) {
    if g.abs() > 0.5 {
        return g.sin_cos();
    }
    let x = g * g;
    let sin = g
        * (1.0
            - x / 6.0
                * (1.0
                    - x / 20.0
                        * (1.0
                            - x / 42.0
                                * (1.0
                                    - x / 72.0
                                        * (1.0
                                            - x / 110.0
                                                * (1.0 - x / 156.0 * (1.0 - x / 210.0)))))));
    let cos = 1.0
        - x / 2.0
            * (1.0
                - x / 12.0
                    * (1.0
                        - x / 30.0
                            * (1.0
                                - x / 56.0
                                    * (1.0 - x / 90.0 * (1.0 - x / 132.0 * (1.0 - x / 182.0))))));
    (sin, cos)
}

/// Wrap an angle to (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nu1007() -> Geometry {
        Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap()
    }

    #[test]
    fn pivot_path_depths_match_model_md() {
        let g = nu1007();
        let outer = FaultPath::new(&g, FaultKind::Outer, 0.48e-3, 1e-4, Excitation::Paper);
        assert!(
            (outer.max_drop_m() - 7.826e-6).abs() < 0.01e-6,
            "{}",
            outer.max_drop_m()
        );
        let inner = FaultPath::new(&g, FaultKind::Inner, 0.50e-3, 1e-4, Excitation::Paper);
        assert!(
            (inner.max_drop_m() - 11.117e-6).abs() < 0.01e-6,
            "{}",
            inner.max_drop_m()
        );
    }

    #[test]
    fn path_is_zero_outside_and_at_edges() {
        let g = nu1007();
        let f = FaultPath::new(&g, FaultKind::Outer, 0.48e-3, 1e-4, Excitation::Paper);
        let b = f.half_angle_rad;
        assert_eq!(f.displacement_m(b), 0.0);
        assert_eq!(f.displacement_m(-1.5 * b), 0.0);
        assert!(f.displacement_m(0.999 * b) < 1e-9);
        assert!(f.displacement_m(0.0) > 7e-6);
    }

    #[test]
    fn depth_limits_the_drop() {
        let g = nu1007();
        let f = FaultPath::new(&g, FaultKind::Outer, 0.48e-3, 5e-6, Excitation::Paper);
        assert_eq!(f.displacement_m(0.0), 5e-6);
    }

    #[test]
    fn impact_slope_gives_model_md_impulse() {
        // docs/model.md §4.1: J = 2.55e-5 N s at 1 Hz for 0.48 mm outer (radial speed jump
        // 9.8 mm/s).
        let g = nu1007();
        let f = FaultPath::new(&g, FaultKind::Outer, 0.48e-3, 1e-4, Excitation::Paper);
        let dv = 2.0 * g.cage_rad_s(1.0) * f.edge_slope_m_per_rad();
        assert!((dv - 9.8e-3).abs() < 0.2e-3, "dv = {dv}");
        assert!((2.605e-3 * dv - 2.55e-5).abs() < 0.06e-5);
    }

    #[test]
    fn small_sin_cos_matches_libm() {
        for k in -1000..=1000 {
            let g = k as f64 * 6e-4;
            let (s, c) = small_sin_cos(g);
            assert!((s - g.sin()).abs() <= 1e-15 * g.abs(), "sin {g}");
            assert!((c - g.cos()).abs() <= 1e-15, "cos {g}");
        }
    }

    #[test]
    fn wrap_is_in_range() {
        for a in [-10.0, -PI, 0.0, PI, 7.0, 100.0] {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(
                ((a - w) / (2.0 * PI)).fract().abs() < 1e-9
                    || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-9
            );
        }
    }
}
