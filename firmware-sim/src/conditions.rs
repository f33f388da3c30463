//! Time-varying operating conditions for a replay: a CSV of `t_s,speed_hz,load_n` that
//! `firmware-sim run --conditions` reads (what `table-gen simulate --schedule` writes beside
//! its recording).
//!
//! The header is required (the three columns, in that order). Each row gives the shaft speed
//! (Hz) and the radial load (N) from its time on (s of stream); an empty cell keeps the
//! previous value. Rows are in time order (equal times: the later row wins); speeds and loads
//! are positive and finite, times finite and at least 0.

use std::path::Path;

/// The header a conditions file starts with.
pub const HEADER: &str = "t_s,speed_hz,load_n";

/// One row: from `t_s` on, the speed and/or the load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    /// Line of the file (1 is the header), for errors.
    pub line: usize,
    /// Stream time, s.
    pub t_s: f64,
    /// Shaft speed, Hz (`None`: unchanged).
    pub speed_hz: Option<f64>,
    /// Radial load, N (`None`: unchanged).
    pub load_n: Option<f64>,
}

/// A parsed conditions file: its rows, in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Conditions {
    /// The rows.
    pub rows: Vec<Condition>,
}

/// Why a conditions file is refused. Each names the line (1 is the header).
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum ConditionsError {
    /// The first line is not the header.
    #[error("line 1: expected the header \"{HEADER}\", found {found:?}")]
    MissingHeader {
        /// The first line (empty for an empty file).
        found: String,
    },
    /// A row without three cells.
    #[error("line {line}: expected 3 cells (t_s,speed_hz,load_n), found {found}")]
    Cells {
        /// Line.
        line: usize,
        /// Cells found.
        found: usize,
    },
    /// A cell that is not a number (or an empty time).
    #[error("line {line}: {column} {text:?} is not a number")]
    NotANumber {
        /// Line.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The cell.
        text: String,
    },
    /// A time before the previous row's.
    #[error("line {line}: t_s {t_s} is before the previous row's {previous_s} (rows must be in time order)")]
    Decreasing {
        /// Line.
        line: usize,
        /// This row's time, s.
        t_s: f64,
        /// The previous row's, s.
        previous_s: f64,
    },
    /// A negative or non-finite time.
    #[error("line {line}: t_s {t_s} must be finite and at least 0")]
    BadTime {
        /// Line.
        line: usize,
        /// The time, s.
        t_s: f64,
    },
    /// A speed or load that is not positive and finite.
    #[error("line {line}: {column} {value} must be positive and finite")]
    NotPositive {
        /// Line.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The value.
        value: f64,
    },
    /// A header and no rows.
    #[error("no rows after the header")]
    Empty,
}

impl Conditions {
    /// Parse a conditions file's text.
    pub fn parse(text: &str) -> Result<Self, ConditionsError> {
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
        let header = lines.next().map(|(_, l)| l).unwrap_or_default();
        let cells: Vec<&str> = header.split(',').map(str::trim).collect();
        if cells != ["t_s", "speed_hz", "load_n"] {
            return Err(ConditionsError::MissingHeader {
                found: header.to_string(),
            });
        }
        let mut rows: Vec<Condition> = Vec::new();
        for (line, l) in lines {
            if l.is_empty() {
                continue;
            }
            let cells: Vec<&str> = l.split(',').map(str::trim).collect();
            let [t, speed, load] = cells.as_slice() else {
                return Err(ConditionsError::Cells {
                    line,
                    found: cells.len(),
                });
            };
            let num = |column: &'static str, text: &str| {
                text.parse::<f64>()
                    .map_err(|_| ConditionsError::NotANumber {
                        line,
                        column,
                        text: text.to_string(),
                    })
            };
            let positive = |column: &'static str, text: &str| -> Result<_, ConditionsError> {
                if text.is_empty() {
                    return Ok(None);
                }
                let value = num(column, text)?;
                if !(value.is_finite() && value > 0.0) {
                    return Err(ConditionsError::NotPositive {
                        line,
                        column,
                        value,
                    });
                }
                Ok(Some(value))
            };
            let t_s = num("t_s", t)?;
            if !(t_s.is_finite() && t_s >= 0.0) {
                return Err(ConditionsError::BadTime { line, t_s });
            }
            if let Some(p) = rows.last() {
                if t_s < p.t_s {
                    return Err(ConditionsError::Decreasing {
                        line,
                        t_s,
                        previous_s: p.t_s,
                    });
                }
            }
            rows.push(Condition {
                line,
                t_s,
                speed_hz: positive("speed_hz", speed)?,
                load_n: positive("load_n", load)?,
            });
        }
        if rows.is_empty() {
            return Err(ConditionsError::Empty);
        }
        Ok(Self { rows })
    }

    /// Read and parse a conditions file.
    pub fn read(path: &Path) -> Result<Self, ReadError> {
        let text = std::fs::read_to_string(path).map_err(ReadError::Io)?;
        Self::parse(&text).map_err(ReadError::Parse)
    }

    /// The values at t = 0 (the rows at time 0; `None` where they give none).
    pub fn initial(&self) -> (Option<f64>, Option<f64>) {
        self.rows
            .iter()
            .take_while(|r| r.t_s <= 0.0)
            .fold((None, None), |(s, q), r| (r.speed_hz.or(s), r.load_n.or(q)))
    }

    /// Whether any row gives a speed.
    pub fn has_speed(&self) -> bool {
        self.rows.iter().any(|r| r.speed_hz.is_some())
    }

    /// Whether any row gives a load.
    pub fn has_load(&self) -> bool {
        self.rows.iter().any(|r| r.load_n.is_some())
    }
}

