//! Hertz contact of the rolling elements with clearance (docs/model.md §4), and the bearing force
//! it puts on the rings; and the contact stiffness K of a bearing's geometry when its
//! definition gives none (Palmgren for rollers, Hertz by Hamrock-Brewe for balls).

use estimator_core::kinematics::Geometry;

/// Young's modulus of bearing steel for Hertz contact, Pa.
pub const STEEL_E_PA: f64 = 208e9;
/// Poisson's ratio of bearing steel.
pub const STEEL_POISSON: f64 = 0.3;

/// Palmgren line-contact stiffness of one roller, inner and outer contacts in series,
/// N/m^(10/9), for effective roller length `length_m` (docs/model.md §1.1: δ = 3.84e-5 Q^0.9 /
/// l^0.8 in mm, N).
pub fn palmgren_series_stiffness(length_m: f64) -> f64 {
    let l_mm = length_m * 1e3;
    let n = 10.0 / 9.0;
    let single_n_per_mm = (1.0 / 3.84e-5_f64).powf(n) * l_mm.powf(8.0 / 9.0);
    let series = single_n_per_mm / 2f64.powf(n);
    series * 1000f64.powf(n)
}

/// Hertz point-contact stiffness of one ball, inner and outer contacts in series, N/m^(3/2),
/// by the Hamrock-Brewe approximations (docs/model.md §11), for groove conformities `fi`, `fo`.
pub fn hertz_ball_series_stiffness(g: &Geometry, fi: f64, fo: f64) -> f64 {
    let d = g.element_diameter_m;
    let rb = 0.5 * d;
    let ri = g.inner_race_radius_m();
    let ro = g.outer_race_radius_m();
    let e_eff = STEEL_E_PA / (1.0 - STEEL_POISSON * STEEL_POISSON);
    let contact = |rx: f64, ry: f64| {
        let r = 1.0 / (1.0 / rx + 1.0 / ry);
        let a = ry / rx;
        let k = 1.0339 * a.powf(0.636);
        let ee = 1.0003 + 0.5968 / a;
        let ff = 1.5277 + 0.6023 * a.ln();
        std::f64::consts::PI * k * e_eff * (2.0 * ee * r / 9.0).sqrt() / ff.powf(1.5)
    };
    let ki = contact(rb * ri / (rb + ri), fi * d / (2.0 * fi - 1.0));
    let ko = contact(rb * ro / (ro - rb), fo * d / (2.0 * fo - 1.0));
    (ki.powf(-2.0 / 3.0) + ko.powf(-2.0 / 3.0)).powf(-1.5)
}

/// The load-deflection law `F = K δⁿ` for `δ > 0`, else 0.
#[derive(Debug, Clone, Copy)]
pub struct Contact {
    /// Series contact stiffness K, N/mⁿ.
    pub stiffness: f64,
    /// Exponent n (10/9 rollers, 3/2 balls).
    pub exponent: f64,
    /// Radial clearance c_r, m.
    pub clearance_m: f64,
}

impl Contact {
    /// Element force for compression `delta_m`, N.
    #[inline]
    pub fn force_n(&self, delta_m: f64) -> f64 {
        if delta_m <= 0.0 {
            return 0.0;
        }
        // The model's two exponents get cheaper forms than `powf` (a third of the run time).
        let p = if self.exponent == 1.5 {
            delta_m * delta_m.sqrt()
        } else if self.exponent == 10.0 / 9.0 {
            delta_m * ninth_root(delta_m)
        } else {
            delta_m.powf(self.exponent)
        };
        self.stiffness * p
    }

    /// `dF/dδ = n F / δ`, N/m.
    #[inline]
    pub fn slope_n_per_m(&self, delta_m: f64) -> f64 {
        if delta_m > 0.0 {
            self.exponent * self.force_n(delta_m) / delta_m
        } else {
            0.0
        }
    }
}

