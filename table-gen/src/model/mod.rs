//! The bearing local-fault dynamic model of MODEL.md: fault path (`fault`), Hertz contact
//! (`contact`), static equilibrium (`equilibrium`), the equations of motion and their
//! integration with event location (`dynamics`), and the quasi-static closed form
//! (`quasistatic`).

pub mod contact;
pub mod dynamics;
pub mod equilibrium;
pub mod fault;
pub mod quasistatic;

pub use dynamics::{Events, FaultSpec, Model, ModelError, Outcome, Scenario, Trace};
pub use fault::{Excitation, FaultPath};

/// Version of the model's physics; stored in every table so that a table built by an older
/// model is recognised.
pub const MODEL_VERSION: u32 = 1;
