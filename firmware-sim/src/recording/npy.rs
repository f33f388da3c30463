//! NPY reader (via `npyz`'s streaming reader): 1-D `float32`/`float64`/`int16`/`int32`
//! arrays, or one column of a 2-D array (rows are samples, `signal` is the 0-based column,
//! default 0). Shapes with a single non-unit axis (e.g. `(1, n)`, `(n, 1)`) count as 1-D.
//! Integer values are passed through unscaled. The file gives no sampling rate.
//!
//! Before handing the file to `npyz` the preamble is checked here (magic, header length
//! against the file length, shape product against overflow), so that a forged header cannot
//! make it allocate or overflow; the declared data size is checked against the file length.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use npyz::{DType, NpyFile, NpyReader, Order, TypeChar};

use super::{Format, Opened, RecordingError};

const F: Format = Format::Npy;

type R = BufReader<File>;

/// Longest header accepted (numpy itself refuses more than 10000 bytes by default).
const MAX_HEADER: u64 = 65_536;

enum Data {
    F32(NpyReader<f32, R>),
    F64(NpyReader<f64, R>),
    I16(NpyReader<i16, R>),
    I32(NpyReader<i32, R>),
}

/// Streaming sample source for an NPY file.
pub(crate) struct NpySource {
    data: Data,
    path: PathBuf,
    /// Elements to skip between two samples (C-order 2-D: columns - 1).
    gap: u64,
    /// Samples left to deliver.
    remaining: u64,
}

/// The preamble facts checked before npyz sees the file.
struct Preamble {
    data_offset: u64,
    shape: Vec<u64>,
}

fn check_preamble(file: &mut File, file_len: u64) -> Result<Preamble, RecordingError> {
    let mut head = [0_u8; 12];
    let got = read_up_to(file, &mut head)
        .map_err(|e| RecordingError::malformed_by(F, "the preamble", e))?;
    if got == 0 {
        return Err(RecordingError::empty(F, "zero-length file"));
    }
    let head = head.get(..got).unwrap_or_default();
    if !b"\x93NUMPY".starts_with(head.get(..6.min(got)).unwrap_or_default()) {
        return Err(RecordingError::malformed(F, "no \\x93NUMPY magic"));
    }
    if got < 10 {
        return Err(RecordingError::truncated(
            F,
            "file ends inside the preamble",
        ));
    }
    let (major, fixed, header_len) = match (head.get(6), head.get(8..10), head.get(8..12)) {
        (Some(1), Some(&[a, b]), _) => (1, 10_u64, u64::from(u16::from_le_bytes([a, b]))),
        (Some(2 | 3), _, Some(&[a, b, c, d])) => {
            (2, 12_u64, u64::from(u32::from_le_bytes([a, b, c, d])))
        }
        (Some(2 | 3), _, None) => {
            return Err(RecordingError::truncated(
                F,
                "file ends inside the preamble",
            ))
        }
        (v, _, _) => {
            return Err(RecordingError::unsupported(
                F,
                format!("format version {}", v.copied().unwrap_or(0)),
            ))
        }
    };
    let _ = major;
    if header_len > MAX_HEADER {
        return Err(RecordingError::unsupported(
            F,
            format!("header of {header_len} bytes (at most {MAX_HEADER})"),
        ));
    }
    let data_offset = fixed + header_len;
    if data_offset > file_len {
        return Err(RecordingError::truncated(
            F,
            format!("header declares {header_len} bytes, file has {file_len} in all"),
        ));
    }
    file.seek(SeekFrom::Start(fixed))
        .map_err(|e| RecordingError::malformed_by(F, "seeking past the preamble", e))?;
    let mut text = vec![0_u8; usize::try_from(header_len).unwrap_or(0)];
    file.read_exact(&mut text)
        .map_err(|_| RecordingError::truncated(F, "file ends inside the header"))?;
    let text = String::from_utf8_lossy(&text);
    let shape = parse_shape(&text)?;
    Ok(Preamble { data_offset, shape })
}

fn read_up_to(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while let Some(rest) = buf.get_mut(got..) {
        if rest.is_empty() {
            break;
        }
        let n = file.read(rest)?;
        if n == 0 {
            break;
        }
        got += n;
    }
    Ok(got)
}

