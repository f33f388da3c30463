//! Wire format: preamble, postcard header, payload rules, CRC, and the parser
//! (`docs/table-format.md` is the normative description).

use crc::{Crc, CRC_32_ISO_HDLC};

use super::{Axis, AxisName, Table, TableError};
use crate::kinematics::Geometry;

/// The first four bytes of every table.
pub const MAGIC: [u8; 4] = *b"SPGT";
/// The format version this build writes and reads.
pub const FORMAT_VERSION: u16 = 1;
/// Stored value meaning "the element never unloads here" (fault below detection limit).
pub const SENTINEL: u16 = 0xFFFF;
/// Largest stored number (quantised `e`).
pub(crate) const MAX_Q: u16 = 0xFFFE;
/// Value encoding 1: `u16` little-endian, `e = q · resolution_m`, [`SENTINEL`] = never unloads.
pub(crate) const ENCODING_U16_LE: u8 = 1;
/// Magic (4) + version (2) + total length (4).
pub(crate) const PREAMBLE_LEN: usize = 10;
/// The trailing CRC-32.
pub(crate) const CRC_LEN: usize = 4;
/// CRC-32/ISO-HDLC (poly 0x04C11DB7 reflected, init and xorout 0xFFFFFFFF), as zlib/PNG.
pub(crate) const CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// The postcard header in wire order, generic over how an axis is held: as read, a borrowed
/// byte string of little-endian `f64`s (`&[u8]`); as written, `encode`'s `F64Bytes` (the
/// same bytes). One struct, so the two sides cannot disagree on the order.
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct WireHeader<'a, A> {
    pub(crate) bearing_name: &'a str,
    pub(crate) definition_hash: u64,
    pub(crate) model_version: u32,
    pub(crate) geometry: Geometry,
    pub(crate) kinds: u8,
    pub(crate) rig_load_n: Option<f64>,
    pub(crate) value_encoding: u8,
    pub(crate) resolution_m: f64,
    pub(crate) load_axis_n: A,
    pub(crate) speed_axis_hz: A,
    pub(crate) size_axis_m: A,
}

/// Stored value `index` of a `u16` LE payload.
pub(crate) fn read_u16(payload: &[u8], index: usize) -> Option<u16> {
    let start = index.checked_mul(2)?;
    let b = payload.get(start..start.checked_add(2)?)?;
    Some(u16::from_le_bytes([*b.first()?, *b.get(1)?]))
}

fn read_u32(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([
        *b.first()?,
        *b.get(1)?,
        *b.get(2)?,
        *b.get(3)?,
    ]))
}

/// Physical domain of the axes: radial load 0–10 MN, shaft speed 1 mHz–10 kHz, fault size
/// 0.1 µm–100 mm. Values outside cannot come from a bearing model, and bounding them keeps
/// every lookup finite.
pub(crate) fn axis_domain(axis: AxisName) -> (f64, f64) {
    match axis {
        AxisName::Load => (0.0, 1e7),
        AxisName::Speed => (1e-3, 1e4),
        AxisName::Size => (1e-7, 0.1),
    }
}

/// Allowed value resolution, m: 1 pm to 10 µm per step.
pub(crate) const RESOLUTION_RANGE_M: (f64, f64) = (1e-12, 1e-5);

/// Check one axis: ≥ `min` nodes, finite, in domain, strictly increasing.
pub(crate) fn check_axis(
    axis: AxisName,
    values: impl Iterator<Item = f64>,
    min: usize,
) -> Result<(), TableError> {
    let mut n = 0usize;
    let mut prev = f64::NEG_INFINITY;
    for (index, x) in values.enumerate() {
        let (lo, hi) = axis_domain(axis);
        let ok = x.is_finite() && x >= lo && x <= hi;
        if !ok {
            return Err(TableError::BadAxisValue { axis, index });
        }
        if x <= prev {
            return Err(TableError::NonMonotoneAxis { axis });
        }
        prev = x;
        n += 1;
    }
    if n == 0 {
        return Err(TableError::EmptyAxis { axis });
    }
    if n < min {
        return Err(TableError::TooFewNodes {
            axis,
            found: n,
            min,
        });
    }
    Ok(())
}

/// Check the non-axis header fields shared by the reader and the writer.
pub(crate) fn check_fields(geometry: &Geometry, rig_load_n: Option<f64>) -> Result<(), TableError> {
    geometry.validate().map_err(TableError::BadGeometry)?;
    if let Some(q) = rig_load_n {
        if !(q.is_finite() && q >= 0.0) {
            return Err(TableError::BadRigLoad);
        }
    }
    Ok(())
}

/// Number of stored values: kinds × loads × speeds × sizes, `None` on overflow.
pub(crate) fn value_count(kinds: usize, nl: usize, ns: usize, nz: usize) -> Option<usize> {
    kinds.checked_mul(nl)?.checked_mul(ns)?.checked_mul(nz)
}

