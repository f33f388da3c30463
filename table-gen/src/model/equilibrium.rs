//! Static equilibrium of the rotor and seat under the radial load (docs/model.md §5), by Newton
//! iteration on the ring-to-ring displacement with nalgebra.

use nalgebra::{Matrix2, Vector2};

use super::contact::{Contact, Pitch};

/// Solution of the static problem, SI.
#[derive(Debug, Clone, Copy)]
pub struct Equilibrium {
    /// Rotor displacement (x, y), m.
    pub rotor_m: [f64; 2],
    /// Seat displacement (x, y), m.
    pub seat_m: [f64; 2],
    /// Ring-to-ring displacement `e = q_s − q_h`, m.
    pub relative_m: [f64; 2],
    /// Newton iterations used.
    pub iterations: u32,
}

/// Why the static problem could not be solved.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// Newton did not converge (for example a load too small to close the clearance).
    #[error("static equilibrium did not converge")]
    NoConvergence,
}

/// The bearing's force on the inner ring direction and its Jacobian, for relative displacement
/// `e`, elements at angle `theta0 + 2πi/Z`.
fn bearing_force(
    contact: &Contact,
    pitch: &Pitch,
    theta0: f64,
    e: Vector2<f64>,
) -> (Vector2<f64>, Matrix2<f64>) {
    let (s0, c0) = theta0.sin_cos();
    let mut f = Vector2::zeros();
    let mut j = Matrix2::zeros();
    for (_, c, s, _) in pitch.directions(c0, s0) {
        let delta = e.x * c + e.y * s - contact.clearance_m;
        if delta > 0.0 {
            let q = contact.force_n(delta);
            let k = contact.slope_n_per_m(delta);
            f += Vector2::new(q * c, q * s);
            j += k * Matrix2::new(c * c, c * s, c * s, s * s);
        }
    }
    (f, j)
}

/// Solve `F_b(e) + k_s (e + F_b(e)/k_h) = Q` for the elements at `theta0 + 2πi/Z`.
pub fn solve(
    contact: &Contact,
    pitch: &Pitch,
    theta0: f64,
    rotor_stiffness: f64,
    seat_stiffness: f64,
    load_n: [f64; 2],
) -> Result<Equilibrium, EquilibriumError> {
    let q = Vector2::new(load_n[0], load_n[1]);
    // Start from the rigid-ring estimate along the load (docs/model.md §5).
    let qn = q.norm().max(1e-9);
    let s_sum: f64 = {
        let (s0, c0) = theta0.sin_cos();
        let dir = q / qn;
        pitch
            .directions(c0, s0)
            .map(|(_, c, s, _)| {
                // x^(n+1) = x · F(x)/K, without `powf`.
                let x = c * dir.x + s * dir.y;
                if x > 0.0 {
                    x * contact.force_n(x) / contact.stiffness
                } else {
                    0.0
                }
            })
            .sum::<f64>()
            .max(1.0)
    };
    let start =
        (qn / (contact.stiffness * s_sum)).powf(1.0 / contact.exponent) + contact.clearance_m;
    let mut e = q / qn * start;
    let residual = |e: Vector2<f64>| {
        let (fb, jb) = bearing_force(contact, pitch, theta0, e);
        let g = fb + rotor_stiffness * (e + fb / seat_stiffness) - q;
        let jac =
            jb * (1.0 + rotor_stiffness / seat_stiffness) + Matrix2::identity() * rotor_stiffness;
        (g, jac, fb)
    };
    let scale = qn.max(1.0);
    for it in 0..200 {
        let (g, jac, fb) = residual(e);
        if g.norm() <= 1e-11 * scale {
            let seat = fb / seat_stiffness;
            let rotor = e + seat;
            return Ok(Equilibrium {
                rotor_m: [rotor.x, rotor.y],
                seat_m: [seat.x, seat.y],
                relative_m: [e.x, e.y],
                iterations: it,
            });
        }
        let step = jac.lu().solve(&g).ok_or(EquilibriumError::NoConvergence)?;
        // Damped Newton: halve the step until the residual falls.
        let mut lambda = 1.0;
        let g0 = g.norm();
        loop {
            let trial = e - lambda * step;
            if residual(trial).0.norm() < g0 || lambda < 1e-6 {
                e = trial;
                break;
            }
            lambda *= 0.5;
        }
    }
    Err(EquilibriumError::NoConvergence)
}
