//! The bearing local-fault dynamic model of docs/model.md: the fault path (`spall_path`),
//! Hertz contact (`contact`), static equilibrium (`equilibrium`), what a run takes and gives
//! (`scenario`), the equations of motion and their integration with event location
//! (`dynamics`: fixed-step RK4; `dopri` and `adaptive`:
//! error-controlled Dormand–Prince 5(4) landing on the kinematic events), and the
//! quasi-static closed form (`quasistatic`).

mod adaptive;
pub mod contact;
pub mod dopri;
pub mod dynamics;
pub mod equilibrium;
pub mod quasistatic;
pub mod scenario;
pub mod spall_path;

pub use dopri::Tolerances;
pub use dynamics::Model;
pub use scenario::{
    Events, FaultSpec, Integrator, ModelError, Outcome, Scenario, StepCount, Trace,
};
pub use spall_path::{Excitation, FaultPath};

/// Version of the model's physics; stored in every table so that a table built by an older
/// model is recognised.
pub const MODEL_VERSION: u32 = 1;
