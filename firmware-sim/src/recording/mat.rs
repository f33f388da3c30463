//! MATLAB Level-5 MAT-file reader (MATLAB v5/v6/v7 files, not the HDF5-based v7.3).
//!
//! The `matfile` crate reads plain numeric arrays but skips structs, and the MFPT recordings
//! keep everything inside a struct `bearing`, so this is a small reader of its own for what
//! recordings need:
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
//!
//! Every length is checked against the bytes that remain, so a forged size gives
//! [`RecordingError::Truncated`] or [`RecordingError::Malformed`], never a panic or a large
//! allocation; decompressed data is capped at [`MAX_DECOMPRESSED`] bytes per element, and
//! struct nesting at [`MAX_DEPTH`].
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic
)]

use std::io::Read;
use std::path::Path;

use super::{Format, Opened, RecordingError, LBF_TO_N};

const F: Format = Format::Mat;

/// Largest decompressed size accepted for one `miCOMPRESSED` element, in bytes.
pub const MAX_DECOMPRESSED: usize = 1 << 30;
/// Deepest struct nesting accepted.
pub const MAX_DEPTH: usize = 16;
/// Most elements accepted in a struct array without fields (which stores nothing per element).
pub const MAX_FIELDLESS_ELEMENTS: u64 = 1 << 16;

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

// Array classes (mxXXX_CLASS).
const MX_CELL: u8 = 1;
const MX_STRUCT: u8 = 2;
const MX_OBJECT: u8 = 3;
const MX_CHAR: u8 = 4;
const MX_SPARSE: u8 = 5;

/// The MATLAB class name of an array class number.
pub fn class_name(class: u8) -> &'static str {
    match class {
        MX_CELL => "cell",
        MX_STRUCT => "struct",
        MX_OBJECT => "object",
        MX_CHAR => "char",
        MX_SPARSE => "sparse",
        6 => "double",
        7 => "single",
        8 => "int8",
        9 => "uint8",
        10 => "int16",
        11 => "uint16",
        12 => "int32",
        13 => "uint32",
        14 => "int64",
        15 => "uint64",
        16 => "function_handle",
        17 => "opaque",
        _ => "unknown class",
    }
}

/// One variable (or struct field) of a MAT-file.
#[derive(Debug, Clone, PartialEq)]
pub struct MatVar {
    /// Variable name (empty for struct fields until named by the struct).
    pub name: String,
    /// Array class (`mxDOUBLE_CLASS` = 6, ...); see [`class_name`].
    pub class: u8,
    /// Dimensions as stored.
    pub dims: Vec<u64>,
    /// The contents.
    pub data: MatData,
}

/// The contents of a [`MatVar`].
#[derive(Debug, Clone, PartialEq)]
pub enum MatData {
    /// A numeric array in column-major order, converted to f64.
    Numeric {
        /// Real parts.
        values: Vec<f64>,
        /// Whether the array had an imaginary part (dropped).
        complex: bool,
    },
    /// A char array, rows joined by `\n`.
    Char(String),
    /// A struct array: field names and, per element, one variable per field.
    Struct {
        /// Field names in stored order.
        fields: Vec<String>,
        /// Elements in column-major order, each with one [`MatVar`] per field.
        elements: Vec<Vec<MatVar>>,
    },
    /// A class this reader lists but does not read.
    Unsupported,
}

impl MatVar {
    /// A short type description such as `double 122426x1` or `struct 1x1`.
    pub fn describe(&self) -> String {
        let dims: Vec<String> = self.dims.iter().map(u64::to_string).collect();
        let complex = matches!(self.data, MatData::Numeric { complex: true, .. });
        format!(
            "{}{} {}",
            if complex { "complex " } else { "" },
            class_name(self.class),
            dims.join("x")
        )
    }

    /// Number of elements (product of dimensions).
    pub fn numel(&self) -> u64 {
        self.dims
            .iter()
            .try_fold(1_u64, |a, &d| a.checked_mul(d))
            .unwrap_or(u64::MAX)
    }

