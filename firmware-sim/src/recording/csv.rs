//! CSV reader, line by line.
//!
//! - Delimiter: `,`, `;` or tab, detected from the first line; a line with none of them is
//!   split on whitespace.
//! - Blank lines and lines starting with `#` are skipped; a UTF-8 BOM is ignored.
//! - The first line is a header when any non-empty cell in it is not a number.
//! - The signal is a column chosen by name (exact, then case-insensitive) or 0-based index;
//!   by default the first column that is not a time column.
//! - A header column named `t`, `time` or `time_s` (case-insensitive) is a time column in
//!   seconds: the median step over the first rows gives the sampling rate.
//! - Only the cells that are used (signal, and time during look-ahead) are parsed; one that is
//!   not a finite number is a [`RecordingError::NonNumeric`] with its line and column.
//! - Fields may be double-quoted (`"a,b"`, `""` for a quote).

use std::borrow::Cow;
use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use super::{Format, Opened, RecordingError};

const F: Format = Format::Csv;

/// Rows read ahead at open to estimate the sampling rate from a time column.
const LOOKAHEAD_ROWS: usize = 4096;

/// Field separator of a delimited text line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Delim {
    /// One byte: `,`, `;` or tab.
    Char(char),
    /// Runs of whitespace.
    Whitespace,
}

impl Delim {
    /// Detect the delimiter from a line.
    pub(crate) fn detect(line: &str) -> Delim {
        for c in [',', ';', '\t'] {
            if line.contains(c) {
                return Delim::Char(c);
            }
        }
        Delim::Whitespace
    }
}

/// Split a line into fields, honouring double quotes.
pub(crate) fn split_fields(line: &str, delim: Delim) -> Vec<Cow<'_, str>> {
    match delim {
        Delim::Whitespace => line.split_whitespace().map(Cow::Borrowed).collect(),
        Delim::Char(d) if !line.contains('"') => line.split(d).map(Cow::Borrowed).collect(),
        Delim::Char(d) => split_quoted(line, d),
    }
}

fn split_quoted(line: &str, d: char) -> Vec<Cow<'_, str>> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut in_quotes = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        if in_quotes {
            if c == '"' {
                if chars.peek() == Some(&'"') {
                    cur.push('"');
                    chars.next();
                } else {
                    in_quotes = false;
                }
            } else {
                cur.push(c);
            }
        } else if c == '"' {
            in_quotes = true;
        } else if c == d {
            out.push(Cow::Owned(std::mem::take(&mut cur)));
        } else {
            cur.push(c);
        }
    }
    out.push(Cow::Owned(cur));
    out
}

