//! `Table::from_bytes` on arbitrary bytes, then every accessor and lookup with arguments
//! derived from the input.
//!
//! Input layout:
//!
//! * byte 0: flags. Bit 0 set = "repair the CRC": the CRC-32 at `total_len − 4` (as the bytes
//!   state it) is recomputed before parsing (`estimator_core::testing::reseal`), so that mutations get past the CRC check and reach
//!   the postcard header, the axis checks, the payload rules and the lookups. Without it the
//!   bytes are parsed as they are (almost every mutation then stops at the CRC).
//! * bytes 1..: the table, followed by query bytes (ignored by the parser, which stops at
//!   `total_len`): each 8-byte chunk is one lookup (kind, load, speed, size/interval and a
//!   selector for special values such as NaN, ±∞, exact nodes, 0, negative numbers).
//!
//! Checked besides "no panic": a table that parses re-parses from `as_bytes()` alone with the
//! same identity; lookup results are finite and inside the table's ranges.
#![no_main]

use std::fmt::Write as _;

use estimator_core::table::{Axis, Clamp, FaultKind, LookupError, Table};
use estimator_core::testing::reseal;
use libfuzzer_sys::fuzz_target;

/// A value on `axis` chosen by `sel` (special values) and `frac` (position, 10 % beyond each end).
fn pick(axis: Axis<'_>, sel: u8, frac: u16) -> f64 {
    let (lo, hi) = (axis.first().unwrap(), axis.last().unwrap());
    match sel % 16 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => 0.0,
        4 => -0.0,
        5 => -lo,
        6 => lo,
        7 => hi,
        8 => axis.get(usize::from(frac) % axis.len()).unwrap(),
        9 => f64::MIN_POSITIVE,
        10 => f64::MAX,
        11 => hi * (1.0 + f64::EPSILON),
        12 => lo * (1.0 - f64::EPSILON),
        _ => {
            let f = f64::from(frac) / f64::from(u16::MAX);
            lo + (hi - lo) * (1.2 * f - 0.1)
        }
    }
}

fn check_interval(table: &Table<'_>, n: f64, r: Result<f64, LookupError>) -> Option<f64> {
    match r {
        Ok(t) => {
            // The reader bounds resolution, axes and geometry to physical ranges, so every
            // interval is finite (a forged 8e301 m resolution once gave `Ok(inf)`).
            let _ = n;
            assert!(t.is_finite() && t >= 0.0, "interval {t}");
            Some(t).filter(|t| t.is_finite() && *t >= 0.0)
        }
        Err(e) => {
            check_lookup_error(table, e, F64_SLACK);
            None
        }
    }
}

/// Relative slack of a limit over the top size: `f64` lookups are exact to it; `f32` ones
/// carry the axis rounded to `f32` (a limit at the top size of 2 mm reads 2.000000095 mm).
const F64_SLACK: f64 = 1e-12;
const F32_SLACK: f64 = 1e-6;

fn check_lookup_error(table: &Table<'_>, e: LookupError, slack: f64) {
    let mut s = String::new();
    let _ = write!(s, "{e} {e:?}");
    if let LookupError::BelowDetectionLimit { min_size_m } = e {
        check_limit(table, min_size_m, slack);
    }
}

fn check_limit(table: &Table<'_>, l: f64, slack: f64) {
    let top = table.size_axis_m().last().unwrap();
    assert!(
        l == f64::INFINITY || (l.is_finite() && l >= 0.0 && l <= top * (1.0 + slack)),
        "detection limit {l}, top size {top}"
    );
}

fn lookups(table: &Table<'_>, kind: FaultKind, q: f64, n: f64, l: f64, t_extra: f64) {
    let sizes = table.size_axis_m();
    let (l0, top) = (sizes.first().unwrap(), sizes.last().unwrap());
    let limit = table.detection_limit_m(kind, q, n);
    match limit {
        Ok(x) => {
            check_limit(table, x, F64_SLACK);
            if x.is_finite() {
                assert!(
                    x >= l0 * (1.0 - 1e-12),
                    "limit {x} below the first size {l0}"
                );
            }
        }
        Err(e) => check_lookup_error(table, e, F64_SLACK),
    }
    let forward = check_interval(table, n, table.interval_s(kind, q, n, l));
    if limit.is_err() {
        // Load, speed or kind are refused: the same holds for both directions.
        assert!(forward.is_none());
    }
    for t in [forward, Some(t_extra)].into_iter().flatten() {
        for t in [t, t * 0.5, t * 2.0, t + 1e-9, -t] {
            match table.size_m(kind, q, n, t) {
                Ok(s) => {
                    assert!(s.size_m.is_finite(), "size {s:?}");
                    assert!(
                        s.size_m >= 0.0 && s.size_m <= top * (1.0 + 1e-12),
                        "size {s:?} outside [0, {top}]"
                    );
                    if s.clamped == Clamp::None {
                        assert!(s.size_m >= l0, "unclamped size {s:?} below {l0}");
                    }
                    // The forward lookup of an unclamped inverse is defined.
                    if s.clamped == Clamp::None {
                        let back = table.interval_s(kind, q, n, s.size_m);
                        assert!(back.is_ok(), "forward of inverse {s:?}: {back:?}");
                    }
                }
                Err(e) => check_lookup_error(table, e, F64_SLACK),
            }
        }
    }
}

