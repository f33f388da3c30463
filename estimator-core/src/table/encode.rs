//! Writing tables (used by the host tool `table-gen`; no allocation, caller's buffer).

use core::fmt;

use serde::ser::{Serialize, SerializeSeq, Serializer};

use super::header::{
    check_axis, check_fields, value_count, WireHeader, CRC32, CRC_LEN, ENCODING_U16_LE, MAX_Q,
    PREAMBLE_LEN,
};
use super::{AxisName, FaultKind, Table, TableError, FORMAT_VERSION, MAGIC, SENTINEL};
use crate::kinematics::Geometry;

/// Everything in a table except the values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableSpec<'s> {
    /// Bearing type name, e.g. `"NU1007"`.
    pub bearing_name: &'s str,
    /// Bearing geometry (must validate).
    pub geometry: Geometry,
    /// Hash of the bearing definition and model parameters (the writer's choice of hash).
    pub definition_hash: u64,
    /// Version of the model that produced the values.
    pub model_version: u32,
    /// The bearing definition's rig load, N, if any.
    pub rig_load_n: Option<f64>,
    /// Fault kinds, in the order the values are given (each at most once, ≥ 1).
    pub kinds: &'s [FaultKind],
    /// Radial load axis, N: finite, ≥ 0, strictly increasing, ≥ 1 node.
    pub load_axis_n: &'s [f64],
    /// Shaft speed axis, Hz: finite, > 0, strictly increasing, ≥ 1 node.
    pub speed_axis_hz: &'s [f64],
    /// Fault size axis, m: finite, > 0, strictly increasing, ≥ 2 nodes.
    pub size_axis_m: &'s [f64],
}

/// Why [`encode`] refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodeError {
    /// The spec is invalid (the same checks [`Table::from_bytes`] applies).
    Spec(TableError),
    /// `intervals_s` does not have one entry per grid point.
    IntervalCount {
        /// kinds × loads × speeds × sizes.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// An interval is not finite and positive (use `None` for "never unloads").
    BadInterval {
        /// Index into `intervals_s`.
        index: usize,
    },
    /// Along a size column, a value is `None` after a number, or `e` decreases.
    NotMonotoneInSize {
        /// Index into `intervals_s`.
        index: usize,
    },
    /// An effective arc length is too large for any supported resolution.
    ValueTooLarge {
        /// Index into `intervals_s`.
        index: usize,
    },
    /// The table would be longer than the format's `u32` length field allows.
    TooLarge,
    /// `out` is too small.
    BufferTooSmall {
        /// Bytes needed.
        needed: usize,
        /// Bytes available.
        available: usize,
    },
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Spec(e) => write!(f, "invalid table spec: {e}"),
            Self::IntervalCount { expected, found } => {
                write!(
                    f,
                    "expected {expected} intervals (one per grid point), got {found}"
                )
            }
            Self::BadInterval { index } => {
                write!(f, "interval {index} is not finite and positive")
            }
            Self::NotMonotoneInSize { index } => write!(
                f,
                "interval {index}: effective arc length must not decrease with size, and a \
                 larger fault must unload if a smaller one does"
            ),
            Self::ValueTooLarge { index } => write!(f, "interval {index} is too large to store"),
            Self::TooLarge => f.write_str("table exceeds 4 GiB"),
            Self::BufferTooSmall { needed, available } => {
                write!(
                    f,
                    "output buffer holds {available} bytes, table needs {needed}"
                )
            }
        }
    }
}

impl core::error::Error for EncodeError {}

/// `f64` axis serialised as a postcard byte string of little-endian `f64`s (a postcard
/// sequence of `u8` is byte-identical to a byte string).
struct F64Bytes<'s>(&'s [f64]);

impl Serialize for F64Bytes<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len().saturating_mul(8)))?;
        for x in self.0 {
            for b in x.to_le_bytes() {
                seq.serialize_element(&b)?;
            }
        }
        seq.end()
    }
}

/// Bytes of a postcard (LEB128) varint for `v`.
fn varint_len(mut v: u64) -> usize {
    let mut n = 1;
    while v >= 0x80 {
        v >>= 7;
        n += 1;
    }
    n
}

fn bytes_field_len(n_bytes: usize) -> usize {
    varint_len(n_bytes as u64).saturating_add(n_bytes)
}