/// Parse a cell as a finite number.
pub(crate) fn parse_number(cell: &str) -> Option<f64> {
    let t = cell.trim();
    let t = t
        .strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .unwrap_or(t)
        .trim();
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn cut(s: &str) -> String {
    s.chars().take(40).collect()
}

/// Reads lines, skipping blank and comment lines, tracking the line number.
struct Lines {
    reader: BufReader<File>,
    path: PathBuf,
    buf: Vec<u8>,
    line_no: u64,
}

impl Lines {
    /// The next content line as (1-based line number, text), or `None` at the end.
    fn next_line(&mut self) -> Result<Option<(u64, String)>, RecordingError> {
        loop {
            self.buf.clear();
            let n = self
                .reader
                .read_until(b'\n', &mut self.buf)
                .map_err(|e| RecordingError::read(F, &self.path, e, "a line"))?;
            if n == 0 {
                return Ok(None);
            }
            self.line_no += 1;
            let text = std::str::from_utf8(&self.buf).map_err(|e| {
                RecordingError::malformed_by(
                    F,
                    format!("line {} is not valid UTF-8 text", self.line_no),
                    e,
                )
            })?;
            let text = if self.line_no == 1 {
                text.strip_prefix('\u{feff}').unwrap_or(text)
            } else {
                text
            };
            let text = text.trim_end_matches(['\n', '\r']);
            let trimmed = text.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            return Ok(Some((self.line_no, text.to_string())));
        }
    }
}

/// Streaming sample source for a CSV file.
pub(crate) struct CsvSource {
    lines: Lines,
    delim: Delim,
    col: usize,
    pending: VecDeque<f32>,
    done: bool,
}

fn is_time_name(name: &str) -> bool {
    matches!(
        name.trim().to_ascii_lowercase().as_str(),
        "t" | "time" | "time_s"
    )
}

/// The cell `col` of a line as a number, or the matching error.
fn cell_value(line: &str, delim: Delim, line_no: u64, col: usize) -> Result<f64, RecordingError> {
    let fields = split_fields(line, delim);
    let cell = fields.get(col).ok_or_else(|| {
        RecordingError::malformed(
            F,
            format!(
                "line {line_no} has {} field(s), column {col} is missing",
                fields.len()
            ),
        )
    })?;
    parse_number(cell).ok_or_else(|| RecordingError::NonNumeric {
        row: line_no,
        col,
        value: cut(cell),
    })
}

/// Median of the positive-or-not steps between consecutive times.
fn median_step(times: &[f64]) -> Option<f64> {
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() {
        return None;
    }
    steps.sort_by(f64::total_cmp);
    let mid = steps.len() / 2;
    let m = if steps.len() % 2 == 1 {
        steps[mid]
    } else {
        0.5 * (steps[mid - 1] + steps[mid])
    };
    Some(m)
}

impl CsvSource {
    pub(crate) fn open(
        path: &Path,
        signal: Option<&str>,
    ) -> Result<(Opened, CsvSource), RecordingError> {
        let file = File::open(path).map_err(|e| RecordingError::io(path, e))?;
        let mut lines = Lines {
            reader: BufReader::new(file),
            path: path.to_path_buf(),
            buf: Vec::new(),
            line_no: 0,
        };
        let Some((first_no, first)) = lines.next_line()? else {
            return Err(RecordingError::empty(F, "no lines"));
        };
        let delim = Delim::detect(&first);
        let cells = split_fields(&first, delim);
        let header = cells
            .iter()
            .any(|c| !c.trim().is_empty() && parse_number(c).is_none());
        let names: Vec<String> = if header {
            cells.iter().map(|c| c.trim().to_string()).collect()
        } else {
            (0..cells.len()).map(|i| i.to_string()).collect()
        };
        let time_col = if header {
            names.iter().position(|n| is_time_name(n))
        } else {
            None
        };
        let col = match signal {
            Some(s) => names
                .iter()
                .position(|n| n == s)
                .or_else(|| names.iter().position(|n| n.eq_ignore_ascii_case(s.trim())))
                .or_else(|| s.trim().parse::<usize>().ok().filter(|&i| i < names.len()))
                .ok_or_else(|| RecordingError::MissingVariable {
                    name: s.to_string(),
                    available: names.clone(),
                })?,
            None => (0..names.len())
                .find(|&i| Some(i) != time_col)
                .ok_or_else(|| RecordingError::MissingVariable {
                    name: "(first non-time column)".to_string(),
                    available: names.clone(),
                })?,
        };
        let signal_name = names.get(col).cloned().unwrap_or_default();

        // Look ahead: at least one data row, and enough rows for the time step.
        let want = if time_col.is_some() {
            LOOKAHEAD_ROWS
        } else {
            1
        };
        let mut pending = VecDeque::new();
        let mut times = Vec::new();
        let mut done = false;
        let mut first_data = if header {
            None
        } else {
            Some((first_no, first))
        };
        while pending.len() < want {
            let next = match first_data.take() {
                Some(l) => Some(l),
                None => lines.next_line()?,
            };
            let Some((no, line)) = next else {
                done = true;
                break;
            };
            pending.push_back(cell_value(&line, delim, no, col)? as f32);
            if let Some(tc) = time_col {
                times.push(cell_value(&line, delim, no, tc)?);
            }
        }
        if pending.is_empty() {
            return Err(RecordingError::empty(F, "no data rows"));
        }
        let file_fs_hz = match time_col {
            Some(tc) if times.len() >= 2 => {
                let step = median_step(&times).unwrap_or(0.0);
                if !(step.is_finite() && step > 0.0) {
                    return Err(RecordingError::malformed(
                        F,
                        format!(
                            "time column {:?} does not increase (median step {step})",
                            names.get(tc).map_or("", String::as_str)
                        ),
                    ));
                }
                Some(1.0 / step)
            }
            _ => None,
        };
        let opened = Opened {
            file_fs_hz,
            shaft_hz: None,
            radial_load_n: None,
            signal_name,
            samples: if done {
                Some(pending.len() as u64)
            } else {
                None
            },
            signals: names
                .iter()
                .enumerate()
                .filter(|&(i, _)| Some(i) != time_col)
                .map(|(_, n)| n.clone())
                .collect(),
        };
        Ok((
            opened,
            CsvSource {
                lines,
                delim,
                col,
                pending,
                done,
            },
        ))
    }

    pub(crate) fn read_block(&mut self, buf: &mut [f32]) -> Result<usize, RecordingError> {
        let mut n = 0;
        for slot in buf.iter_mut() {
            if let Some(v) = self.pending.pop_front() {
                *slot = v;
            } else if self.done {
                break;
            } else {
                match self.lines.next_line()? {
                    Some((no, line)) => *slot = cell_value(&line, self.delim, no, self.col)? as f32,
                    None => {
                        self.done = true;
                        break;
                    }
                }
            }
            n += 1;
        }
        Ok(n)
    }
}