/// `x^(1/9)` for finite `x > 0`, to about 1e-14 relative: split off the binary exponent, a
/// quartic first guess on the mantissa (6e-6 relative), one Halley step on `y⁹ = x` (cubic
/// convergence; one division).
#[inline]
pub fn ninth_root(x: f64) -> f64 {
    const TWO_POW_R_9: [f64; 9] = [
        1.0,
        1.080059738892306,
        1.1665290395761165,
        1.2599210498948732,
        1.360790000174377,
        1.4697344922755988,
        1.5874010519681994,
        1.7144879657061456,
        1.8517494245745807,
    ];
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    if biased == 0 || biased == 0x7ff {
        return x.powf(1.0 / 9.0); // subnormal, infinite or NaN
    }
    let e = biased - 1023;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000) - 1.0;
    // Floor division by 9 on a non-negative shift of the exponent (compiles to a multiply).
    let k = (e + 1800) as u64;
    let (q, r) = ((k / 9) as i64 - 200, (k % 9) as usize);
    let scale = f64::from_bits(((q + 1023) as u64) << 52) * TWO_POW_R_9[r];
    let y = (1.000006058988743
        + m * (0.11078044703862973
            + m * (-0.04639465268369232 + m * (0.020870691487691127 + m * -0.005207742943197687))))
        * scale;
    let y2 = y * y;
    let y4 = y2 * y2;
    let y9 = y4 * y4 * y;
    y * (8.0 * y9 + 10.0 * x) / (10.0 * y9 + 8.0 * x)
}

/// Element directions: unit vectors `(cos θ_i, sin θ_i)` for `θ_i = θ₀ + 2πi/Z`, computed by
/// rotating the first one (two trig calls per evaluation rather than 2Z).
#[derive(Debug, Clone)]
pub struct Pitch {
    offsets: Vec<(f64, f64)>,
    offset_angles: Vec<f64>,
}

impl Pitch {
    /// For `Z` equally spaced elements.
    pub fn new(g: &Geometry) -> Self {
        let z = usize::from(g.elements);
        let offset_angles: Vec<f64> = (0..z)
            .map(|i| 2.0 * std::f64::consts::PI * i as f64 / z as f64)
            .collect();
        let offsets = offset_angles.iter().map(|a| (a.cos(), a.sin())).collect();
        Self {
            offsets,
            offset_angles,
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.offsets.len()
    }

    /// Never true (at least 3 elements).
    pub fn is_empty(&self) -> bool {
        self.offsets.is_empty()
    }

    /// Angular offset of element `i` from element 0, rad.
    pub fn offset_rad(&self, i: usize) -> f64 {
        self.offset_angles[i]
    }

    /// `(cos, sin)` of every element's offset from element 0.
    #[inline]
    pub fn offset_dirs(&self) -> &[(f64, f64)] {
        &self.offsets
    }

    /// Iterate `(i, cos θ_i, sin θ_i, offset_i)` given `cos θ₀`, `sin θ₀`.
    #[inline]
    pub fn directions(
        &self,
        c0: f64,
        s0: f64,
    ) -> impl Iterator<Item = (usize, f64, f64, f64)> + '_ {
        self.offsets
            .iter()
            .zip(&self.offset_angles)
            .enumerate()
            .map(move |(i, (&(co, so), &off))| (i, c0 * co - s0 * so, s0 * co + c0 * so, off))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hamrock_brewe_check_values() {
        for (z, d, dp, want) in [
            (9, 7.94e-3, 39.04e-3, 9.41e9),
            (8, 6.746e-3, 28.5e-3, 8.67e9),
            (8, 5.969e-3, 31.62e-3, 8.16e9),
        ] {
            let g = Geometry::new(z, d, dp, 0.0).unwrap();
            let k = hertz_ball_series_stiffness(&g, 0.52, 0.52);
            assert!((k / want - 1.0).abs() < 0.01, "K = {k:e}, want {want:e}");
        }
    }

    #[test]
    fn ninth_root_matches_powf() {
        let mut worst = 0.0f64;
        for k in -3000..3000 {
            let x = 10f64.powf(k as f64 / 200.0); // 1e-15 .. 1e15
            let rel = (ninth_root(x) / x.powf(1.0 / 9.0) - 1.0).abs();
            worst = worst.max(rel);
        }
        assert!(worst < 1e-13, "worst relative error {worst:e}");
        assert!(ninth_root(f64::MIN_POSITIVE / 4.0) > 0.0);
    }
}