/// Extract the `shape` tuple from the header dict text, checking its product fits in u64.
fn parse_shape(text: &str) -> Result<Vec<u64>, RecordingError> {
    let bad = |d: &str| RecordingError::malformed(F, format!("header: {d}"));
    // Plain dtypes only: a flat dict with one tuple. Anything nested is refused before the
    // literal parser sees it.
    if text.contains('[') || text.matches('{').count() > 1 || text.matches('(').count() > 1 {
        return Err(RecordingError::unsupported(
            F,
            "structured or nested header (only plain numeric dtypes are read)",
        ));
    }
    let keys = text.matches("'shape'").count() + text.matches("\"shape\"").count();
    if keys != 1 {
        return Err(bad("expected exactly one 'shape' key"));
    }
    let at = text
        .find("'shape'")
        .or_else(|| text.find("\"shape\""))
        .ok_or_else(|| bad("no 'shape' key"))?;
    let rest = text.get(at + 7..).unwrap_or_default();
    let open = rest.find('(').ok_or_else(|| bad("shape is not a tuple"))?;
    let close = rest.find(')').ok_or_else(|| bad("shape is not a tuple"))?;
    let inner = rest
        .get(open + 1..close)
        .ok_or_else(|| bad("shape is not a tuple"))?;
    let mut shape = Vec::new();
    for part in inner.split(',') {
        let p = part.trim();
        if p.is_empty() {
            continue;
        }
        shape.push(
            p.parse::<u64>()
                .map_err(|_| bad(&format!("shape entry {p:?} is not a size")))?,
        );
    }
    // Every partial product must fit (npyz computes the strides from the trailing or
    // leading dimensions), not only the total: a zero dimension makes the total 0 while
    // the others can still overflow (found by fuzzing: shape (0, 4e17, 2.2e18)).
    shape
        .iter()
        .filter(|&&d| d != 0)
        .try_fold(1_u64, |acc, &d| acc.checked_mul(d))
        .ok_or_else(|| bad("shape product overflows"))?;
    Ok(shape)
}

fn dtype_name(dtype: &DType) -> String {
    dtype.descr()
}

