//! The harness's resolution checks on the final estimate: whether the data can time the
//! dual impulse at all (the run's status `interval_unresolved` where it cannot).

use estimator_core::estimator::{Estimate, Status};
use estimator_core::table::Table;

use super::MIN_RESOLVED_SAMPLES;
use crate::report::RunStatus;

/// What the checks found.
#[derive(Debug, Clone, Copy)]
pub(super) struct Resolution {
    /// Shortest interval the data resolves: max(5 samples, 1 / band width), s.
    pub resolution_s: f64,
    /// Smallest measurable size at this load and speed, m.
    pub detection_limit_m: Option<f64>,
    /// Raceway surface speed at the shaft speed in use, m/s.
    pub surface_speed_m_s: f64,
    /// Samples it takes to cross a fault at the detection limit.
    pub limit_crossing_samples: Option<f64>,
    /// The data cannot resolve the interval: no size.
    pub unresolved: bool,
    /// The run's status: the estimator's, or `interval_unresolved`.
    pub status: RunStatus,
}

/// Check `e` (made at `fs_hz`, Hz, shaft `shaft_hz`, Hz, load `load_n`, N) against the data's
/// resolution: (a) the measured interval must span at least [`MIN_RESOLVED_SAMPLES`] and the
/// envelope's time resolution 1/bandwidth; (b) a fault at the table's detection limit (here)
/// must take at least [`MIN_RESOLVED_SAMPLES`] to cross, else the sampling rate cannot time
/// the dual impulse of faults in the measurable range (CWRU 12 kHz: a pit is crossed in 1-4
/// samples).
pub(super) fn check(
    e: &Estimate,
    table: &Table<'_>,
    fs_hz: f64,
    shaft_hz: f64,
    load_n: f64,
) -> Resolution {
    let band_width = e.band_hz.map(|(lo, hi)| f64::from(hi - lo));
    let resolution_s = (MIN_RESOLVED_SAMPLES / fs_hz).max(band_width.map_or(0.0, |b| 1.0 / b));
    let detection_limit_m = e
        .kind
        .and_then(|k| table.detection_limit_m(k, load_n, shaft_hz).ok())
        .filter(|l| l.is_finite());
    let surface_speed_m_s = table.geometry().surface_speed_m_s(shaft_hz);
    let limit_crossing_samples = detection_limit_m.map(|l| l / surface_speed_m_s * fs_hz);
    let sized = matches!(
        e.status,
        Status::Ok | Status::BelowDetectionLimit | Status::OutsideTable
    );
    // (b) does not depend on the measurement: it also applies while still measuring.
    let faulted = sized
        || (matches!(
            e.status,
            Status::Measuring
                | Status::Inconsistent
                | Status::Unpaired
                | Status::CaptureTooShort
                | Status::BelowResolution
                | Status::BandLimited
                | Status::WeakEntry
        ) && e.kind.is_some());
    let unresolved = (sized && e.interval_s.is_some_and(|t| f64::from(t) < resolution_s))
        || (faulted && limit_crossing_samples.is_some_and(|n| n < MIN_RESOLVED_SAMPLES));
    let status = if unresolved {
        RunStatus::IntervalUnresolved
    } else {
        RunStatus::Estimator(e.status)
    };
    Resolution {
        resolution_s,
        detection_limit_m,
        surface_speed_m_s,
        limit_crossing_samples,
        unresolved,
        status,
    }
}