/// The same lookups in `f32` (the estimator's precision, `table::Real`): any size,
/// interval and limit it gives is finite (or an infinite limit) and inside the table's
/// ranges, to `f32`'s rounding of the axis (nodes closer than `f32` resolves round to one
/// value: a zero-width step, never a division by zero).
fn lookups_f32(table: &Table<'_>, kind: FaultKind, q: f64, n: f64, l: f64, t_extra: f64) {
    let top = table.size_axis_m().last().unwrap() as f32;
    let slack = top * (1.0 + 1e-6);
    let here = match table.at(kind, q as f32, n as f32) {
        Ok(h) => h,
        Err(e) => return check_lookup_error(table, e, F32_SLACK),
    };
    let limit = here.detection_limit_m();
    assert!(
        limit == f32::INFINITY || (limit.is_finite() && limit >= 0.0 && limit <= slack),
        "f32 detection limit {limit}, top size {top}"
    );
    let forward = match here.interval_s(l as f32) {
        Ok(t) => {
            assert!(t.is_finite() && t >= 0.0, "f32 interval {t}");
            Some(t)
        }
        Err(e) => {
            check_lookup_error(table, e, F32_SLACK);
            None
        }
    };
    for t in [forward, Some(t_extra as f32)].into_iter().flatten() {
        for t in [t, t * 0.5, t * 2.0, -t] {
            match here.size_m(t) {
                Ok(s) => assert!(
                    s.size_m.is_finite() && s.size_m >= 0.0 && s.size_m <= slack,
                    "f32 size {s:?} outside [0, {top}]"
                ),
                Err(e) => check_lookup_error(table, e, F32_SLACK),
            }
        }
    }
}

fn exercise(table: &Table<'_>, data: &[u8], queries: &[u8]) {
    assert!(table.len_bytes() <= data.len());
    assert_eq!(table.as_bytes().len(), table.len_bytes());
    // The table is self-contained: its own bytes parse to the same table.
    let again = Table::from_bytes(table.as_bytes()).expect("re-parse of as_bytes()");
    assert_eq!(again.crc32(), table.crc32());
    assert_eq!(again.bearing_name(), table.bearing_name());
    assert_eq!(again.definition_hash(), table.definition_hash());
    assert!(table
        .check_bearing(table.bearing_name(), table.definition_hash())
        .is_ok());
    assert!(table
        .check_bearing(table.bearing_name(), table.definition_hash() ^ 1)
        .is_err());
    let mut s = String::new();
    let _ = write!(s, "{table:?}");
    assert!(table.resolution_m().is_finite() && table.resolution_m() > 0.0);
    let _ = table.geometry().frequencies(1.0);
    let _ = table.model_version();
    let _ = table.format_version();
    let _ = table.rig_load_n();

    let (loads, speeds, sizes) = (
        table.load_axis_n(),
        table.speed_axis_hz(),
        table.size_axis_m(),
    );
    assert!(!loads.is_empty() && !speeds.is_empty() && sizes.len() >= 2);
    for axis in [loads, speeds, sizes] {
        let v: Vec<f64> = axis.iter().collect();
        assert_eq!(v.len(), axis.len());
        assert!(v.windows(2).all(|w| w[0] < w[1]));
        assert!(v.iter().all(|x| x.is_finite()));
        assert!(axis.get(axis.len()).is_none());
    }
    let kinds: Vec<FaultKind> = table.kinds().collect();
    assert!(!kinds.is_empty());

    // Fixed queries: axis ends and middles, for every kind (present or not).
    let mid = |a: Axis<'_>| 0.5 * (a.first().unwrap() + a.last().unwrap());
    for kind in FaultKind::ALL {
        assert_eq!(table.has_kind(kind), kinds.contains(&kind));
        for (q, n) in [
            (loads.first().unwrap(), speeds.first().unwrap()),
            (mid(loads), mid(speeds)),
            (loads.last().unwrap(), speeds.last().unwrap()),
        ] {
            lookups(table, kind, q, n, mid(sizes), 1e-3);
            lookups_f32(table, kind, q, n, mid(sizes), 1e-3);
            if !table.has_kind(kind) {
                assert_eq!(
                    table.detection_limit_m(kind, q, n),
                    Err(LookupError::KindMissing(kind))
                );
            }
        }
    }
    // Input-derived queries.
    for c in queries.chunks_exact(8).take(16) {
        let kind = FaultKind::ALL[usize::from(c[0] & 1)];
        let sel = c[0] >> 1;
        let q = pick(loads, sel, u16::from_le_bytes([c[1], c[2]]));
        let n = pick(
            speeds,
            sel.rotate_left(3) ^ c[7],
            u16::from_le_bytes([c[3], c[4]]),
        );
        let l = pick(sizes, c[7] >> 2, u16::from_le_bytes([c[5], c[6]]));
        let t_extra = f64::from(u16::from_le_bytes([c[5], c[7]])) * 1e-7;
        lookups(table, kind, q, n, l, t_extra);
        lookups_f32(table, kind, q, n, l, t_extra);
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&flags, rest)) = data.split_first() else {
        return;
    };
    let mut bytes = rest.to_vec();
    if flags & 1 != 0 {
        reseal(&mut bytes);
    }
    match Table::from_bytes(&bytes) {
        Ok(table) => {
            let queries = &bytes[table.len_bytes()..];
            exercise(&table, &bytes, queries);
        }
        Err(e) => {
            let mut s = String::new();
            let _ = write!(s, "{e} {e:?}");
        }
    }
});
