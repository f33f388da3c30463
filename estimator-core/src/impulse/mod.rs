//! Pulses on the envelope: [`detect`] finds the fault pulses (an adaptive threshold over the
//! envelope's noise floor) and captures each one; [`timing`] times the two impulses inside a
//! capture (losing contact at the entry, regaining it at the exit edge), the dual-impulse
//! interval of docs/model.md §6.

pub mod detect;
pub mod timing;

pub use detect::{
    DetectorConfig, DetectorError, PulseDetector, PulseEvent, Trigger, QUARTILE_GAIN,
    RAYLEIGH_MEAN, RAYLEIGH_MEAN_ABS_DEV, RAYLEIGH_Q25,
};
pub use timing::{
    dual_impulse, interpolate_sq, refine, DualImpulse, Locate, Refine, TimingConfig, TimingError,
    DEFAULT_MAX_VALLEY, SINC_HALF,
};
pub(crate) use timing::{min_over, refine_log_parabolic, rise};