/// Exact length in bytes of the table [`encode`] writes for `spec` (saturating; meaningful
/// only for a valid spec).
pub fn encoded_len(spec: &TableSpec<'_>) -> usize {
    let axis = |a: &[f64]| bytes_field_len(a.len().saturating_mul(8));
    let header = [
        bytes_field_len(spec.bearing_name.len()),
        varint_len(spec.definition_hash),
        varint_len(u64::from(spec.model_version)),
        varint_len(u64::from(spec.geometry.elements)) + 24,
        1,
        if spec.rig_load_n.is_some() { 9 } else { 1 },
        1 + 8,
        axis(spec.load_axis_n),
        axis(spec.speed_axis_hz),
        axis(spec.size_axis_m),
    ];
    let payload = value_count(
        spec.kinds.len(),
        spec.load_axis_n.len(),
        spec.speed_axis_hz.len(),
        spec.size_axis_m.len(),
    )
    .map_or(usize::MAX, |c| c.saturating_mul(2));
    header
        .iter()
        .fold(PREAMBLE_LEN + CRC_LEN, |acc, x| acc.saturating_add(*x))
        .saturating_add(payload)
}

/// The quantisation step chosen for a largest effective arc length `max_e_m` (m): the
/// smallest `2^k` nm (k = 0…40) with `round(max_e / step) ≤ 65534`.
pub(crate) fn choose_resolution(max_e_m: f64) -> Option<f64> {
    let mut step = 1e-9;
    for _ in 0..=40 {
        if libm::round(max_e_m / step) <= f64::from(MAX_Q) {
            return Some(step);
        }
        step *= 2.0;
    }
    None
}

/// Validate the spec and map storage order (canonical kinds) to spec kind indices.
fn check_spec(spec: &TableSpec<'_>) -> Result<([Option<usize>; 2], u8), TableError> {
    let mut order = [None; 2];
    let mut mask = 0u8;
    for (i, k) in spec.kinds.iter().enumerate() {
        if mask & k.bit() != 0 {
            return Err(TableError::BadKinds);
        }
        mask |= k.bit();
        if let Some(slot) = FaultKind::ALL
            .iter()
            .position(|c| c == k)
            .and_then(|p| order.get_mut(p))
        {
            *slot = Some(i);
        }
    }
    if mask == 0 {
        return Err(TableError::BadKinds);
    }
    check_fields(&spec.geometry, spec.rig_load_n)?;
    check_axis(AxisName::Load, spec.load_axis_n.iter().copied(), 1)?;
    check_axis(AxisName::Speed, spec.speed_axis_hz.iter().copied(), 1)?;
    check_axis(AxisName::Size, spec.size_axis_m.iter().copied(), 2)?;
    Ok((order, mask))
}

/// Write the table for `spec` and `intervals_s` into `out`; returns the bytes written
/// (= [`encoded_len`]). `intervals_s` holds one dual-impulse interval (s) per grid point in
/// the order kind (as in `spec.kinds`), load, speed, size (size fastest); `None` = the element
/// never unloads there. Each is stored as `e = T · v(speed)` quantised to
/// [`Table::resolution_m`]. Deterministic: the same inputs give the same bytes. The output is
/// re-parsed with [`Table::from_bytes`] before returning.
pub fn encode(
    spec: &TableSpec<'_>,
    intervals_s: &[Option<f64>],
    out: &mut [u8],
) -> Result<usize, EncodeError> {
    let (order, mask) = check_spec(spec).map_err(EncodeError::Spec)?;
    let grid = Grid::of(spec);
    let expected =
        value_count(spec.kinds.len(), grid.nl, grid.ns, grid.nz).ok_or(EncodeError::TooLarge)?;
    if intervals_s.len() != expected {
        return Err(EncodeError::IntervalCount {
            expected,
            found: intervals_s.len(),
        });
    }
    let resolution_m = grid.resolution_m(intervals_s)?;
    let needed = encoded_len(spec);
    if needed > u32::MAX as usize {
        return Err(EncodeError::TooLarge);
    }
    let available = out.len();
    let out = out
        .get_mut(..needed)
        .ok_or(EncodeError::BufferTooSmall { needed, available })?;
    let small = EncodeError::BufferTooSmall { needed, available };
    let header_len = write_head(spec, mask, resolution_m, out).ok_or(small)?;
    let payload = out.get_mut(PREAMBLE_LEN + header_len..).ok_or(small)?;
    grid.write_values(&order, intervals_s, resolution_m, payload, small)?;
    let crc_at = needed - CRC_LEN;
    let crc = CRC32.checksum(out.get(..crc_at).ok_or(small)?);
    out.get_mut(crc_at..)
        .ok_or(small)?
        .copy_from_slice(&crc.to_le_bytes());
    Table::from_bytes(out).map_err(EncodeError::Spec)?;
    Ok(needed)
}