    /// True for a real numeric array with at most one non-unit dimension.
    pub fn is_vector(&self) -> bool {
        matches!(self.data, MatData::Numeric { complex: false, .. })
            && self.dims.iter().filter(|&&d| d != 1).count() <= 1
    }

    /// The value of a scalar: a 1-element real numeric array, or a char array holding a number.
    pub fn scalar(&self) -> Option<f64> {
        match &self.data {
            MatData::Numeric {
                values,
                complex: false,
            } if values.len() == 1 => values.first().copied(),
            MatData::Char(s) => s.trim().parse::<f64>().ok(),
            _ => None,
        }
        .filter(|v| v.is_finite())
    }

    /// Field `name` of a 1x1 struct.
    pub fn field(&self, name: &str) -> Option<&MatVar> {
        match &self.data {
            MatData::Struct { elements, .. } if elements.len() == 1 => {
                elements.first()?.iter().find(|v| v.name == name)
            }
            _ => None,
        }
    }
}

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
                RecordingError::malformed(F, format!("compressed element at offset {offset}: {e}"))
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
    if el.data.len() % width != 0 || (el.data.len() / width) as u64 != numel {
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

/// Names of all selectable signals (real numeric vectors with more than one element), with
/// struct fields as `struct.field`.
pub fn signal_names(vars: &[MatVar]) -> Vec<String> {
    // `prefix` is `None` at the top level: a struct whose own name is empty still prefixes
    // its fields (`.gs`), as `lookup` resolves them (fuzzing: `gs` was listed but not found).
    fn walk(prefix: Option<&str>, vars: &[MatVar], out: &mut Vec<String>) {
        for v in vars {
            let name = match prefix {
                None => v.name.clone(),
                Some(p) => format!("{p}.{}", v.name),
            };
            if v.is_vector() && v.numel() > 1 {
                out.push(name);
            } else if let MatData::Struct { elements, .. } = &v.data {
                if let [only] = elements.as_slice() {
                    walk(Some(&name), only, out);
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(None, vars, &mut out);
    out
}

/// Find a variable by path (`name` or `struct.field.field`, as [`list_signals`] spells it);
/// also returns the struct that holds it (for sibling metadata). A name that itself contains
/// dots (MATLAB forbids them, but a file can hold one) is matched whole before the path is
/// split at its dots.
pub fn lookup<'a>(vars: &'a [MatVar], path: &str) -> Option<(&'a MatVar, Option<&'a MatVar>)> {
    resolve(vars, path, None)
}

fn resolve<'a>(
    vars: &'a [MatVar],
    path: &str,
    parent: Option<&'a MatVar>,
) -> Option<(&'a MatVar, Option<&'a MatVar>)> {
    if let Some(v) = vars.iter().find(|v| v.name == path) {
        return Some((v, parent));
    }
    vars.iter().find_map(|v| {
        let rest = path.strip_prefix(v.name.as_str())?.strip_prefix('.')?;
        match &v.data {
            MatData::Struct { elements, .. } if elements.len() == 1 => {
                resolve(elements.first()?, rest, Some(v))
            }
            _ => None,
        }
    })
}

/// The CWRU record number prefix of a name like `X234_DE_time` (`X234`).
fn cwru_prefix(name: &str) -> Option<&str> {
    let rest = name.strip_prefix('X')?;
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 {
        return None;
    }
    name.get(..digits.checked_add(1)?)
}

/// The default signal: CWRU drive-end `*_DE_time`, else a struct's `gs` (MFPT), else the only
/// vector in the file.
fn default_signal(vars: &[MatVar], signals: &[String]) -> Result<String, RecordingError> {
    let de: Vec<&MatVar> = vars
        .iter()
        .filter(|v| v.name.ends_with("_DE_time") && v.is_vector())
        .collect();
    // Prefer the DE channel whose record also has an RPM variable.
    let with_rpm = de.iter().find(|v| {
        cwru_prefix(&v.name).is_some_and(|p| vars.iter().any(|r| r.name == format!("{p}RPM")))
    });
    if let Some(v) = with_rpm.or(de.first()) {
        return Ok(v.name.clone());
    }
    for v in vars {
        if v.field("gs").is_some_and(MatVar::is_vector) {
            return Ok(format!("{}.gs", v.name));
        }
    }
    if let [only] = signals {
        return Ok(only.clone());
    }
    Err(RecordingError::MissingVariable {
        name: "*_DE_time".to_string(),
        available: signals.to_vec(),
    })
}

/// Sample source for a MAT-file: the selected variable, loaded whole.
pub(crate) struct MatSource {
    values: Vec<f64>,
    pos: usize,
}

fn scalar_named<'a>(vars: impl IntoIterator<Item = &'a MatVar>, names: &[&str]) -> Option<f64> {
    let vars: Vec<&MatVar> = vars.into_iter().collect();
    names
        .iter()
        .find_map(|n| vars.iter().find(|v| v.name == *n).and_then(|v| v.scalar()))
}

impl MatSource {
    pub(crate) fn open(
        path: &Path,
        signal: Option<&str>,
    ) -> Result<(Opened, MatSource), RecordingError> {
        let bytes = std::fs::read(path).map_err(|e| RecordingError::io(path, e))?;
        let vars = parse(&bytes)?;
        drop(bytes);
        let signals = signal_names(&vars);
        let name = match signal {
            Some(s) => s.trim().to_string(),
            None => default_signal(&vars, &signals)?,
        };
        let (var, parent) =
            lookup(&vars, &name).ok_or_else(|| RecordingError::MissingVariable {
                name: name.clone(),
                available: signals.clone(),
            })?;
        if !var.is_vector() || var.numel() < 2 {
            return Err(RecordingError::WrongType {
                name: name.clone(),
                found: var.describe(),
                expected: "a real numeric vector".to_string(),
            });
        }
        let MatData::Numeric { values, .. } = &var.data else {
            return Err(RecordingError::WrongType {
                name,
                found: var.describe(),
                expected: "a real numeric vector".to_string(),
            });
        };
        if values.is_empty() {
            return Err(RecordingError::empty(
                F,
                format!("variable {name:?} is empty"),
            ));
        }

        // Metadata: siblings inside the struct (MFPT), else top-level variables (CWRU).
        let (file_fs_hz, shaft_hz, radial_load_n) = match parent {
            Some(p) => {
                let fields = match &p.data {
                    MatData::Struct { elements, .. } => {
                        elements.first().map(Vec::as_slice).unwrap_or_default()
                    }
                    _ => &[],
                };
                let rpm = scalar_named(fields, &["rpm", "RPM"]).map(|r| r / 60.0);
                (
                    scalar_named(fields, &["sr", "fs", "Fs"]),
                    scalar_named(fields, &["rate"]).or(rpm),
                    scalar_named(fields, &["load"]).map(|lbs| lbs * LBF_TO_N),
                )
            }
            None => {
                let rpm = cwru_prefix(&name)
                    .and_then(|p| scalar_named(&vars, &[format!("{p}RPM").as_str()]))
                    .or_else(|| {
                        let rpms: Vec<f64> = vars
                            .iter()
                            .filter(|v| v.name.to_ascii_uppercase().ends_with("RPM"))
                            .filter_map(MatVar::scalar)
                            .collect();
                        match rpms.as_slice() {
                            [only] => Some(*only),
                            _ => None,
                        }
                    });
                (
                    scalar_named(&vars, &["fs", "Fs", "sr", "fs_hz", "sample_rate"]),
                    rpm.map(|r| r / 60.0),
                    None,
                )
            }
        };
        let samples = values.len() as u64;
        let values = values.clone();
        let opened = Opened {
            file_fs_hz,
            shaft_hz,
            radial_load_n,
            signal_name: name,
            samples: Some(samples),
            signals,
        };
        Ok((opened, MatSource { values, pos: 0 }))
    }

    pub(crate) fn read_block(&mut self, buf: &mut [f32]) -> usize {
        let rest = self.values.get(self.pos..).unwrap_or_default();
        let n = rest.len().min(buf.len());
        for (dst, src) in buf.iter_mut().zip(rest) {
            *dst = *src as f32;
        }
        self.pos = self.pos.saturating_add(n);
        n
    }
}
