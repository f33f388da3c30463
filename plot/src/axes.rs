//! Axis ranges and tick labels: the extent of the finite data, padded ranges, and compact
//! number formatting.

use std::ops::Range;

/// Min and max of the finite values, if any.
pub fn finite_bounds<I: IntoIterator<Item = f64>>(values: I) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// `lo..hi` widened by `below`/`above` times its span (by ±10 % of |lo|, or ±0.5 at 0, when
/// the span is zero).
pub fn padded(lo: f64, hi: f64, below: f64, above: f64) -> Range<f64> {
    let span = hi - lo;
    if span > 0.0 && span.is_finite() {
        (lo - below * span)..(hi + above * span)
    } else {
        let half = if lo == 0.0 { 0.5 } else { 0.1 * lo.abs() };
        (lo - half)..(hi + half)
    }
}

/// A number in at most about five significant characters: "0", fixed point with trailing
/// zeros trimmed between 1e-3 and 1e5, scientific notation outside.
pub fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = if a >= 100.0 {
            format!("{v:.0}")
        } else if a >= 10.0 {
            format!("{v:.1}")
        } else if a >= 1.0 {
            format!("{v:.2}")
        } else {
            format!("{v:.4}")
        };
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// Tick-label formatter for a linear axis over `range`: like [`fmt_num`], but values within
/// 1e-9 of the span of zero (rounding residue such as -5.6e-17) print as "0".
pub fn tick_fmt(range: &Range<f64>) -> impl Fn(&f64) -> String {
    let eps = 1e-9 * (range.end - range.start).abs();
    move |v: &f64| {
        if v.abs() <= eps {
            "0".into()
        } else {
            fmt_num(*v)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_compact() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(1.5), "1.5");
        assert_eq!(fmt_num(250.0), "250");
        assert_eq!(fmt_num(12.25), "12.2");
        assert_eq!(fmt_num(2.0e6), "2.0e6");
        assert_eq!(tick_fmt(&(0.0..1.0))(&-5.6e-17), "0");
    }

    #[test]
    fn ranges_are_padded() {
        assert_eq!(padded(0.0, 10.0, 0.1, 0.2), -1.0..12.0);
        assert_eq!(padded(0.0, 0.0, 0.1, 0.2), -0.5..0.5);
        assert_eq!(finite_bounds([f64::NAN, 2.0, -1.0]), Some((-1.0, 2.0)));
        assert_eq!(finite_bounds([f64::NAN]), None);
    }
}