impl NpySource {
    pub(crate) fn open(
        path: &Path,
        signal: Option<&str>,
    ) -> Result<(Opened, NpySource), RecordingError> {
        let mut file = File::open(path).map_err(|e| RecordingError::io(path, e))?;
        let file_len = file
            .metadata()
            .map_err(|e| RecordingError::io(path, e))?
            .len();
        let pre = check_preamble(&mut file, file_len)?;
        file.seek(SeekFrom::Start(0))
            .map_err(|e| RecordingError::io(path, e))?;
        let npy = NpyFile::new(BufReader::new(file))
            .map_err(|e| RecordingError::read(F, path, e, "the header"))?;
        if npy.shape() != pre.shape.as_slice() {
            return Err(RecordingError::malformed(F, "header shape is ambiguous"));
        }
        let dtype = npy.dtype();
        let (item, kind) = match &dtype {
            DType::Plain(ts) => match (ts.type_char(), ts.num_bytes()) {
                (TypeChar::Float, Some(4)) => (4_u64, 'f'),
                (TypeChar::Float, Some(8)) => (8, 'd'),
                (TypeChar::Int, Some(2)) => (2, 'h'),
                (TypeChar::Int, Some(4)) => (4, 'i'),
                _ => (0, '?'),
            },
            _ => (0, '?'),
        };
        if kind == '?' {
            return Err(RecordingError::WrongType {
                name: "array".to_string(),
                found: format!("dtype {}", dtype_name(&dtype)),
                expected: "float32, float64, int16 or int32".to_string(),
            });
        }
        let shape = pre.shape.clone();
        let total = npy.len();
        let needed = total
            .checked_mul(item)
            .and_then(|b| b.checked_add(pre.data_offset))
            .ok_or_else(|| RecordingError::malformed(F, "data size overflows"))?;
        if needed > file_len {
            return Err(RecordingError::truncated(
                F,
                format!(
                    "shape {shape:?} needs {} data bytes, file has {}",
                    needed - pre.data_offset,
                    file_len - pre.data_offset
                ),
            ));
        }
        if total == 0 {
            return Err(RecordingError::empty(F, format!("shape {shape:?}")));
        }
        let non_unit: Vec<u64> = shape.iter().copied().filter(|&d| d != 1).collect();
        let (rows, cols) = match (shape.len(), non_unit.len()) {
            (0, _) => {
                return Err(RecordingError::WrongType {
                    name: "array".to_string(),
                    found: "a 0-d scalar".to_string(),
                    expected: "a 1-D array or a 2-D array with a column selected".to_string(),
                })
            }
            (_, 0) => (1, 1),
            (_, 1) => (total, 1),
            (2, _) => (
                shape.first().copied().unwrap_or(0),
                shape.get(1).copied().unwrap_or(0),
            ),
            (n, _) => {
                return Err(RecordingError::WrongType {
                    name: "array".to_string(),
                    found: format!("a {n}-D array of shape {shape:?}"),
                    expected: "a 1-D array or a 2-D array with a column selected".to_string(),
                })
            }
        };
        if rows == 0 || cols == 0 {
            return Err(RecordingError::empty(F, format!("shape {shape:?}")));
        }
        let names: Vec<String> = (0..cols).map(|c| c.to_string()).collect();
        let col = match signal {
            None => 0,
            Some(s) => s
                .trim()
                .parse::<u64>()
                .ok()
                .filter(|&c| c < cols)
                .ok_or_else(|| RecordingError::MissingVariable {
                    name: s.to_string(),
                    available: names.clone(),
                })?,
        };
        // Where column `col` starts and how many elements lie between its samples.
        let (start, gap) = match npy.order() {
            _ if cols == 1 => (0, 0),
            Order::C => (col, cols - 1),
            Order::Fortran => (col * rows, 0),
        };
        let wrong = |e| RecordingError::malformed_by(F, "dtype", e);
        let mut data = match kind {
            'f' => Data::F32(npy.data::<f32>().map_err(wrong)?),
            'd' => Data::F64(npy.data::<f64>().map_err(wrong)?),
            'h' => Data::I16(npy.data::<i16>().map_err(wrong)?),
            _ => Data::I32(npy.data::<i32>().map_err(wrong)?),
        };
        if start > 0 {
            let r = match &mut data {
                Data::F32(r) => r.seek_to(start),
                Data::F64(r) => r.seek_to(start),
                Data::I16(r) => r.seek_to(start),
                Data::I32(r) => r.seek_to(start),
            };
            r.map_err(|e| RecordingError::read(F, path, e, "the data"))?;
        }
        let opened = Opened {
            file_fs_hz: None,
            shaft_hz: None,
            radial_load_n: None,
            signal_name: if cols == 1 {
                "0".to_string()
            } else {
                col.to_string()
            },
            samples: Some(rows),
            signals: names,
        };
        Ok((
            opened,
            NpySource {
                data,
                path: path.to_path_buf(),
                gap,
                remaining: rows,
            },
        ))
    }

    pub(crate) fn read_block(&mut self, buf: &mut [f32]) -> Result<usize, RecordingError> {
        match &mut self.data {
            Data::F32(r) => pull(r, buf, &mut self.remaining, self.gap, &self.path, |v| v),
            Data::F64(r) => pull(r, buf, &mut self.remaining, self.gap, &self.path, |v| {
                v as f32
            }),
            Data::I16(r) => pull(r, buf, &mut self.remaining, self.gap, &self.path, f32::from),
            Data::I32(r) => pull(r, buf, &mut self.remaining, self.gap, &self.path, |v| {
                v as f32
            }),
        }
    }
}

fn pull<T: npyz::Deserialize>(
    r: &mut NpyReader<T, R>,
    buf: &mut [f32],
    remaining: &mut u64,
    gap: u64,
    path: &Path,
    conv: impl Fn(T) -> f32,
) -> Result<usize, RecordingError> {
    let mut n = 0;
    for slot in buf.iter_mut() {
        if *remaining == 0 {
            break;
        }
        let v = match r.next() {
            Some(Ok(v)) => v,
            Some(Err(e)) => return Err(RecordingError::read(F, path, e, "the data")),
            None => {
                return Err(RecordingError::truncated(
                    F,
                    "fewer elements than the shape",
                ))
            }
        };
        *remaining -= 1;
        *slot = conv(v);
        n += 1;
        if *remaining > 0 {
            for _ in 0..gap {
                match r.next() {
                    Some(Ok(_)) => {}
                    Some(Err(e)) => return Err(RecordingError::read(F, path, e, "the data")),
                    None => {
                        return Err(RecordingError::truncated(
                            F,
                            "fewer elements than the shape",
                        ))
                    }
                }
            }
        }
    }
    Ok(n)
}
