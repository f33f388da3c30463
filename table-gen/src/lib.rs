//! table-gen: the bearing local-fault dynamic model (MODEL.md) and the sweeps that turn it
//! into calibration tables.
pub use estimator_core::kinematics;
