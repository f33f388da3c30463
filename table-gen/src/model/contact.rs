//! Hertz contact of the rolling elements with clearance (MODEL.md §4), and the bearing force
//! it puts on the rings.

use estimator_core::kinematics::Geometry;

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
        // Point contact gets an exact cheaper form than `powf`.
        let p = if self.exponent == 1.5 {
            delta_m * delta_m.sqrt()
        } else {
            delta_m.powf(self.exponent)
        };
        self.stiffness * p
    }

    /// `dF/dδ`, N/m.
    #[inline]
    pub fn slope_n_per_m(&self, delta_m: f64) -> f64 {
        if delta_m > 0.0 {
            self.exponent * self.stiffness * delta_m.powf(self.exponent - 1.0)
        } else {
            0.0
        }
    }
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
