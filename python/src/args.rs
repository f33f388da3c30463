//! Arguments as Python gives them: fault kinds by name, files as `str` or `os.PathLike`,
//! numbers that must be finite.

use std::path::PathBuf;

use estimator_core::estimator::FaultSelect;
use estimator_core::table::FaultKind;
use pyo3::prelude::*;

use crate::errors;

/// `"outer"` or `"inner"`.
pub fn kind(name: &str) -> PyResult<FaultKind> {
    match name {
        "outer" => Ok(FaultKind::Outer),
        "inner" => Ok(FaultKind::Inner),
        _ => Err(errors::config(format!(
            "fault kind must be 'outer' or 'inner', got {name:?}"
        ))),
    }
}

/// `"auto"`, `"outer"` or `"inner"`.
pub fn select(name: &str) -> PyResult<FaultSelect> {
    match name {
        "auto" => Ok(FaultSelect::Auto),
        "outer" => Ok(FaultSelect::Outer),
        "inner" => Ok(FaultSelect::Inner),
        _ => Err(errors::config(format!(
            "fault must be 'auto', 'outer' or 'inner', got {name:?}"
        ))),
    }
}

/// Stable name of a fault kind.
pub fn kind_str(k: FaultKind) -> &'static str {
    match k {
        FaultKind::Outer => "outer",
        FaultKind::Inner => "inner",
    }
}

/// A file name from `str` or `os.PathLike`.
pub fn path(obj: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    obj.extract::<PathBuf>()
}

/// `v` if finite and positive (`name` in the message otherwise).
pub fn positive(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(errors::config(format!(
            "{name} must be finite and positive, got {v}"
        )))
    }
}

/// `v` if finite and non-negative.
pub fn non_negative(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(errors::config(format!(
            "{name} must be finite and >= 0, got {v}"
        )))
    }
}

/// A load range `(low, high)`, N, with `0 <= low <= high`.
pub fn load_range(r: Option<(f64, f64)>) -> PyResult<Option<(f64, f64)>> {
    match r {
        Some((lo, hi)) if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi) => {
            Err(errors::config(format!(
                "load_range_n needs 0 <= low <= high, got ({lo}, {hi})"
            )))
        }
        r => Ok(r),
    }
}
