//! What one run of the model takes and gives: the operating point ([`Scenario`], its
//! [`FaultSpec`] and [`Integrator`]), the four events of a passage over the fault
//! ([`Events`]), the recorded time histories ([`Trace`]), the integrator's work
//! ([`StepCount`]), the whole result ([`Outcome`]) and why a run fails ([`ModelError`]).

use estimator_core::table::FaultKind;

use super::dopri::Tolerances;
use super::equilibrium::EquilibriumError;
use super::spall_path::Excitation;

/// The fault of a scenario.
#[derive(Debug, Clone, Copy)]
pub struct FaultSpec {
    /// Which ring.
    pub kind: FaultKind,
    /// Length along the raceway, m.
    pub size_m: f64,
    /// Excitation law.
    pub excitation: Excitation,
}

/// One operating point to simulate.
#[derive(Debug, Clone, Copy)]
pub struct Scenario {
    /// The fault, or `None` for a healthy bearing.
    pub fault: Option<FaultSpec>,
    /// Radial load on the rotor along +y, N.
    pub load_n: f64,
    /// Shaft speed, Hz.
    pub speed_hz: f64,
    /// Add the back-edge impact force (docs/model.md §4.1).
    pub impact: bool,
    /// `Integrator::Rk4`: the step, s. `Integrator::Adaptive`: the step of a recorded trace
    /// (the integrator chooses its own steps), s.
    pub dt_s: f64,
    /// How the equations of motion are integrated.
    pub integrator: Integrator,
}

/// The time integrator of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical RK4 at the fixed step `Scenario::dt_s` (the paper's method; the reference the
    /// adaptive integrator is checked against).
    Rk4,
    /// Dormand–Prince 5(4) with error control, steps landing on the kinematic events and the
    /// compression events located by root finding (`adaptive.rs`).
    Adaptive(Tolerances),
}

impl Default for Integrator {
    fn default() -> Self {
        Self::Adaptive(Tolerances::DEFAULT)
    }
}

/// Work done by a run's integrator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepCount {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected trial steps (adaptive only).
    pub rejected: u64,
    /// Evaluations of the right-hand side (not counting those for a recorded trace).
    pub rhs_evals: u64,
}

/// Times of the four events of one passage, s (`None` where the event does not occur).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Events {
    /// The element's contact point reaches the front edge.
    pub enter: Option<f64>,
    /// The element's compression drops to zero.
    pub lose: Option<f64>,
    /// The element's compression rises above zero again.
    pub regain: Option<f64>,
    /// The element leaves the fault.
    pub leave: Option<f64>,
}

impl Events {
    /// The dual-impulse interval, regain − lose, s.
    pub fn interval_s(&self) -> Option<f64> {
        match (self.lose, self.regain) {
            (Some(l), Some(r)) => Some(r - l),
            _ => None,
        }
    }
}

/// Time histories recorded at every RK4 step, or at the output step of the adaptive integrator.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Step, s.
    pub dt_s: f64,
    /// Time, s.
    pub t_s: Vec<f64>,
    /// Seat acceleration along y (the load direction), m/s².
    pub seat_accel_y_m_s2: Vec<f64>,
    /// Seat acceleration along x, m/s².
    pub seat_accel_x_m_s2: Vec<f64>,
    /// Additional displacement of element 0 (the one placed to meet the fault first), m.
    pub additional_displacement_m: Vec<f64>,
    /// Compression of element 0, m (negative when it has lost contact).
    pub compression_m: Vec<f64>,
}

impl Trace {
    /// An empty trace at step `dt_s` with room for `samples` samples in every history.
    pub fn with_capacity(dt_s: f64, samples: usize) -> Self {
        Self {
            dt_s,
            t_s: Vec::with_capacity(samples),
            seat_accel_y_m_s2: Vec::with_capacity(samples),
            seat_accel_x_m_s2: Vec::with_capacity(samples),
            additional_displacement_m: Vec::with_capacity(samples),
            compression_m: Vec::with_capacity(samples),
        }
    }
}

/// What a simulation produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Events of the first passage of element 0 over the fault.
    pub events: Events,
    /// Events of every complete passage of any element during the run, in time order.
    pub passages: Vec<Events>,
    /// Static compression of the element at the fault position, before the fault acts, m.
    pub static_compression_m: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Recorded histories, if asked for.
    pub trace: Option<Trace>,
    /// Steps the integrator took.
    pub steps: StepCount,
}

/// Why a simulation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// An operating-point value is out of range.
    #[error("bad scenario: {0}")]
    BadScenario(String),
    /// The static problem has no solution.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// The state became non-finite (step too large for the stiffness).
    #[error("integration diverged at t = {t_s} s; use a smaller step")]
    Diverged {
        /// Time at which it happened, s.
        t_s: f64,
    },
}
