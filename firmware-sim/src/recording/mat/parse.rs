//! The MAT-file byte format, Level 5: [`parse`] turns a file's bytes into its variables.
//!
//! - the 128-byte header (text, subsystem offset, version 0x0100, endian indicator `IM`/`MI`:
//!   both byte orders are read);
//! - data elements with an 8-byte tag (type u32, size u32) or the 4-byte small-element form,
//!   padded to 8 bytes; `miCOMPRESSED` elements (zlib, not padded) holding further elements;
//! - `miMATRIX` with array flags, dimensions and name, for the classes double, single,
//!   int8..uint64 (stored types may be narrower, e.g. a double array stored as `miUINT8`; all
//!   are converted to `f64`; complex arrays keep the real part and are flagged), char (for
//!   values such as MFPT's `load`, stored as text) and struct (field-name length, names, one
//!   `miMATRIX` per field and element). Cell, sparse, object and other classes are listed but
//!   not read.
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic
)]

use std::io::Read;

use super::{
    MatData, MatVar, MAX_DECOMPRESSED, MAX_DEPTH, MAX_FIELDLESS_ELEMENTS, MX_CHAR, MX_STRUCT,
};
use crate::recording::{Format, RecordingError};

const F: Format = Format::Mat;

// Data types (miXXX).
const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const MI_UTF8: u32 = 16;
const MI_UTF16: u32 = 17;
const MI_UTF32: u32 = 18;

/// Reads a MAT-file's bytes and returns its variables in stored order.
pub fn parse(bytes: &[u8]) -> Result<Vec<MatVar>, RecordingError> {
    if bytes.is_empty() {
        return Err(RecordingError::empty(F, "zero-length file"));
    }
    let header = bytes.get(..128).ok_or_else(|| {
        RecordingError::truncated(F, format!("{} bytes, the header alone is 128", bytes.len()))
    })?;
    let text = String::from_utf8_lossy(header.get(..116).unwrap_or_default());
    if text.starts_with("MATLAB 7.3") || bytes.get(512..520) == Some(b"\x89HDF\r\n\x1a\n") {
        return Err(RecordingError::unsupported(
            F,
            "MAT v7.3 (HDF5); save with -v7 or -v6 instead",
        ));
    }
    let big = match header.get(126..128) {
        Some(b"IM") => false,
        Some(b"MI") => true,
        _ => {
            return Err(RecordingError::malformed(
                F,
                "not a Level-5 MAT-file (no IM/MI endian indicator at byte 126)",
            ))
        }
    };
    let version = match header.get(124..126) {
        Some(&[a, b]) if big => u16::from_be_bytes([a, b]),
        Some(&[a, b]) => u16::from_le_bytes([a, b]),
        _ => 0,
    };
    if version != 0x0100 {
        return Err(RecordingError::unsupported(
            F,
            format!("header version {version:#06x} (expected 0x0100)"),
        ));
    }
    let body = bytes.get(128..).unwrap_or_default();
    let mut vars = Vec::new();
    parse_elements(body, 128, big, true, &mut vars)?;
    Ok(vars)
}

/// A data element: its type, its data and where it started (for messages).
struct Element<'a> {
    ty: u32,
    data: &'a [u8],
    offset: usize,
}

/// A cursor over a byte slice; `base` is the slice's offset in the file (or the
/// decompressed stream) for messages.
struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
    base: usize,
    big: bool,
    /// Inside a decompressed stream (offsets are relative to it).
    inflated: bool,
}

fn u32_at(buf: &[u8], at: usize, big: bool) -> Option<u32> {
    let b: [u8; 4] = buf.get(at..at.checked_add(4)?)?.try_into().ok()?;
    Some(if big {
        u32::from_be_bytes(b)
    } else {
        u32::from_le_bytes(b)
    })
}

impl<'a> Cursor<'a> {
    fn remaining(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }

    fn at(&self) -> String {
        let off = self.base.saturating_add(self.pos);
        if self.inflated {
            format!("offset {off} of a compressed element")
        } else {
            format!("offset {off}")
        }
    }

