//! The Dormand–Prince 5(4) embedded Runge–Kutta pair (Dormand & Prince 1980; Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, §II.5 and §II.6) on the model's 8-component state, with its
//! 4th-order continuous extension (dense output) and the step-size controller.
//!
//! This file is only the numerical method: one trial step, its local error estimate, the
//! interpolant over an accepted step, and the next step size. Where steps end (the kinematic
//! events, the located compression events) is decided by `adaptive.rs`.
//!
//! Units: the state is `[x_s, y_s, x_h, y_h]` in m followed by their velocities in m/s; time
//! in s.

/// The model's state: rotor and seat displacements (m), then their velocities (m/s).
pub type State = [f64; 8];

/// Nodes `c_i` of the seven stages.
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A21: f64 = 0.2;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
/// 5th-order weights (also the last stage's row: the pair is FSAL).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
/// 5th- minus 4th-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
/// Dense-output weights (Hairer's `contd5`).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Error-control settings of the adaptive integrator. They are part of a table's definition
/// (`Bearing::definition_hash`): the table bytes are a pure function of the bearing file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance on the local error of each state component, per step.
    pub rtol: f64,
    /// Absolute tolerance on the local error of a displacement, m.
    pub atol_m: f64,
    /// Absolute tolerance on the local error of a velocity, m/s.
    pub atol_m_s: f64,
    /// Width of the bracket to which a loss or regain of compression is located, s.
    pub event_s: f64,
    /// Largest step, s (also bounds how far apart the compression is sampled for sign changes).
    pub max_step_s: f64,
}

impl Tolerances {
    /// The defaults used for tables and `simulate`: intervals within 0.1 % (or 0.5 µs) of
    /// fixed-step RK4 at 0.2 µs over the NU1007 grid (`tests/tests/adaptive_accuracy.rs`).
    pub const DEFAULT: Self = Self {
        rtol: 1e-4,
        atol_m: 1e-11,
        atol_m_s: 1e-6,
        event_s: 1e-10,
        max_step_s: 5e-5,
    };

    /// Whether every value is finite and positive.
    pub fn is_valid(&self) -> bool {
        [
            self.rtol,
            self.atol_m,
            self.atol_m_s,
            self.event_s,
            self.max_step_s,
        ]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0)
            && self.max_step_s <= 1e-3
    }

    /// The error of one trial step in units of the tolerance (accept when ≤ 1): the largest
    /// over the components of |error| / (atol + rtol·max(|y₀|, |y₁|)).
    pub fn error_ratio(&self, y0: &State, y1: &State, err: &State) -> f64 {
        let mut worst = 0.0f64;
        for i in 0..8 {
            let atol = if i < 4 { self.atol_m } else { self.atol_m_s };
            let sc = atol + self.rtol * y0[i].abs().max(y1[i].abs());
            worst = worst.max(err[i].abs() / sc);
        }
        worst
    }
}

/// One trial step from `t0` over `h`.
#[derive(Debug, Clone, Copy)]
pub struct Trial {
    /// The 5th-order solution at `t0 + h`.
    pub y1: State,
    /// `f(t0 + h, y1)`: the first stage of the next step (FSAL).
    pub k7: State,
    /// Local error estimate (5th − 4th order), per component.
    pub err: State,
    k: [State; 6],
}

#[inline]
fn comb(y: &State, h: f64, terms: &[(f64, &State)]) -> State {
    let mut out = *y;
    for (w, k) in terms {
        let hw = h * w;
        for i in 0..8 {
            out[i] += hw * k[i];
        }
    }
    out
}

