//! The size over the load's uncertainty: where the load is unknown, the same interval
//! inverted at both ends of the table's load axis; where a range is given, at both ends of
//! the range (clamped to the axis).

use estimator_core::estimator::Estimate;
use estimator_core::table::Table;

use crate::report::LoadSource;

/// `((low, high) N, (size at low, size at high) mm)`, where the load is a range or unknown
/// and an interval is measured (and resolved).
pub(super) type SizeOverLoads = ((f64, f64), (Option<f64>, Option<f64>));

/// The sizes at the ends of the load's range; `loads` is the table's load axis, N, `shaft_hz`
/// the speed in use, Hz.
pub(super) fn sizes(
    load_source: LoadSource,
    given_range_n: Option<(f64, f64)>,
    e: &Estimate,
    table: &Table<'_>,
    loads: &[f64],
    shaft_hz: f64,
) -> Option<SizeOverLoads> {
    let (kind, t) = (e.kind?, e.interval_s?);
    let at = |q: f64| {
        table
            .size_m(kind, q, shaft_hz, f64::from(t))
            .ok()
            .map(|s| s.size_m * 1e3)
    };
    match load_source {
        LoadSource::Range => given_range_n.map(|(lo, hi)| {
            let axis = |q: f64| {
                q.clamp(
                    loads.first().copied().unwrap_or(q),
                    loads.last().copied().unwrap_or(q),
                )
            };
            ((lo, hi), (at(axis(lo)), at(axis(hi))))
        }),
        LoadSource::Unknown => match (loads.first(), loads.last()) {
            (Some(&lo), Some(&hi)) => Some(((lo, hi), (at(lo), at(hi)))),
            _ => None,
        },
        LoadSource::Given | LoadSource::File | LoadSource::Conditions => None,
    }
}