/// The preamble (magic, format version, the table's length `out.len()`) and the postcard
/// header into `out`; returns the header's length (`None` if `out` is too small).
fn write_head(spec: &TableSpec<'_>, mask: u8, resolution_m: f64, out: &mut [u8]) -> Option<usize> {
    let header = WireHeader {
        bearing_name: spec.bearing_name,
        definition_hash: spec.definition_hash,
        model_version: spec.model_version,
        geometry: spec.geometry,
        kinds: mask,
        rig_load_n: spec.rig_load_n,
        value_encoding: ENCODING_U16_LE,
        resolution_m,
        load_axis_n: F64Bytes(spec.load_axis_n),
        speed_axis_hz: F64Bytes(spec.speed_axis_hz),
        size_axis_m: F64Bytes(spec.size_axis_m),
    };
    let needed = out.len() as u32;
    let (preamble, rest) = out.split_at_mut(PREAMBLE_LEN);
    let header_len = postcard::to_slice(&header, rest).ok()?.len();
    for (dst, src) in preamble.iter_mut().zip(
        MAGIC
            .iter()
            .chain(&FORMAT_VERSION.to_le_bytes())
            .chain(&needed.to_le_bytes()),
    ) {
        *dst = *src;
    }
    Some(header_len)
}

/// The grid of a spec's values: its geometry, speed axis and axis lengths.
struct Grid<'s> {
    geometry: Geometry,
    speeds: &'s [f64],
    nl: usize,
    ns: usize,
    nz: usize,
}

impl<'s> Grid<'s> {
    fn of(spec: &TableSpec<'s>) -> Self {
        Self {
            geometry: spec.geometry,
            speeds: spec.speed_axis_hz,
            nl: spec.load_axis_n.len(),
            ns: spec.speed_axis_hz.len(),
            nz: spec.size_axis_m.len(),
        }
    }

    /// `e = T · v` (m) of interval `t` (s) at grid point `index` (its speed index is
    /// `(index / nz) % ns`).
    fn e_of(&self, index: usize, t: f64) -> f64 {
        let v = self
            .speeds
            .get((index / self.nz) % self.ns)
            .map_or(f64::NAN, |&n| self.geometry.surface_speed_m_s(n));
        t * v
    }

    /// The quantisation step for the largest `e` of `intervals_s` ([`choose_resolution`]).
    fn resolution_m(&self, intervals_s: &[Option<f64>]) -> Result<f64, EncodeError> {
        let mut max_e = 0.0f64;
        let mut max_index = 0;
        for (index, t) in intervals_s.iter().enumerate() {
            if let Some(t) = *t {
                let e = self.e_of(index, t);
                if !(t.is_finite() && t > 0.0 && e.is_finite()) {
                    return Err(EncodeError::BadInterval { index });
                }
                if e > max_e {
                    (max_e, max_index) = (e, index);
                }
            }
        }
        choose_resolution(max_e).ok_or(EncodeError::ValueTooLarge { index: max_index })
    }

    /// The quantised values, kind by kind in `order`, into `payload` (`u16` little-endian,
    /// [`SENTINEL`] where the element never unloads); each column must not fall with size.
    fn write_values(
        &self,
        order: &[Option<usize>; 2],
        intervals_s: &[Option<f64>],
        resolution_m: f64,
        payload: &mut [u8],
        small: EncodeError,
    ) -> Result<(), EncodeError> {
        let mut slots = payload.chunks_exact_mut(2);
        for spec_kind in order.iter().flatten() {
            for column in 0..self.nl * self.ns {
                let mut prev: Option<u16> = None;
                for z in 0..self.nz {
                    let index = (spec_kind * self.nl * self.ns + column) * self.nz + z;
                    let q = match intervals_s.get(index).copied().flatten() {
                        None if prev.is_some() => {
                            return Err(EncodeError::NotMonotoneInSize { index })
                        }
                        None => SENTINEL,
                        Some(t) => {
                            let q = libm::round(self.e_of(index, t) / resolution_m);
                            // In range by the choice of resolution; `as` saturates regardless.
                            let q = (q as u16).min(MAX_Q);
                            if prev.is_some_and(|p| q < p) {
                                return Err(EncodeError::NotMonotoneInSize { index });
                            }
                            prev = Some(q);
                            q
                        }
                    };
                    let slot = slots.next().ok_or(small)?;
                    slot.copy_from_slice(&q.to_le_bytes());
                }
            }
        }
        Ok(())
    }
}
