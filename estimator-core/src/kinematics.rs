//! Rolling-bearing kinematics: characteristic fault frequencies, cage speed and raceway
//! surface speed, for a bearing with a stationary outer ring and pure rolling (no slip).
//!
//! This is the single source of truth for kinematics: the model (`table-gen`) and the
//! estimator both call these functions.

use core::f64::consts::PI;
use core::fmt;

/// Bearing geometry, in metres and radians.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Geometry {
    /// Number of rolling elements `Z`.
    pub elements: u16,
    /// Rolling element (roller or ball) diameter `d`, m.
    pub element_diameter_m: f64,
    /// Pitch diameter `D_p`, m.
    pub pitch_diameter_m: f64,
    /// Contact angle `α`, rad (0 for cylindrical roller and radially loaded deep-groove bearings).
    pub contact_angle_rad: f64,
}

/// Why a [`Geometry`] was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum GeometryError {
    /// Fewer than 3 rolling elements.
    TooFewElements,
    /// A diameter is not a finite positive number.
    NonPositiveDiameter,
    /// The element diameter is not smaller than the pitch diameter.
    ElementTooLarge,
    /// The contact angle is outside `[0, π/2)`.
    BadContactAngle,
    /// A diameter is outside the range of real bearings (0.1 mm to 10 m).
    OutOfRange,
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::TooFewElements => "a bearing needs at least 3 rolling elements",
            Self::NonPositiveDiameter => "element and pitch diameters must be finite and positive",
            Self::ElementTooLarge => "element diameter must be smaller than the pitch diameter",
            Self::BadContactAngle => "contact angle must be in [0, 90) degrees",
            Self::OutOfRange => "diameters must be between 0.1 mm and 10 m",
        })
    }
}

impl core::error::Error for GeometryError {}

/// The characteristic frequencies of a bearing at one shaft speed, Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frequencies {
    /// Shaft rotation frequency `f_r`, Hz.
    pub shaft_hz: f64,
    /// Fundamental train (cage) frequency, Hz.
    pub ftf_hz: f64,
    /// Ball pass frequency, outer race, Hz.
    pub bpfo_hz: f64,
    /// Ball pass frequency, inner race, Hz.
    pub bpfi_hz: f64,
    /// Ball (roller) spin frequency, Hz.
    pub bsf_hz: f64,
}

impl Geometry {
    /// Checked constructor. Diameters in m, contact angle in rad.
    pub fn new(
        elements: u16,
        element_diameter_m: f64,
        pitch_diameter_m: f64,
        contact_angle_rad: f64,
    ) -> Result<Self, GeometryError> {
        let g = Self {
            elements,
            element_diameter_m,
            pitch_diameter_m,
            contact_angle_rad,
        };
        g.validate().map(|()| g)
    }

    /// Check the invariants that [`Geometry::new`] enforces (for values built by hand or
    /// deserialised).
    pub fn validate(&self) -> Result<(), GeometryError> {
        if self.elements < 3 {
            return Err(GeometryError::TooFewElements);
        }
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(self.element_diameter_m) || !pos(self.pitch_diameter_m) {
            return Err(GeometryError::NonPositiveDiameter);
        }
        if self.element_diameter_m >= self.pitch_diameter_m {
            return Err(GeometryError::ElementTooLarge);
        }
        // Bounding the sizes keeps every derived speed and time finite (a forged table with
        // a 1e-300 m bearing would otherwise give infinite intervals).
        let real = |x: f64| (1e-4..=10.0).contains(&x);
        if !real(self.element_diameter_m) || !real(self.pitch_diameter_m) {
            return Err(GeometryError::OutOfRange);
        }
        if !(self.contact_angle_rad.is_finite()
            && self.contact_angle_rad >= 0.0
            && self.contact_angle_rad < PI / 2.0)
        {
            return Err(GeometryError::BadContactAngle);
        }
        Ok(())
    }

    /// `γ = (d / D_p) cos α`, the dimensionless ratio in every kinematic formula.
    pub fn gamma(&self) -> f64 {
        self.element_diameter_m / self.pitch_diameter_m * libm::cos(self.contact_angle_rad)
    }

    /// Pitch radius `R = D_p / 2`, m.
    pub fn pitch_radius_m(&self) -> f64 {
        0.5 * self.pitch_diameter_m
    }

    /// Element radius `r = d / 2`, m.
    pub fn element_radius_m(&self) -> f64 {
        0.5 * self.element_diameter_m
    }