/// Why [`Conditions::read`] failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file could not be read.
    #[error("cannot read it")]
    Io(#[source] std::io::Error),
    /// Its content is refused.
    #[error(transparent)]
    Parse(ConditionsError),
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn rows_with_empty_cells_keep_the_previous_value() {
        let c = Conditions::parse("t_s,speed_hz,load_n\n0,3,1200\n\n20,,300\n25.5,3.5,\n").unwrap();
        assert_eq!(c.rows.len(), 3);
        assert_eq!(c.rows[1].line, 4);
        assert_eq!(c.rows[1].speed_hz, None);
        assert_eq!(c.rows[1].load_n, Some(300.0));
        assert_eq!(c.rows[2].load_n, None);
        assert_eq!(c.initial(), (Some(3.0), Some(1200.0)));
        let late = Conditions::parse("t_s,speed_hz,load_n\n5,3,1200\n").unwrap();
        assert_eq!(late.initial(), (None, None));
    }

    #[test]
    fn bad_files_are_refused_with_the_line() {
        use ConditionsError as E;
        let h = "t_s,speed_hz,load_n\n";
        let cases: [(String, E, &str); 7] = [
            (
                "0,3,1200\n".into(),
                E::MissingHeader {
                    found: "0,3,1200".into(),
                },
                "line 1: expected the header",
            ),
            (
                format!("{h}0,3,1200\n1,three,1200\n"),
                E::NotANumber {
                    line: 3,
                    column: "speed_hz",
                    text: "three".into(),
                },
                "line 3: speed_hz \"three\" is not a number",
            ),
            (
                format!("{h}5,3,1200\n4,3,300\n"),
                E::Decreasing {
                    line: 3,
                    t_s: 4.0,
                    previous_s: 5.0,
                },
                "line 3: t_s 4 is before",
            ),
            (
                format!("{h}0,3,-300\n"),
                E::NotPositive {
                    line: 2,
                    column: "load_n",
                    value: -300.0,
                },
                "line 2: load_n -300 must be positive",
            ),
            (
                format!("{h}0,0,300\n"),
                E::NotPositive {
                    line: 2,
                    column: "speed_hz",
                    value: 0.0,
                },
                "line 2: speed_hz 0 must be positive",
            ),
            (
                format!("{h}0,3\n"),
                E::Cells { line: 2, found: 2 },
                "line 2: expected 3 cells",
            ),
            (
                format!("{h}-1,3,300\n"),
                E::BadTime { line: 2, t_s: -1.0 },
                "line 2: t_s -1 must be finite",
            ),
        ];
        for (text, want, msg) in cases {
            let e = Conditions::parse(&text).unwrap_err();
            assert_eq!(e, want, "{text:?}");
            assert!(e.to_string().starts_with(msg), "{e} / {msg}");
        }
        assert_eq!(Conditions::parse(h).unwrap_err(), ConditionsError::Empty);
    }
}