    /// The next element; `pad` says whether its data is padded to 8 bytes.
    fn element(&mut self) -> Result<Element<'a>, RecordingError> {
        let offset = self.base.saturating_add(self.pos);
        let (Some(first), Some(second)) = (
            u32_at(self.buf, self.pos, self.big),
            u32_at(self.buf, self.pos.saturating_add(4), self.big),
        ) else {
            return Err(RecordingError::truncated(
                F,
                format!("data element tag at {} cut short", self.at()),
            ));
        };
        let small_size = first >> 16;
        if small_size != 0 {
            // Small element: type and size in 4 bytes, data in the next 4.
            if small_size > 4 {
                return Err(RecordingError::malformed(
                    F,
                    format!(
                        "small data element at {} claims {small_size} bytes",
                        self.at()
                    ),
                ));
            }
            let start = self.pos.saturating_add(4);
            let data = self
                .buf
                .get(start..start.saturating_add(small_size as usize))
                .unwrap_or_default();
            self.pos = self.pos.saturating_add(8);
            let _ = second;
            return Ok(Element {
                ty: first & 0xffff,
                data,
                offset,
            });
        }
        let size = second as usize;
        let start = self.pos.saturating_add(8);
        let end = start.checked_add(size).filter(|&e| e <= self.buf.len());
        let Some(end) = end else {
            return Err(RecordingError::truncated(
                F,
                format!(
                    "data element at {} declares {size} bytes, {} remain",
                    self.at(),
                    self.remaining().saturating_sub(8)
                ),
            ));
        };
        let data = self.buf.get(start..end).unwrap_or_default();
        // Compressed elements are not padded; others are, to 8 bytes (the last element of a
        // stream may lack the padding).
        let next = if first == MI_COMPRESSED {
            end
        } else {
            end.saturating_add((8 - size % 8) % 8).min(self.buf.len())
        };
        self.pos = next;
        Ok(Element {
            ty: first,
            data,
            offset,
        })
    }
}

/// Parse a sequence of top-level elements (from the file, or a decompressed stream).
fn parse_elements(
    buf: &[u8],
    base: usize,
    big: bool,
    top: bool,
    out: &mut Vec<MatVar>,
) -> Result<(), RecordingError> {
    let mut cur = Cursor {
        buf,
        pos: 0,
        base,
        big,
        inflated: !top,
    };
    while cur.remaining() > 0 {
        if cur.remaining() < 8
            && buf
                .get(cur.pos..)
                .is_some_and(|r| r.iter().all(|&b| b == 0))
        {
            break; // trailing padding
        }
        let el = cur.element()?;
        match el.ty {
            MI_MATRIX => {
                let cur2 = Cursor {
                    buf: el.data,
                    pos: 0,
                    base: el.offset.saturating_add(8),
                    big,
                    inflated: !top,
                };
                out.push(parse_matrix(cur2, 0)?);
            }
            MI_COMPRESSED if top => {
                let inflated = inflate(el.data, el.offset)?;
                parse_elements(&inflated, 0, big, false, out)?;
            }
            MI_COMPRESSED => {
                return Err(RecordingError::malformed(
                    F,
                    format!("nested compressed element at {}", el.offset),
                ))
            }
            _ => {} // other top-level elements carry nothing a recording needs
        }
    }
    Ok(())
}

fn inflate(data: &[u8], offset: usize) -> Result<Vec<u8>, RecordingError> {
    let mut out = Vec::with_capacity(data.len().saturating_mul(2).min(MAX_DECOMPRESSED));
    let cap = u64::try_from(MAX_DECOMPRESSED)
        .unwrap_or(u64::MAX)
        .saturating_add(1);
    flate2::read::ZlibDecoder::new(data)
        .take(cap)
        .read_to_end(&mut out)
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::UnexpectedEof => RecordingError::truncated(
                F,
                format!("compressed element at offset {offset} ends early"),
            ),
            _ => {
                RecordingError::malformed_by(F, format!("compressed element at offset {offset}"), e)
            }
        })?;
    if out.len() > MAX_DECOMPRESSED {
        return Err(RecordingError::unsupported(
            F,
            format!("compressed element at offset {offset} inflates past {MAX_DECOMPRESSED} bytes"),
        ));
    }
    Ok(out)
}

fn expect_type(el: &Element<'_>, types: &[u32], what: &str) -> Result<(), RecordingError> {
    if types.contains(&el.ty) {
        Ok(())
    } else {
        Err(RecordingError::malformed(
            F,
            format!("{what} at offset {} has data type {}", el.offset, el.ty),
        ))
    }
}

fn int32s(el: &Element<'_>, big: bool) -> Vec<i64> {
    el.data
        .chunks_exact(4)
        .filter_map(|c| {
            let b: [u8; 4] = c.try_into().ok()?;
            Some(i64::from(if big {
                i32::from_be_bytes(b)
            } else {
                i32::from_le_bytes(b)
            }))
        })
        .collect()
}