    /// Outer raceway radius `R_o = R + r`, m.
    pub fn outer_race_radius_m(&self) -> f64 {
        self.pitch_radius_m() + self.element_radius_m()
    }

    /// Inner raceway radius `R_i = R − r`, m.
    pub fn inner_race_radius_m(&self) -> f64 {
        self.pitch_radius_m() - self.element_radius_m()
    }

    /// Cage angular speed `ω_c = ω_s (1 − γ) / 2`, rad/s, for shaft speed `shaft_hz`.
    pub fn cage_rad_s(&self, shaft_hz: f64) -> f64 {
        2.0 * PI * shaft_hz * 0.5 * (1.0 - self.gamma())
    }

    /// Angular speed of an inner-ring point relative to the cage, `ω_s − ω_c`, rad/s.
    pub fn inner_relative_rad_s(&self, shaft_hz: f64) -> f64 {
        2.0 * PI * shaft_hz - self.cage_rad_s(shaft_hz)
    }

    /// Raceway surface speed relative to the rolling elements, m/s:
    /// `v = R_o ω_c = R_i (ω_s − ω_c)` (equal on both rings under pure rolling with α = 0).
    ///
    /// This converts a time spent crossing a fault into an arc length on the raceway.
    pub fn surface_speed_m_s(&self, shaft_hz: f64) -> f64 {
        self.outer_race_radius_m() * self.cage_rad_s(shaft_hz)
    }

    /// Characteristic frequencies at shaft speed `shaft_hz` (Hz).
    pub fn frequencies(&self, shaft_hz: f64) -> Frequencies {
        let g = self.gamma();
        let z = f64::from(self.elements);
        let ratio = self.pitch_diameter_m / self.element_diameter_m;
        Frequencies {
            shaft_hz,
            ftf_hz: 0.5 * shaft_hz * (1.0 - g),
            bpfo_hz: 0.5 * z * shaft_hz * (1.0 - g),
            bpfi_hz: 0.5 * z * shaft_hz * (1.0 + g),
            bsf_hz: 0.5 * ratio * shaft_hz * (1.0 - g * g),
        }
    }
}

/// Shaft speeds the estimator (and its speed search) accepts, Hz: 1 mHz to 10 kHz, the
/// table format's speed domain. Below it the interval of a subnormal speed is infinite.
pub const SPEED_RANGE_HZ: (f32, f32) = (1e-3, 1e4);

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn nu1007() -> Geometry {
        Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap()
    }

    #[test]
    fn nu1007_frequencies_match_paper() {
        let f = nu1007().frequencies(4.0);
        assert!((f.bpfo_hz - 27.71).abs() / 27.71 < 5e-4);
        assert!((f.bpfi_hz - 36.29).abs() / 36.29 < 5e-4);
        assert!((f.ftf_hz - 1.731959).abs() < 1e-5);
        assert!((f.bsf_hz - 14.655).abs() < 1e-3);
        assert!((f.bpfo_hz + f.bpfi_hz - 64.0).abs() < 1e-9);
    }

    #[test]
    fn surface_speed_is_the_same_on_both_rings() {
        let g = nu1007();
        let v_outer = g.surface_speed_m_s(4.0);
        let v_inner = g.inner_race_radius_m() * g.inner_relative_rad_s(4.0);
        assert!((v_outer - 0.299261).abs() < 1e-6);
        assert!((v_outer - v_inner).abs() < 1e-12);
    }

    #[test]
    fn cwru_6205_ratios() {
        let g = Geometry::new(9, 7.94e-3, 39.04e-3, 0.0).unwrap();
        let f = g.frequencies(1.0);
        assert!((f.bpfo_hz - 3.5848).abs() < 1e-3);
        assert!((f.bpfi_hz - 5.4152).abs() < 1e-3);
    }

    #[test]
    fn rejects_bad_geometry() {
        assert_eq!(
            Geometry::new(2, 1e-3, 10e-3, 0.0),
            Err(GeometryError::TooFewElements)
        );
        assert_eq!(
            Geometry::new(8, 10e-3, 10e-3, 0.0),
            Err(GeometryError::ElementTooLarge)
        );
        assert_eq!(
            Geometry::new(8, -1.0, 10e-3, 0.0),
            Err(GeometryError::NonPositiveDiameter)
        );
        assert_eq!(
            Geometry::new(8, 1e-3, f64::NAN, 0.0),
            Err(GeometryError::NonPositiveDiameter)
        );
        assert_eq!(
            Geometry::new(8, 1e-301, 1e-300, 0.0),
            Err(GeometryError::OutOfRange)
        );
    }
}
