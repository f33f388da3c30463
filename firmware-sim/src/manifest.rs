//! The shared recordings' `manifest.csv`: one row per recording file.
//!
//! Columns (by header name, in any order, case-insensitive): only `path` is required. The
//! others, each optional and `None` where absent or empty:
//!
//! - the run: `table` (a `.tbl` path, relative to the manifest's folder or absolute, or a
//!   shipped table's name such as `NU1007`; resolved by `firmware-sim batch`), `fs_hz`
//!   (needed where the file states no rate: CSV, NPY), `signal_variable` (else the file's
//!   first signal), `shaft_rpm` or `speed_hz` (else the file's), `radial_load_n`;
//! - the truth: `fault` (`outer`, `inner`, `none`, or other text as written), `size_mm`;
//! - the file's identity: `sha256` (checked by `batch` where given), `samples`;
//! - description: `dataset`, `bearing` (empty where absent), `motor_load`, `rpm_variable`.
//!
//! `size_mm` and `radial_load_n` are `None` where empty or not a number (e.g.
//! `not documented`); `shaft_rpm`, `speed_hz`, `fs_hz` and `samples`, where given, must be
//! valid (positive numbers, a whole number). The shared recordings' manifest has all 13
//! columns but `table` and `speed_hz`.
//!
//! ```no_run
//! use firmware_sim::manifest::{recordings_dir, Manifest};
//! let dir = recordings_dir().expect("shared recordings");
//! let m = Manifest::read(dir.join("manifest.csv"))?;
//! for row in &m.rows {
//!     let rec = firmware_sim::open(m.file(row), &row.open_options())?;
//!     println!("{} {} Hz", row.path.display(), rec.fs_hz());
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

mod folder;

pub use folder::SidecarError;

use crate::recording::csv::{split_fields, Delim};
use crate::recording::OpenOptions;

/// Environment variable naming the shared recordings folder.
pub const RECORDINGS_ENV: &str = "SPALLGAUGE_RECORDINGS";

/// The shared recordings folder: `$SPALLGAUGE_RECORDINGS` if set, else
/// `<workspace>/../shared/recordings` as seen from this crate's source; `None` if that
/// folder does not exist.
pub fn recordings_dir() -> Option<PathBuf> {
    let (dir, _) = recordings_candidate();
    dir.is_dir().then_some(dir)
}

/// Where the shared recordings are looked for, and whether that came from
/// `$SPALLGAUGE_RECORDINGS`.
fn recordings_candidate() -> (PathBuf, bool) {
    match std::env::var_os(RECORDINGS_ENV) {
        Some(d) if !d.is_empty() => (PathBuf::from(d), true),
        _ => (
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/recordings"),
            false,
        ),
    }
}

/// The shared recordings folder for the test `test`, which needs it; panics, naming the test
/// and where the folder was looked for, where it is absent.
///
/// Whether such a test runs is decided when the crate is built, by `firmware-sim/build.rs`:
/// where the folder is absent and `CI` is not `true`/`1`, the cfg `no_shared_recordings` is
/// set and the test, marked `#[cfg_attr(no_shared_recordings, ignore = "...")]`, is listed as
/// ignored with its reason; it never passes without running. Otherwise it runs and this
/// looks the folder up, so under `CI=true` (or where the folder was removed after the build)
/// it fails rather than passing on nothing.
#[cfg(test)]
pub(crate) fn required_recordings_dir(test: &str) -> PathBuf {
    required(test, recordings_dir(), missing_dir_message)
}

/// One file of the shared recordings (`rel`, relative to the folder, e.g.
/// `cwru/normal_0_97.mat`) for the test `test`: as [`required_recordings_dir`], and panics
/// as well where the folder is present but the file is not.
#[cfg(test)]
pub(crate) fn required_recording(test: &str, rel: &str) -> PathBuf {
    let p = required_recordings_dir(test).join(rel);
    let found = p.is_file().then(|| p.clone());
    required(test, found, || format!("{} is missing", p.display()))
}