fn parse_matrix(mut cur: Cursor<'_>, depth: usize) -> Result<MatVar, RecordingError> {
    if depth > MAX_DEPTH {
        return Err(RecordingError::unsupported(
            F,
            format!("structs nested deeper than {MAX_DEPTH} at {}", cur.at()),
        ));
    }
    if cur.buf.is_empty() {
        // An empty miMATRIX stands for [] (e.g. an empty struct field).
        return Ok(MatVar {
            name: String::new(),
            class: 6,
            dims: vec![0, 0],
            data: MatData::Numeric {
                values: Vec::new(),
                complex: false,
            },
        });
    }
    let big = cur.big;
    let flags_el = cur.element()?;
    expect_type(&flags_el, &[MI_UINT32], "array flags")?;
    let flags = u32_at(flags_el.data, 0, big).ok_or_else(|| {
        RecordingError::malformed(
            F,
            format!("array flags at offset {} too short", flags_el.offset),
        )
    })?;
    let class = (flags & 0xff) as u8;
    let complex = flags & 0x0800 != 0;

    let dims_el = cur.element()?;
    expect_type(&dims_el, &[MI_INT32], "dimensions")?;
    if dims_el.data.len() % 4 != 0 || dims_el.data.is_empty() {
        return Err(RecordingError::malformed(
            F,
            format!(
                "dimensions at offset {} have {} bytes",
                dims_el.offset,
                dims_el.data.len()
            ),
        ));
    }
    let mut dims = Vec::new();
    for d in int32s(&dims_el, big) {
        dims.push(u64::try_from(d).map_err(|_| {
            RecordingError::malformed(
                F,
                format!("negative dimension at offset {}", dims_el.offset),
            )
        })?);
    }
    let numel = dims
        .iter()
        .try_fold(1_u64, |a, &d| a.checked_mul(d))
        .ok_or_else(|| {
            RecordingError::malformed(
                F,
                format!("dimensions at offset {} overflow", dims_el.offset),
            )
        })?;

    let name_el = cur.element()?;
    expect_type(&name_el, &[MI_INT8, MI_UINT8, MI_UTF8], "array name")?;
    let name = String::from_utf8_lossy(name_el.data)
        .trim_end_matches('\0')
        .to_string();

    let data = match class {
        6..=15 => {
            let real = cur.element()?;
            let values = numeric(&real, big, numel, &name)?;
            if complex {
                let imag = cur.element()?;
                numeric(&imag, big, numel, &name)?;
            }
            MatData::Numeric { values, complex }
        }
        MX_CHAR => {
            let el = cur.element()?;
            MatData::Char(chars(&el, big, &dims, numel)?)
        }
        MX_STRUCT => parse_struct(&mut cur, numel, depth)?,
        _ => MatData::Unsupported,
    };
    Ok(MatVar {
        name,
        class,
        dims,
        data,
    })
}

fn parse_struct(cur: &mut Cursor<'_>, numel: u64, depth: usize) -> Result<MatData, RecordingError> {
    let big = cur.big;
    let len_el = cur.element()?;
    expect_type(&len_el, &[MI_INT32], "field name length")?;
    let name_len = int32s(&len_el, big).first().copied().unwrap_or(0);
    let names_el = cur.element()?;
    expect_type(&names_el, &[MI_INT8, MI_UINT8], "field names")?;
    let name_len = usize::try_from(name_len)
        .ok()
        .filter(|&n| n > 0 || names_el.data.is_empty())
        .ok_or_else(|| {
            RecordingError::malformed(
                F,
                format!("field name length {name_len} at offset {}", len_el.offset),
            )
        })?;
    let fields: Vec<String> = if name_len == 0 {
        Vec::new()
    } else {
        if names_el.data.len() % name_len != 0 {
            return Err(RecordingError::malformed(
                F,
                format!(
                    "field names at offset {}: {} bytes is not a multiple of {name_len}",
                    names_el.offset,
                    names_el.data.len()
                ),
            ));
        }
        names_el
            .data
            .chunks_exact(name_len)
            .map(|c| {
                let end = c.iter().position(|&b| b == 0).unwrap_or(c.len());
                String::from_utf8_lossy(c.get(..end).unwrap_or_default()).into_owned()
            })
            .collect()
    };
    // A struct without fields stores nothing per element, so its element count is bounded
    // here, not by the file (a forged 1x1677721600 field-less struct once took minutes and
    // tens of GB of empty element lists: fuzz target `recordings`).
    if fields.is_empty() && numel > MAX_FIELDLESS_ELEMENTS {
        return Err(RecordingError::unsupported(
            F,
            format!(
                "struct with {numel} elements and no fields at {} (at most {MAX_FIELDLESS_ELEMENTS})",
                cur.at()
            ),
        ));
    }
    // Each field of each element takes at least an 8-byte tag: bound the count by the bytes left.
    let cells = numel.saturating_mul(fields.len() as u64);
    if cells > (cur.remaining() / 8) as u64 {
        return Err(RecordingError::truncated(
            F,
            format!(
                "struct with {numel} element(s) of {} field(s) at {} needs more data than remains",
                fields.len(),
                cur.at()
            ),
        ));
    }
    let mut elements = Vec::new();
    for _ in 0..numel {
        let mut vars = Vec::with_capacity(fields.len());
        for field in &fields {
            let el = cur.element()?;
            expect_type(&el, &[MI_MATRIX], "struct field")?;
            let sub = Cursor {
                buf: el.data,
                pos: 0,
                base: el.offset.saturating_add(8),
                big,
                inflated: cur.inflated,
            };
            let mut var = parse_matrix(sub, depth.saturating_add(1))?;
            var.name = field.clone();
            vars.push(var);
        }
        elements.push(vars);
    }
    Ok(MatData::Struct { fields, elements })
}