/// Take one trial step of the pair. `k1 = f(t0, y0)`; `f(t, y)` is the right-hand side.
#[inline]
pub fn trial<F: FnMut(f64, &State) -> State + ?Sized>(
    f: &mut F,
    t0: f64,
    y0: &State,
    k1: &State,
    h: f64,
) -> Trial {
    let k2 = f(t0 + C[1] * h, &comb(y0, h, &[(A21, k1)]));
    let k3 = f(t0 + C[2] * h, &comb(y0, h, &[(A31, k1), (A32, &k2)]));
    let k4 = f(
        t0 + C[3] * h,
        &comb(y0, h, &[(A41, k1), (A42, &k2), (A43, &k3)]),
    );
    let k5 = f(
        t0 + C[4] * h,
        &comb(y0, h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
    );
    let k6 = f(
        t0 + h,
        &comb(
            y0,
            h,
            &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
        ),
    );
    let y1 = comb(
        y0,
        h,
        &[(B1, k1), (B3, &k3), (B4, &k4), (B5, &k5), (B6, &k6)],
    );
    let k7 = f(t0 + h, &y1);
    let mut err = [0.0; 8];
    for i in 0..8 {
        err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
    }
    Trial {
        y1,
        k7,
        err,
        k: [*k1, k2, k3, k4, k5, k6],
    }
}

/// The continuous extension over an accepted step: `y(t0 + θh)` for θ in [0, 1], 4th order.
#[derive(Debug, Clone, Copy)]
pub struct Dense {
    /// Step start, s.
    pub t0: f64,
    /// Step length, s.
    pub h: f64,
    r: [State; 5],
}

impl Dense {
    /// The interpolant of an accepted trial step from `(t0, y0)`.
    pub fn new(t0: f64, h: f64, y0: &State, tr: &Trial) -> Self {
        let [k1, _, k3, k4, k5, k6] = &tr.k;
        let k7 = &tr.k7;
        let mut r = [[0.0; 8]; 5];
        for i in 0..8 {
            let ydiff = tr.y1[i] - y0[i];
            let bspl = h * k1[i] - ydiff;
            r[0][i] = y0[i];
            r[1][i] = ydiff;
            r[2][i] = bspl;
            r[3][i] = ydiff - h * k7[i] - bspl;
            r[4][i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        Self { t0, h, r }
    }

    /// Component `i` at time `t` (within the step).
    #[inline]
    pub fn at(&self, i: usize, t: f64) -> f64 {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let r = &self.r;
        r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])))
    }

    /// The whole state at time `t` (within the step).
    pub fn state(&self, t: f64) -> State {
        let mut y = [0.0; 8];
        for (i, v) in y.iter_mut().enumerate() {
            *v = self.at(i, t);
        }
        y
    }
}

/// The next step after a trial of error ratio `ratio` (≤ 1 accepted): the usual
/// `0.9·ratio^(−1/5)`, at most ×5 after an accepted step and ×1 after a rejected one, at least
/// ×0.2.
#[inline]
pub fn next_step(h: f64, ratio: f64, accepted: bool) -> f64 {
    let grow = if accepted { 5.0 } else { 1.0 };
    let fac = if ratio <= 0.0 {
        grow
    } else {
        (0.9 * ratio.powf(-0.2)).clamp(0.2, grow)
    };
    h * fac
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −ω² y on the first component pair: the step error shrinks as h⁵ per step and the
    /// dense output matches the exact solution inside the step.
    #[test]
    fn harmonic_oscillator_order_and_dense_output() {
        let w = 2.0 * std::f64::consts::PI * 1000.0;
        let mut f = |_t: f64, y: &State| {
            let mut d = [0.0; 8];
            d[0] = y[4];
            d[4] = -w * w * y[0];
            d
        };
        let exact = |t: f64| (w * t).cos();
        let mut y0 = [0.0; 8];
        y0[0] = 1.0;
        let k1 = f(0.0, &y0);
        let err_at = |h: f64, f: &mut dyn FnMut(f64, &State) -> State| {
            let tr = trial(f, 0.0, &y0, &k1, h);
            (tr.y1[0] - exact(h)).abs()
        };
        let e1 = err_at(2e-5, &mut f);
        let e2 = err_at(1e-5, &mut f);
        let order = (e1 / e2).log2();
        assert!(order > 5.5, "local order {order}"); // local error O(h^6)
        let h = 5e-5;
        let tr = trial(&mut f, 0.0, &y0, &k1, h);
        let d = Dense::new(0.0, h, &y0, &tr);
        for k in 0..=10 {
            let t = h * k as f64 / 10.0;
            assert!(
                (d.at(0, t) - exact(t)).abs() < 1e-6,
                "θ = {}",
                k as f64 / 10.0
            );
        }
        assert_eq!(d.at(0, h), tr.y1[0]);
        assert!(tr.err[0].abs() > 0.0 && tr.err[0].abs() < 1e-5);
    }

    #[test]
    fn controller_bounds() {
        assert_eq!(next_step(1.0, 0.0, true), 5.0);
        assert_eq!(next_step(1.0, 1e9, false), 0.2);
        assert!(next_step(1.0, 2.0, false) < 1.0);
        assert!(Tolerances::DEFAULT.is_valid());
    }
}