fn axis_bytes(bytes: &[u8]) -> Result<Axis<'_>, TableError> {
    if bytes.len().is_multiple_of(8) {
        Ok(Axis::new(bytes))
    } else {
        Err(TableError::MalformedHeader)
    }
}

/// The whole of [`Table::from_bytes`].
pub(crate) fn parse(bytes: &[u8]) -> Result<Table<'_>, TableError> {
    let magic = bytes.get(..4).ok_or(TableError::Truncated)?;
    if magic != MAGIC {
        return Err(TableError::BadMagic);
    }
    let v = bytes.get(4..6).ok_or(TableError::Truncated)?;
    let format_version = u16::from_le_bytes([
        *v.first().ok_or(TableError::Truncated)?,
        *v.get(1).ok_or(TableError::Truncated)?,
    ]);
    if format_version != FORMAT_VERSION {
        return Err(TableError::UnsupportedVersion {
            found: format_version,
        });
    }
    let total = read_u32(bytes, 6).ok_or(TableError::Truncated)?;
    let total = usize::try_from(total).map_err(|_| TableError::Truncated)?;
    if total < PREAMBLE_LEN + CRC_LEN {
        return Err(TableError::MalformedHeader);
    }
    let table = bytes.get(..total).ok_or(TableError::Truncated)?;
    let body_len = total - CRC_LEN;
    let body = table.get(..body_len).ok_or(TableError::Truncated)?;
    let stored = read_u32(table, body_len).ok_or(TableError::Truncated)?;
    let computed = CRC32.checksum(body);
    if stored != computed {
        return Err(TableError::CrcMismatch { stored, computed });
    }

    let after_preamble = body.get(PREAMBLE_LEN..).ok_or(TableError::Truncated)?;
    let (h, payload) = postcard::take_from_bytes::<WireHeader<'_, &[u8]>>(after_preamble)
        .map_err(|_| TableError::MalformedHeader)?;
    if h.value_encoding != ENCODING_U16_LE {
        return Err(TableError::UnsupportedEncoding {
            found: h.value_encoding,
        });
    }
    if !(h.resolution_m.is_finite()
        && h.resolution_m >= RESOLUTION_RANGE_M.0
        && h.resolution_m <= RESOLUTION_RANGE_M.1)
    {
        return Err(TableError::BadResolution);
    }
    if h.kinds == 0 || h.kinds & !0b11 != 0 {
        return Err(TableError::BadKinds);
    }
    check_fields(&h.geometry, h.rig_load_n)?;
    let loads = axis_bytes(h.load_axis_n)?;
    let speeds = axis_bytes(h.speed_axis_hz)?;
    let sizes = axis_bytes(h.size_axis_m)?;
    check_axis(AxisName::Load, loads.iter(), 1)?;
    check_axis(AxisName::Speed, speeds.iter(), 1)?;
    check_axis(AxisName::Size, sizes.iter(), 2)?;

    let n_kinds = h.kinds.count_ones() as usize;
    let (nz, count) = (
        sizes.len(),
        value_count(n_kinds, loads.len(), speeds.len(), sizes.len()),
    );
    let expected = count
        .and_then(|c| c.checked_mul(2))
        .ok_or(TableError::MalformedHeader)?;
    if payload.len() != expected {
        return Err(TableError::PayloadLength {
            expected,
            found: payload.len(),
        });
    }
    check_values(payload, nz)?;

    Ok(Table {
        bytes: table,
        format_version,
        crc32: stored,
        bearing_name: h.bearing_name,
        definition_hash: h.definition_hash,
        model_version: h.model_version,
        geometry: h.geometry,
        kinds_mask: h.kinds,
        rig_load_n: h.rig_load_n,
        resolution_m: h.resolution_m,
        load_axis_n: loads,
        speed_axis_hz: speeds,
        size_axis_m: sizes,
        payload,
    })
}

/// Along every size column: sentinels only before numbers, numbers non-decreasing.
fn check_values(payload: &[u8], nz: usize) -> Result<(), TableError> {
    let mut prev: Option<u16> = None;
    for (index, pair) in payload.chunks_exact(2).enumerate() {
        if index.checked_rem(nz) == Some(0) {
            prev = None;
        }
        let q = u16::from_le_bytes([*pair.first().unwrap_or(&0), *pair.get(1).unwrap_or(&0)]);
        match (prev, q == SENTINEL) {
            (Some(_), true) => return Err(TableError::BadValue { index }),
            (Some(p), false) if q < p => return Err(TableError::BadValue { index }),
            (_, false) => prev = Some(q),
            (None, true) => {}
        }
    }
    Ok(())
}