/// `found`, or a panic naming `test` and saying `why` (called only when `found` is `None`).
#[cfg(test)]
fn required(test: &str, found: Option<PathBuf>, why: impl FnOnce() -> String) -> PathBuf {
    found.unwrap_or_else(|| {
        #[allow(clippy::panic)]
        {
            panic!(
                "{test}: {}; this test needs the shared recordings (it is ignored only where \
                 they were absent when it was built and CI is not set)",
                why()
            )
        }
    })
}

/// Why [`recordings_dir`] found no folder: where it looked, and whether
/// `$SPALLGAUGE_RECORDINGS` said so.
#[cfg(test)]
fn missing_dir_message() -> String {
    match recordings_candidate() {
        (d, true) => format!(
            "no shared recordings folder ({RECORDINGS_ENV}={} is not a folder)",
            d.display()
        ),
        (d, false) => format!(
            "no shared recordings folder ({} does not exist; set {RECORDINGS_ENV} to point elsewhere)",
            d.display()
        ),
    }
}

/// Kind of fault in a recording.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum FaultKind {
    /// Outer-race fault.
    Outer,
    /// Inner-race fault.
    Inner,
    /// Healthy bearing.
    None,
    /// Anything else, as written.
    Other(String),
}

impl FaultKind {
    fn parse(s: &str) -> FaultKind {
        match s.trim().to_ascii_lowercase().as_str() {
            "outer" => FaultKind::Outer,
            "inner" => FaultKind::Inner,
            "none" => FaultKind::None,
            _ => FaultKind::Other(s.trim().to_string()),
        }
    }
}

impl fmt::Display for FaultKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(match self {
            FaultKind::Outer => "outer",
            FaultKind::Inner => "inner",
            FaultKind::None => "none",
            FaultKind::Other(s) => s,
        })
    }
}

/// Serialised as its `Display`: `outer`, `inner`, `none`, or the text as written.
impl serde::Serialize for FaultKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// One manifest row.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifestRow {
    /// 1-based line of the manifest file the row is on.
    pub line: usize,
    /// File path relative to the manifest's folder (or absolute).
    pub path: PathBuf,
    /// The table to run the row with, as written (`table` column): a path or a name.
    pub table: Option<String>,
    /// Data set (`CWRU`, `MFPT`); empty where not given.
    pub dataset: String,
    /// Bearing description; empty where not given.
    pub bearing: String,
    /// True fault kind, where given.
    pub fault: Option<FaultKind>,
    /// Fault size in mm, where known.
    pub size_mm: Option<f64>,
    /// Radial load in N, where known.
    pub radial_load_n: Option<f64>,
    /// Motor load description (CWRU, e.g. `0 hp motor load`).
    pub motor_load: Option<String>,
    /// Shaft speed in rpm, where given (`shaft_rpm`).
    pub shaft_rpm: Option<f64>,
    /// Shaft speed in Hz, where given (`speed_hz`; a manifest has this or `shaft_rpm`).
    pub speed_hz: Option<f64>,
    /// Variable holding the rpm in the file (CWRU `X###RPM`).
    pub rpm_variable: Option<String>,
    /// Sampling rate in Hz, where given.
    pub fs_hz: Option<f64>,
    /// Variable holding the signal (`X###_DE_time`, `bearing.gs`), where given.
    pub signal_variable: Option<String>,
    /// Number of samples of the signal, where given.
    pub samples: Option<u64>,
    /// SHA-256 of the file, lowercase hex, where given.
    pub sha256: Option<String>,
}

impl ManifestRow {
    /// Shaft speed in Hz, where given.
    pub fn shaft_hz(&self) -> Option<f64> {
        self.shaft_rpm.map(|r| r / 60.0).or(self.speed_hz)
    }

    /// Options that open this row's file with its signal and sampling rate (each where
    /// given).
    pub fn open_options(&self) -> OpenOptions {
        OpenOptions {
            signal: self.signal_variable.clone(),
            fs_hz: self.fs_hz,
        }
    }
}

/// A parsed manifest and the folder its paths are relative to.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// Folder holding the manifest; row paths are relative to it.
    pub root: PathBuf,
    /// The rows in file order.
    pub rows: Vec<ManifestRow>,
}