/// Convert a numeric data element to f64, checking the element count.
fn numeric(
    el: &Element<'_>,
    big: bool,
    numel: u64,
    name: &str,
) -> Result<Vec<f64>, RecordingError> {
    let width: usize = match el.ty {
        MI_INT8 | MI_UINT8 => 1,
        MI_INT16 | MI_UINT16 => 2,
        MI_INT32 | MI_UINT32 | MI_SINGLE => 4,
        MI_DOUBLE | MI_INT64 | MI_UINT64 => 8,
        t => {
            return Err(RecordingError::malformed(
                F,
                format!(
                    "variable {name:?}: numeric data at offset {} has data type {t}",
                    el.offset
                ),
            ))
        }
    };
    if !el.data.len().is_multiple_of(width) || (el.data.len() / width) as u64 != numel {
        return Err(RecordingError::malformed(
            F,
            format!(
                "variable {name:?}: {} data bytes of type {} at offset {} do not hold {numel} elements",
                el.data.len(),
                el.ty,
                el.offset
            ),
        ));
    }
    let d = el.data;
    macro_rules! conv {
        ($t:ty, $n:expr) => {
            d.chunks_exact($n)
                .filter_map(|c| {
                    let b: [u8; $n] = c.try_into().ok()?;
                    Some(
                        (if big {
                            <$t>::from_be_bytes(b)
                        } else {
                            <$t>::from_le_bytes(b)
                        }) as f64,
                    )
                })
                .collect()
        };
    }
    Ok(match el.ty {
        MI_INT8 => conv!(i8, 1),
        MI_UINT8 => conv!(u8, 1),
        MI_INT16 => conv!(i16, 2),
        MI_UINT16 => conv!(u16, 2),
        MI_INT32 => conv!(i32, 4),
        MI_UINT32 => conv!(u32, 4),
        MI_SINGLE => conv!(f32, 4),
        MI_INT64 => conv!(i64, 8),
        MI_UINT64 => conv!(u64, 8),
        _ => conv!(f64, 8),
    })
}

/// Decode a char array's data to text (rows joined by newlines).
fn chars(el: &Element<'_>, big: bool, dims: &[u64], numel: u64) -> Result<String, RecordingError> {
    let units: Vec<u32> = match el.ty {
        MI_UTF8 => {
            return Ok(String::from_utf8_lossy(el.data).into_owned());
        }
        MI_INT8 | MI_UINT8 => el.data.iter().map(|&b| u32::from(b)).collect(),
        MI_UINT16 | MI_INT16 | MI_UTF16 => el
            .data
            .chunks_exact(2)
            .filter_map(|c| {
                let b: [u8; 2] = c.try_into().ok()?;
                Some(u32::from(if big {
                    u16::from_be_bytes(b)
                } else {
                    u16::from_le_bytes(b)
                }))
            })
            .collect(),
        MI_UINT32 | MI_INT32 | MI_UTF32 => el
            .data
            .chunks_exact(4)
            .filter_map(|c| {
                let b: [u8; 4] = c.try_into().ok()?;
                Some(if big {
                    u32::from_be_bytes(b)
                } else {
                    u32::from_le_bytes(b)
                })
            })
            .collect(),
        t => {
            return Err(RecordingError::malformed(
                F,
                format!("char data at offset {} has data type {t}", el.offset),
            ))
        }
    };
    let rows = usize::try_from(dims.first().copied().unwrap_or(1).max(1)).unwrap_or(1);
    if units.len() as u64 != numel || rows <= 1 {
        return Ok(units.iter().filter_map(|&u| char::from_u32(u)).collect());
    }
    // Column-major: unit (r, c) is at r + c * rows.
    let cols = units.len() / rows;
    let mut out = String::new();
    for r in 0..rows {
        if r > 0 {
            out.push('\n');
        }
        for c in 0..cols {
            let idx = c.checked_mul(rows).and_then(|i| i.checked_add(r));
            if let Some(ch) = idx
                .and_then(|i| units.get(i))
                .and_then(|&u| char::from_u32(u))
            {
                out.push(ch);
            }
        }
    }
    Ok(out)
}
