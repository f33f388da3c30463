//! MATLAB Level-5 MAT-files (MATLAB v5/v6/v7, not the HDF5-based v7.3): the variables a file
//! holds ([`MatVar`], [`MatData`]), the signals among them ([`signal_names`]) and finding one by
//! path ([`lookup`]).
//!
//! The `matfile` crate reads plain numeric arrays but skips structs, and the MFPT recordings
//! keep everything inside a struct `bearing`, so this is a small reader of its own for what
//! recordings need. It is in three parts:
//!
//! - this module: the variable tree, generic to every MAT-file;
//! - `parse`: the byte format, read by [`parse`] (header, data elements, arrays, structs);
//! - `datasets`: what the shared recordings' files mean, read as a
//!   [recording](crate::recording): which variable is the signal by default (CWRU's `*_DE_time`,
//!   MFPT's `bearing.gs`) and where the sampling rate, shaft speed and load are stored.
//!
//! Every length is checked against the bytes that remain, so a forged size gives
//! [`RecordingError::Truncated`](crate::recording::RecordingError::Truncated) or
//! [`RecordingError::Malformed`](crate::recording::RecordingError::Malformed), never a panic or a large
//! allocation; decompressed data is capped at [`MAX_DECOMPRESSED`] bytes per element, and
//! struct nesting at [`MAX_DEPTH`].
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic
)]

mod datasets;
mod parse;

pub(crate) use datasets::MatSource;
pub use parse::parse;

/// Largest decompressed size accepted for one `miCOMPRESSED` element, in bytes.
pub const MAX_DECOMPRESSED: usize = 1 << 30;
/// Deepest struct nesting accepted.
pub const MAX_DEPTH: usize = 16;
/// Most elements accepted in a struct array without fields (which stores nothing per element).
pub const MAX_FIELDLESS_ELEMENTS: u64 = 1 << 16;

// Array classes (mxXXX_CLASS).
pub(super) const MX_CELL: u8 = 1;
pub(super) const MX_STRUCT: u8 = 2;
pub(super) const MX_OBJECT: u8 = 3;
pub(super) const MX_CHAR: u8 = 4;
pub(super) const MX_SPARSE: u8 = 5;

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

/// Names of all selectable signals (real numeric vectors with more than one element), with
/// struct fields as `struct.field`.
pub fn signal_names(vars: &[MatVar]) -> Vec<String> {
    // `prefix` is `None` at the top level: a struct whose own name is empty still prefixes
    // its fields (`.gs`), as `lookup` resolves them (every listed name must be one it finds).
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

/// Find a variable by path (`name` or `struct.field.field`, as [`signal_names`] spells it);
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