impl Manifest {
    /// Read and parse a manifest file; or, where `path` is a folder or a glob (`*`, `?` in
    /// its file name), one row per recording in it, with its sidecar's cells (`folder`).
    pub fn read(path: impl AsRef<Path>) -> Result<Manifest, ManifestError> {
        let path = path.as_ref();
        if folder::is_folder_or_glob(path) {
            return folder::read(path);
        }
        let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let rows = parse(&text)?;
        let root = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(Manifest { root, rows })
    }

    /// The full path of a row's file.
    pub fn file(&self, row: &ManifestRow) -> PathBuf {
        self.root.join(&row.path)
    }

    /// The row for a file, by its manifest path (`cwru/x.mat`) or, failing that, its file name.
    pub fn find(&self, path: impl AsRef<Path>) -> Option<&ManifestRow> {
        let path = path.as_ref();
        self.rows
            .iter()
            .find(|r| r.path == path || self.root.join(&r.path) == path)
            .or_else(|| {
                let name = path.file_name()?;
                self.rows.iter().find(|r| r.path.file_name() == Some(name))
            })
    }
}

/// Errors from reading a manifest.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ManifestError {
    /// The file could not be read.
    #[error("cannot read manifest {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// No header line.
    #[error("manifest is empty")]
    Empty,
    /// A folder or a glob without a recording in it.
    #[error("no recordings (.wav, .csv, .npy, .mat) in {}", pattern.display())]
    NoRecordings {
        /// The folder or the glob.
        pattern: PathBuf,
    },
    /// A recording's sidecar (`<file>.json`) cannot be read or is refused.
    #[error("sidecar {}", path.display())]
    Sidecar {
        /// The sidecar.
        path: PathBuf,
        /// Why.
        #[source]
        source: SidecarError,
    },
    /// A required column is absent from the header.
    #[error("manifest has no column {0:?}")]
    MissingColumn(&'static str),
    /// Two columns that say the same thing are both in the header.
    #[error("manifest has both columns {0:?} and {1:?}: give one")]
    ConflictingColumns(&'static str, &'static str),
    /// A row has a different number of fields than the header.
    #[error("manifest line {line}: {found} fields, header has {expected}")]
    FieldCount {
        /// 1-based line number.
        line: usize,
        /// Fields in the row.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// A required field is empty or not a valid value.
    #[error("manifest line {line}, column {column}: invalid value {value:?}")]
    BadField {
        /// 1-based line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The field's text.
        value: String,
        /// What is wrong with it.
        #[source]
        reason: BadValue,
    },
}

/// What is wrong with a manifest field ([`ManifestError::BadField`]'s source).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum BadValue {
    /// A required text field is empty.
    #[error("the field is empty")]
    Empty,
    /// A number field does not parse as a number.
    #[error("not a number")]
    NotANumber(#[source] std::num::ParseFloatError),
    /// A number field parses but is not finite and above zero.
    #[error("not a finite number above zero")]
    NotPositive,
    /// A count field does not parse as a whole number.
    #[error("not a whole number")]
    NotACount(#[source] std::num::ParseIntError),
}

/// The columns read (all but `path` optional).
const COLUMNS: [&str; 15] = [
    "path",
    "table",
    "dataset",
    "bearing",
    "fault",
    "size_mm",
    "radial_load_n",
    "motor_load",
    "shaft_rpm",
    "speed_hz",
    "rpm_variable",
    "fs_hz",
    "signal_variable",
    "samples",
    "sha256",
];

/// Parse manifest text (header line plus rows; blank lines are skipped).
pub fn parse(text: &str) -> Result<Vec<ManifestRow>, ManifestError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or(ManifestError::Empty)?;
    let header = header.strip_prefix('\u{feff}').unwrap_or(header);
    let delim = Delim::Char(',');
    let names: Vec<String> = split_fields(header, delim)
        .iter()
        .map(|s| s.trim().to_ascii_lowercase())
        .collect();
    let mut index = HashMap::new();
    for col in COLUMNS {
        if let Some(i) = names.iter().position(|n| n == col) {
            index.insert(col, i);
        }
    }
    if !index.contains_key("path") {
        return Err(ManifestError::MissingColumn("path"));
    }
    if index.contains_key("shaft_rpm") && index.contains_key("speed_hz") {
        return Err(ManifestError::ConflictingColumns("shaft_rpm", "speed_hz"));
    }
    let mut rows = Vec::new();
    for (line, text) in lines {
        let fields = split_fields(text, delim);
        if fields.len() != names.len() {
            return Err(ManifestError::FieldCount {
                line,
                found: fields.len(),
                expected: names.len(),
            });
        }
        let get = |col: &str| -> &str {
            index
                .get(col)
                .and_then(|&i| fields.get(i))
                .map_or("", |s| s.trim())
        };
        rows.push(row_from_cells(line, get)?);
    }
    Ok(rows)
}

/// One row from its cells by column name (`get` gives `""` for an absent or empty cell), on
/// line `line` of its manifest (for a folder, the file's 1-based place in it).
pub(crate) fn row_from_cells<'a>(
    line: usize,
    get: impl Fn(&str) -> &'a str,
) -> Result<ManifestRow, ManifestError> {
    let bad = |column: &'static str, reason: BadValue| ManifestError::BadField {
        line,
        column,
        value: get(column).to_string(),
        reason,
    };
    let required = |col: &'static str| -> Result<String, ManifestError> {
        let v = get(col);
        if v.is_empty() {
            Err(bad(col, BadValue::Empty))
        } else {
            Ok(v.to_string())
        }
    };
    let optional_text = |col: &'static str| Some(get(col).to_string()).filter(|s| !s.is_empty());
    let optional_number =
        |col: &'static str| get(col).parse::<f64>().ok().filter(|v| v.is_finite());
    // A number that, where given, must be finite and above zero.
    let positive = |col: &'static str| -> Result<Option<f64>, ManifestError> {
        if get(col).is_empty() {
            return Ok(None);
        }
        let v = get(col)
            .parse::<f64>()
            .map_err(|e| bad(col, BadValue::NotANumber(e)))?;
        if v.is_finite() && v > 0.0 {
            Ok(Some(v))
        } else {
            Err(bad(col, BadValue::NotPositive))
        }
    };
    let samples = match get("samples") {
        "" => None,
        v => Some(
            v.parse::<u64>()
                .map_err(|e| bad("samples", BadValue::NotACount(e)))?,
        ),
    };
    Ok(ManifestRow {
        line,
        path: PathBuf::from(required("path")?),
        table: optional_text("table"),
        dataset: get("dataset").to_string(),
        bearing: get("bearing").to_string(),
        fault: Some(get("fault"))
            .filter(|s| !s.is_empty())
            .map(FaultKind::parse),
        size_mm: optional_number("size_mm"),
        radial_load_n: optional_number("radial_load_n"),
        motor_load: optional_text("motor_load"),
        shaft_rpm: positive("shaft_rpm")?,
        speed_hz: positive("speed_hz")?,
        rpm_variable: optional_text("rpm_variable"),
        fs_hz: positive("fs_hz")?,
        signal_variable: optional_text("signal_variable"),
        samples,
        sha256: optional_text("sha256").map(|h| h.to_ascii_lowercase()),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;

    const SAMPLE: &str = "path,dataset,bearing,fault,size_mm,radial_load_n,motor_load,shaft_rpm,rpm_variable,fs_hz,signal_variable,samples,sha256\n\
cwru/12k_Drive_End_OR021@6_0_234.mat,CWRU,SKF 6205-2RS JEM,outer,0.5334,,0 hp motor load,1796,X234RPM,12000,X234_DE_time,122426,ABCDEF\n\
\n\
mfpt/OuterRaceFault_vload_1.mat,MFPT,NICE (8 rollers),outer,not documented,111,,1500,,48828,bearing.gs,146484,8a19\n";

    #[test]
    fn parses_both_kinds_of_row() {
        let rows = parse(SAMPLE).unwrap();
        assert_eq!(rows.len(), 2);
        let c = &rows[0];
        assert_eq!(
            c.path,
            PathBuf::from("cwru/12k_Drive_End_OR021@6_0_234.mat")
        );
        assert_eq!(c.line, 2);
        assert_eq!(c.table, None);
        assert_eq!(c.fault, Some(FaultKind::Outer));
        assert_eq!(c.size_mm, Some(0.5334));
        assert_eq!(c.radial_load_n, None);
        assert_eq!(c.motor_load.as_deref(), Some("0 hp motor load"));
        assert_eq!(c.rpm_variable.as_deref(), Some("X234RPM"));
        assert_eq!(c.fs_hz, Some(12000.0));
        assert_eq!(c.samples, Some(122426));
        assert_eq!(c.sha256.as_deref(), Some("abcdef"));
        let m = &rows[1];
        assert_eq!(m.line, 4);
        assert_eq!(m.size_mm, None);
        assert_eq!(m.radial_load_n, Some(111.0));
        assert_eq!(m.motor_load, None);
        assert_eq!(m.rpm_variable, None);
        assert_eq!(m.signal_variable.as_deref(), Some("bearing.gs"));
        assert!((m.shaft_hz().unwrap() - 25.0).abs() < 1e-12);
        let o = m.open_options();
        assert_eq!(o.signal.as_deref(), Some("bearing.gs"));
        assert_eq!(o.fs_hz, Some(48828.0));
    }

    #[test]
    fn only_path_is_required() {
        let text = "PATH,fs_hz,table,speed_hz\n\
a.wav,,NU1007,3\n\
b.csv,20000,../t/x.tbl,\n";
        let rows = parse(text).unwrap();
        assert_eq!(rows.len(), 2);
        let a = &rows[0];
        assert_eq!(a.path, PathBuf::from("a.wav"));
        assert_eq!(a.table.as_deref(), Some("NU1007"));
        assert_eq!((a.fs_hz, a.shaft_hz()), (None, Some(3.0)));
        assert_eq!(
            (a.fault.clone(), a.size_mm, a.radial_load_n),
            (None, None, None)
        );
        assert_eq!(
            (a.sha256.clone(), a.samples, a.signal_variable.clone()),
            (None, None, None)
        );
        assert_eq!((a.dataset.as_str(), a.bearing.as_str()), ("", ""));
        let b = &rows[1];
        assert_eq!(b.line, 3);
        assert_eq!((b.fs_hz, b.shaft_hz()), (Some(20000.0), None));
        assert_eq!(b.table.as_deref(), Some("../t/x.tbl"));
        let o = b.open_options();
        assert_eq!((o.signal, o.fs_hz), (None, Some(20000.0)));
        // A number that is given must be valid.
        assert!(matches!(
            parse("path,speed_hz\na.wav,-3\n"),
            Err(ManifestError::BadField {
                line: 2,
                column: "speed_hz",
                reason: BadValue::NotPositive,
                ..
            })
        ));
    }

    #[test]
    fn rejects_bad_manifests() {
        assert!(matches!(parse(""), Err(ManifestError::Empty)));
        assert!(matches!(
            parse("dataset,fs_hz\nx,1\n"),
            Err(ManifestError::MissingColumn("path"))
        ));
        assert!(matches!(
            parse("path,shaft_rpm,speed_hz\nx,60,1\n"),
            Err(ManifestError::ConflictingColumns("shaft_rpm", "speed_hz"))
        ));
        let short = SAMPLE.replace(",ABCDEF", "");
        assert!(matches!(
            parse(&short),
            Err(ManifestError::FieldCount { line: 2, .. })
        ));
        let bad_fs = SAMPLE.replace(",12000,", ",fast,");
        let e = parse(&bad_fs).unwrap_err();
        assert!(matches!(
            e,
            ManifestError::BadField {
                line: 2,
                column: "fs_hz",
                ..
            }
        ));
        assert!(e.to_string().contains("fast"));
        let reason = std::error::Error::source(&e).map(ToString::to_string);
        assert_eq!(reason.as_deref(), Some("not a number"));
        assert!(matches!(
            parse(&SAMPLE.replace(",12000,", ",-1,")),
            Err(ManifestError::BadField {
                reason: BadValue::NotPositive,
                ..
            })
        ));
        assert!(matches!(
            parse(&SAMPLE.replace(",122426,", ",many,")),
            Err(ManifestError::BadField {
                column: "samples",
                reason: BadValue::NotACount(_),
                ..
            })
        ));
    }

    #[test]
    #[cfg_attr(
        no_shared_recordings,
        ignore = "needs ../shared/recordings or $SPALLGAUGE_RECORDINGS (see firmware-sim/build.rs)"
    )]
    fn reads_the_shared_manifest() {
        let dir = required_recordings_dir("reads_the_shared_manifest");
        let m = Manifest::read(dir.join("manifest.csv")).unwrap();
        assert_eq!(m.rows.len(), 45);
        let count = |d: &str| m.rows.iter().filter(|r| r.dataset == d).count();
        assert_eq!(
            (count("CWRU"), count("MFPT"), count("HIT-SM")),
            (14, 10, 21)
        );
        assert!(m.rows.iter().all(|r| m.file(r).is_file()));
        let r = m.find("cwru/normal_0_97.mat").unwrap();
        assert_eq!(r.fault, Some(FaultKind::None));
        assert_eq!(r.fs_hz, Some(48000.0));
        let r = m.find("OuterRaceFault_vload_1.mat").unwrap();
        assert_eq!(r.dataset, "MFPT");
        assert_eq!(r.samples, Some(146484));
        // HIT-SM: documented size, no radial load, speed only in the manifest, the signal's
        // name differs from file to file.
        let r = m.find("hitsm-sq/OR5_900.mat").unwrap();
        assert_eq!(r.dataset, "HIT-SM");
        assert_eq!(r.bearing, "6205 (HIT-SM SpectraQuest MFS rig)");
        assert_eq!(r.fault, Some(FaultKind::Outer));
        assert_eq!(r.size_mm, Some(2.05));
        assert_eq!(r.radial_load_n, None);
        assert_eq!(r.motor_load.as_deref(), Some("cantilever 5 kg"));
        assert_eq!(r.shaft_rpm, Some(900.0));
        assert!((r.shaft_hz().unwrap() - 15.0).abs() < 1e-12);
        assert_eq!(r.rpm_variable, None);
        assert_eq!(r.fs_hz, Some(51200.0));
        assert_eq!(r.signal_variable.as_deref(), Some("z15_1"));
        assert_eq!(r.samples, Some(262_144));
        let r = m.find("hitsm-sq/Normal_600.mat").unwrap();
        assert_eq!((r.fault.clone(), r.size_mm), (Some(FaultKind::None), None));
        assert_eq!(r.signal_variable.as_deref(), Some("VarName1"));
        // Every HIT-SM fault row documents its size; every HIT-SM file is 5.12 s at 51.2 kHz.
        for r in m.rows.iter().filter(|r| r.dataset == "HIT-SM") {
            let what = r.path.display();
            assert_eq!(
                r.size_mm.is_some(),
                r.fault != Some(FaultKind::None),
                "{what}"
            );
            assert_eq!(
                (r.fs_hz, r.samples),
                (Some(51200.0), Some(262_144)),
                "{what}"
            );
            assert!(
                r.shaft_rpm
                    .is_some_and(|v| [600.0, 900.0, 1200.0].contains(&v)),
                "{what}"
            );
            assert!(r.sha256.as_ref().is_some_and(|h| h.len() == 64), "{what}");
        }
    }

    #[test]
    fn required_gives_what_was_found() {
        let p = PathBuf::from("somewhere");
        assert_eq!(required("t", Some(p.clone()), || unreachable!()), p);
    }

    #[test]
    #[should_panic(expected = "t: because; this test needs the shared recordings")]
    fn required_panics_where_absent() {
        let _ = required("t", None, || "because".to_string());
    }
}
