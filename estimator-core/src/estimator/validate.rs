//! The checks [`Estimator::configure`](super::Estimator::configure) and the setters make
//! before anything changes: each parameter in its range, or a [`ConfigError`] naming it.

use super::{Config, ConfigError};
use crate::kinematics::SPEED_RANGE_HZ;

/// The tuning fields of `cfg`, each in its range ([`ConfigError::BadParameter`] names the
/// first that is not).
pub(super) fn check_tuning(cfg: &Config, hist: usize) -> Result<(), ConfigError> {
    let pos = |x: f32| x.is_finite() && x > 0.0;
    let nonneg = |x: f32| x.is_finite() && x >= 0.0;
    let fraction = |x: f32| nonneg(x) && x < 1.0;
    let checks = [
        (pos(cfg.learning_s), "learning_s"),
        (pos(cfg.snr_threshold_db + 100.0), "snr_threshold_db"),
        (pos(cfg.threshold_k), "threshold_k"),
        (pos(cfg.outlier_k), "outlier_k"),
        (nonneg(cfg.min_gap_s), "min_gap_s"),
        (cfg.min_pulses >= 1 && cfg.min_pulses <= hist, "min_pulses"),
        (cfg.clip_level.is_none_or(pos), "clip_level"),
        (fraction(cfg.load_tolerance), "load_tolerance"),
        (fraction(cfg.speed_tolerance), "speed_tolerance"),
        (nonneg(cfg.timing_tolerance_s), "timing_tolerance_s"),
        (cfg.silent_s.is_none_or(pos), "silent_s"),
        (pos(cfg.max_interval_cv), "max_interval_cv"),
        (cfg.max_decimation >= 1, "max_decimation"),
        (
            cfg.locate.fraction().is_none_or(|f| f > 0.0 && f < 1.0),
            "locate",
        ),
        (
            pos(cfg.max_evidence_age_periods),
            "max_evidence_age_periods",
        ),
        (
            cfg.speed_span
                .is_none_or(|s| pos(s) && s < crate::speed::MAX_SPAN),
            "speed_span",
        ),
    ];
    match checks.iter().find(|(ok, _)| !ok) {
        Some(&(_, name)) => Err(ConfigError::BadParameter(name)),
        None => Ok(()),
    }
}

pub(super) fn check_speed(shaft_hz: f32) -> Result<(), ConfigError> {
    if shaft_hz.is_finite() && shaft_hz >= SPEED_RANGE_HZ.0 && shaft_hz <= SPEED_RANGE_HZ.1 {
        Ok(())
    } else {
        Err(ConfigError::BadSpeed)
    }
}

pub(super) fn check_load(load_n: f32) -> Result<(), ConfigError> {
    if load_n.is_finite() && load_n >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::BadLoad)
    }
}
