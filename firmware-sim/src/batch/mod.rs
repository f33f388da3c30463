//! Run every recording of a manifest ([`crate::manifest`]) through the estimator.
//!
//! Each row's table is, in this order: the row's `table` cell, else `--table`
//! ([`BatchOptions::table`]), else the one [`table_for_bearing`] gives for its bearing and
//! data set (the shared recordings' manifest, which has no `table` column). A table is a
//! `.tbl` path (a cell's relative to the manifest's folder, `--table`'s to the current one)
//! or a shipped table's name (`NU1007`: `<tables>/NU1007.tbl`). Every row's table is resolved
//! and read before any row runs: one that cannot be is a [`BatchError::Table`] naming the
//! line and the column. Each row then runs with its own sampling rate, signal, shaft speed
//! and radial load where the manifest gives them (else the file's), fault `auto`; a row whose
//! `sha256` is given is checked against its file first. A row that cannot run (its file
//! unreadable, not the file the manifest describes) is recorded with status `error` and the
//! batch goes on.
//!
//! Here: running the rows. The results' size accuracy against the documented sizes
//! ([`SizeAccuracy`], [`BatchResults::summary`]) is in `accuracy`; their text, CSV and JSON
//! forms ([`BatchResults::write`]) in `output`.

mod accuracy;
mod output;
mod parallel;

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use estimator_core::estimator::{FaultSelect, Status};
use estimator_core::table::FaultKind as Kind;
use serde::Serialize;

use crate::explain::explain;
use crate::manifest::{FaultKind, Manifest, ManifestError, ManifestRow};
use crate::report::{FaultFinding, LoadSource, RunStatus};
use crate::run::{read_table, run_with_table, RefineSpeed, RunError, RunOptions};

pub use accuracy::{SizeAccuracy, CONFIDENT_WRONG_PCT, WITHIN_PCT};

/// The table file name (in the tables folder) for a manifest row's bearing and data set.
///
/// HIT-SM rows get their own table (`HIT-SM.tbl`: its rig and load differ from CWRU's) even
/// though their bearing is a 6205 too, so the data set is checked first.
pub fn table_for_bearing(bearing: &str, dataset: &str) -> Option<&'static str> {
    let b = bearing.to_ascii_uppercase();
    let d = dataset.to_ascii_uppercase();
    if d == "HIT-SM" || b.contains("HIT-SM") {
        Some("HIT-SM.tbl")
    } else if b.contains("6205") {
        Some("6205.tbl")
    } else if b.contains("6203") {
        Some("6203.tbl")
    } else if b.contains("NU1007") {
        Some("NU1007.tbl")
    } else if d == "MFPT" || b.contains("NICE") {
        Some("MFPT.tbl")
    } else {
        None
    }
}

/// How a batch runs its rows.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    /// The folder a table *name* is looked up in (`<tables>/<name>.tbl`), and the bearing
    /// match's tables are in.
    pub tables: PathBuf,
    /// The table of every row without a `table` cell (`--table`): a path (relative to the
    /// current folder) or a name.
    pub table: Option<String>,
    /// Samples per `process()` call.
    pub block: usize,
    /// Threads the rows run on (`None`: one per core). The results are the same whatever
    /// the count: in manifest order, each row run alone.
    pub threads: Option<usize>,
    /// Show a bar of rows done (drawn only where stdout and stderr are terminals).
    pub progress: bool,
    /// The conditions of every row that gives none of its own (`--fs-hz`, `--speed-hz`,
    /// `--load-n`, `--signal`): a folder of recordings from one machine.
    pub defaults: RowDefaults,
}

/// What a row without its own cell runs with ([`BatchOptions::defaults`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RowDefaults {
    /// Sampling rate, Hz.
    pub fs_hz: Option<f64>,
    /// Shaft speed, Hz (nominal where the file records none, as a manifest's).
    pub speed_hz: Option<f64>,
    /// Radial load, N.
    pub load_n: Option<f64>,
    /// The signal (WAV channel, CSV / NPY column, MAT variable).
    pub signal: Option<String>,
}

impl RowDefaults {
    /// `row` with these where it gives none.
    fn fill(&self, row: &mut ManifestRow) {
        row.fs_hz = row.fs_hz.or(self.fs_hz);
        if row.shaft_hz().is_none() {
            row.speed_hz = self.speed_hz;
        }
        row.radial_load_n = row.radial_load_n.or(self.load_n);
        if row.signal_variable.is_none() {
            row.signal_variable.clone_from(&self.signal);
        }
    }
}

impl BatchOptions {
    /// The shipped tables in `tables`, no `--table`, block `block`, every core, no bar.
    pub fn new(tables: impl Into<PathBuf>, block: usize) -> Self {
        BatchOptions {
            tables: tables.into(),
            table: None,
            block,
            threads: None,
            progress: false,
            defaults: RowDefaults::default(),
        }
    }
}

/// Why a table value could not be resolved ([`BatchError::Table`]'s source).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TableRefError {
    /// A path that is no file.
    #[error("no table file {}", path.display())]
    NoFile {
        /// The path, resolved.
        path: PathBuf,
    },
    /// A name with no `<name>.tbl` in the tables folder.
    #[error("no table named {name:?} in {} (there: {})", dir.display(), if known.is_empty() { "none".to_string() } else { known.join(", ") })]
    NoName {
        /// The name.
        name: String,
        /// The tables folder.
        dir: PathBuf,
        /// The names that are there.
        known: Vec<String>,
    },
    /// No `table` cell, no `--table`, and the bearing matches no shipped table.
    #[error(
        "the row has no table: give a table column or --table (bearing {bearing:?}, data set \
         {dataset:?}, match none of the shared recordings' tables HIT-SM, 6205, 6203, NU1007, MFPT)"
    )]
    NoMatch {
        /// The row's bearing.
        bearing: String,
        /// The row's data set.
        dataset: String,
    },
    /// The file is there but is not a readable, valid table.
    #[error(transparent)]
    Invalid(RunError),
}

/// Errors that stop a batch (a failing row is recorded in its result instead).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    /// The manifest could not be read.
    #[error("manifest")]
    Manifest(#[from] ManifestError),
    /// A row's table cannot be resolved or read.
    #[error("manifest line {line}, column {column}: table {value:?}")]
    Table {
        /// 1-based line of the row.
        line: usize,
        /// The column (`table`, or `bearing` where the bearing match found none) or the
        /// option (`--table`) the value came from.
        column: &'static str,
        /// The value as written.
        value: String,
        /// Why.
        #[source]
        source: Box<TableRefError>,
    },
    /// The results file could not be written.
    #[error("cannot write {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The thread pool could not be started.
    #[error("cannot start {} batch threads", threads.map_or("the".to_string(), |n| n.to_string()))]
    Threads {
        /// The count asked for (`None`: one per core).
        threads: Option<usize>,
        /// Why.
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
    /// The results file's extension is neither `.csv` nor `.json`.
    #[error("{}: results file must end in .csv or .json", path.display())]
    OutFormat {
        /// The file.
        path: PathBuf,
    },
}

/// Whether a table value is a path (it names a `.tbl` file or a folder) rather than a name.
fn is_path(value: &str) -> bool {
    value.contains(['/', '\\']) || value.to_ascii_lowercase().ends_with(".tbl")
}

/// The `.tbl` names (without the extension) in `dir`, sorted.
fn table_names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            (p.extension()? == "tbl").then(|| p.file_stem()?.to_str().map(str::to_string))?
        })
        .collect();
    v.sort();
    v
}

/// The file a table value names: a path (relative ones under `base`) or a name in `tables`.
pub fn resolve_table(value: &str, base: &Path, tables: &Path) -> Result<PathBuf, TableRefError> {
    if is_path(value) {
        let path = base.join(value);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(TableRefError::NoFile { path })
        };
    }
    let path = tables.join(format!("{value}.tbl"));
    if path.is_file() {
        Ok(path)
    } else {
        Err(TableRefError::NoName {
            name: value.to_string(),
            dir: tables.to_path_buf(),
            known: table_names(tables),
        })
    }
}

/// A row's table: how it is named in the results, and the file.
#[derive(Debug, Clone)]
struct RowTable {
    label: String,
    path: PathBuf,
}

/// Every row's table, and each file's bytes, read once.
struct Tables {
    rows: Vec<RowTable>,
    bytes: HashMap<PathBuf, Vec<u8>>,
}

/// Resolve every row's table, and read each file once.
fn resolve_tables(manifest: &Manifest, opts: &BatchOptions) -> Result<Tables, BatchError> {
    let mut out = Vec::with_capacity(manifest.rows.len());
    let mut bytes: HashMap<PathBuf, Vec<u8>> = HashMap::new();
    for row in &manifest.rows {
        let err = |column, value: &str, source| BatchError::Table {
            line: row.line,
            column,
            value: value.to_string(),
            source: Box::new(source),
        };
        let (column, value, resolved) = if let Some(v) = &row.table {
            (
                "table",
                v.clone(),
                resolve_table(v, &manifest.root, &opts.tables),
            )
        } else if let Some(v) = &opts.table {
            (
                "--table",
                v.clone(),
                resolve_table(v, Path::new(""), &opts.tables),
            )
        } else {
            match table_for_bearing(&row.bearing, &row.dataset) {
                Some(file) => {
                    let path = opts.tables.join(file);
                    let r = if path.is_file() {
                        Ok(path)
                    } else {
                        Err(TableRefError::NoFile { path })
                    };
                    ("bearing", file.to_string(), r)
                }
                None => {
                    let source = TableRefError::NoMatch {
                        bearing: row.bearing.clone(),
                        dataset: row.dataset.clone(),
                    };
                    return Err(err("bearing", &row.bearing, source));
                }
            }
        };
        let path = resolved.map_err(|e| err(column, &value, e))?;
        if !bytes.contains_key(&path) {
            let b =
                read_table(&path).map_err(|e| err(column, &value, TableRefError::Invalid(e)))?;
            bytes.insert(path.clone(), b);
        }
        out.push(RowTable { label: value, path });
    }
    Ok(Tables { rows: out, bytes })
}

/// A row's decided fault kind, or `error` where the row could not run. Serialised as its
/// [`as_str`](Self::as_str).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// The run's finding: `outer`, `inner`, `none` or `undecided`.
    Decided(FaultFinding),
    /// The row could not run: `error`.
    Error,
}

impl RowKind {
    /// The finding's name, or `error`.
    pub fn as_str(&self) -> &'static str {
        match self {
            RowKind::Decided(k) => k.as_str(),
            RowKind::Error => "error",
        }
    }
}

/// A row's status: the run's [`RunStatus`], or `error` where the row could not run.
/// Serialised as its [`as_str`](Self::as_str).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RowStatus {
    /// The run's status (see [`RunStatus`] for every value).
    Run(RunStatus),
    /// The row could not run: `error`.
    Error,
}

impl RowStatus {
    /// The run status's name, or `error`.
    pub fn as_str(&self) -> &'static str {
        match self {
            RowStatus::Run(s) => s.as_str(),
            RowStatus::Error => "error",
        }
    }
}

crate::report::as_str_text!(RowKind, RowStatus);

/// One row's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchRow {
    /// File, as in the manifest.
    pub file: String,
    /// Data set.
    pub dataset: String,
    /// The table, as named: the `table` cell or `--table` as written, or the file name the
    /// bearing match chose.
    pub table: Option<String>,
    /// True fault kind (`outer`, `inner`, `none`, or the manifest's text), where given.
    pub true_kind: Option<FaultKind>,
    /// Decided kind (`outer`, `inner`, `none`, `undecided`, or `error`).
    pub decided_kind: RowKind,
    /// Whether the decided kind matches the true one, where that is given.
    pub kind_correct: Option<bool>,
    /// Run status ([`RunStatus`]'s values, or `error`).
    pub status: RowStatus,
    /// Estimated size, mm.
    pub size_mm: Option<f64>,
    /// Size bound, mm.
    pub size_low_mm: Option<f64>,
    /// Size bound, mm.
    pub size_high_mm: Option<f64>,
    /// True size, mm, where known.
    pub true_size_mm: Option<f64>,
    /// (size − true) / true, %, where the true size is known and the status is `ok`.
    pub size_error_pct: Option<f64>,
    /// The naive reading of the same median interval as an arc length, `v·T`, mm (`v`: the
    /// table geometry's raceway surface speed at the row's shaft speed); wherever an
    /// interval is measured.
    pub naive_size_mm: Option<f64>,
    /// (naive − true) / true, %, where the true size is known.
    pub naive_error_pct: Option<f64>,
    /// Why no size is given (one sentence from the status, see [`explain`]), or why the row
    /// failed to run; `None` where the status is `ok`.
    pub why: Option<String>,
    /// Median interval, s.
    pub interval_s: Option<f64>,
    /// Median interval in samples.
    pub interval_samples: Option<f64>,
    /// The demodulation band the estimator timed in, `[low, high]`, Hz.
    pub band_hz: Option<[f64; 2]>,
    /// Pulses captured.
    pub pulses: Option<u32>,
    /// Captures without a second impulse.
    pub unpaired_pulses: Option<u32>,
    /// The band's lower edge's cycles over the unloading for the size given (the entry is
    /// timed from 1.3 on; `RunReport::band_cycles`).
    pub band_cycles: Option<f64>,
    /// Signal samples per captured value (1: the full rate; more: a long capture).
    pub capture_cell_samples: Option<u32>,
    /// SNR at BPFO, dB.
    pub snr_bpfo_db: Option<f64>,
    /// SNR at BPFI, dB.
    pub snr_bpfi_db: Option<f64>,
    /// Load used, N.
    pub load_n: Option<f64>,
    /// Where the load came from ([`LoadSource`]).
    pub load_source: Option<LoadSource>,
    /// Unknown load: size at the ends of the table's load axis, mm.
    pub size_at_load_range_mm: Option<[Option<f64>; 2]>,
    /// Sampling rate, Hz: the manifest's, else the file's (unknown where the row failed).
    pub fs_hz: Option<f64>,
    /// Error message (full chain) if the row could not run.
    pub error: Option<String>,
}

/// All rows' results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchResults {
    /// One per manifest row, in order.
    pub rows: Vec<BatchRow>,
}

fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(x) = src {
        let _ = write!(s, ": {x}");
        src = x.source();
    }
    s
}

/// A row that could not run: `error` in its result, with `e` as its error and why.
fn failed(mut out: BatchRow, e: String) -> BatchRow {
    out.why = Some(format!("could not run: {e}"));
    out.error = Some(e);
    out
}

/// Run one manifest row with the table `table` (its bytes `table_bytes`), labelled
/// `table_label` in the result.
pub fn run_row(
    manifest: &Manifest,
    row: &ManifestRow,
    table_label: &str,
    table: &Path,
    table_bytes: Vec<u8>,
    block: usize,
) -> BatchRow {
    run_row_counted(manifest, row, table_label, table, table_bytes, block).0
}

/// As [`run_row`], with the samples the row's run fed the estimator (0 where it could not
/// run).
fn run_row_counted(
    manifest: &Manifest,
    row: &ManifestRow,
    table_label: &str,
    table: &Path,
    table_bytes: Vec<u8>,
    block: usize,
) -> (BatchRow, u64) {
    let out = BatchRow {
        file: row.path.display().to_string(),
        dataset: row.dataset.clone(),
        table: Some(table_label.to_string()),
        true_kind: row.fault.clone(),
        decided_kind: RowKind::Error,
        kind_correct: None,
        status: RowStatus::Error,
        size_mm: None,
        size_low_mm: None,
        size_high_mm: None,
        true_size_mm: row.size_mm,
        size_error_pct: None,
        naive_size_mm: None,
        naive_error_pct: None,
        why: None,
        interval_s: None,
        interval_samples: None,
        band_hz: None,
        pulses: None,
        unpaired_pulses: None,
        band_cycles: None,
        capture_cell_samples: None,
        snr_bpfo_db: None,
        snr_bpfi_db: None,
        load_n: None,
        load_source: None,
        size_at_load_range_mm: None,
        fs_hz: row.fs_hz,
        error: None,
    };
    let file = manifest.file(row);
    if let Some(want) = &row.sha256 {
        match crate::sha256::file_hex(&file) {
            Ok(got) if got == *want => {}
            Ok(got) => {
                let e = format!(
                    "{}: sha256 {got}, the manifest's sha256 is {want}: not the file it describes",
                    file.display()
                );
                return (failed(out, e), 0);
            }
            Err(e) => {
                return (
                    failed(out, format!("cannot read {}: {e}", file.display())),
                    0,
                )
            }
        }
    }
    let opts = RunOptions {
        signal: row.signal_variable.clone(),
        fs_hz: row.fs_hz,
        speed_hz: row.shaft_hz(),
        load_n: row.radial_load_n,
        // The manifest's rpm is nominal where the file records none (HIT-SM: from the file
        // name): refined from the signal there.
        refine_speed: RefineSpeed::UnlessInFile,
        fault: FaultSelect::Auto,
        block,
        ..RunOptions::new(table.to_path_buf(), file)
    };
    let failed_row = match run_with_table(&opts, table_bytes) {
        Ok(o) => return (finished(out, row, &o.report), o.report.samples),
        // The command line's advice (pass --fs-hz, --speed-hz) is a column here.
        Err(RunError::MissingSampleRate { path }) => failed(
            out,
            format!(
                "{}: the sampling rate is unknown (the file does not state it): give it in the \
                 fs_hz column",
                path.display()
            ),
        ),
        Err(RunError::SampleRateConflict {
            path,
            file_hz,
            where_,
            ..
        }) => failed(
            out,
            format!(
                "{}: the fs_hz column says {} Hz, but the file's {where_} says {file_hz} Hz: \
                 leave the cell empty to use the file's",
                path.display(),
                row.fs_hz.unwrap_or_default()
            ),
        ),
        Err(RunError::UnknownSpeed { path }) => failed(
            out,
            format!(
                "{}: the shaft speed is unknown (the file does not state it): give it in the \
                 shaft_rpm or speed_hz column",
                path.display()
            ),
        ),
        Err(e) => failed(out, error_chain(&e)),
    };
    (failed_row, 0)
}

/// A row's result from its run's report.
fn finished(mut out: BatchRow, row: &ManifestRow, r: &crate::report::RunReport) -> BatchRow {
    out.decided_kind = RowKind::Decided(r.fault_kind);
    out.kind_correct = row.fault.as_ref().map(|f| match f {
        FaultKind::Outer => r.fault_kind == FaultFinding::Kind(Kind::Outer),
        FaultKind::Inner => r.fault_kind == FaultFinding::Kind(Kind::Inner),
        FaultKind::None => r.fault_kind == FaultFinding::NoFault,
        FaultKind::Other(_) => false,
    });
    let ok = r.status == RunStatus::Estimator(Status::Ok);
    out.size_error_pct = match (ok, r.size_mm, row.size_mm) {
        (true, Some(s), Some(t)) if t > 0.0 => Some(100.0 * (s - t) / t),
        _ => None,
    };
    let pct = |v: Option<f64>| match (v, row.size_mm) {
        (Some(s), Some(t)) if t > 0.0 => Some(100.0 * (s - t) / t),
        _ => None,
    };
    out.naive_size_mm = r.naive_size_mm;
    out.naive_error_pct = pct(r.naive_size_mm);
    out.why = explain(r);
    out.status = RowStatus::Run(r.status);
    out.size_mm = r.size_mm;
    out.size_low_mm = r.size_low_mm;
    out.size_high_mm = r.size_high_mm;
    out.interval_s = r.interval_s;
    out.interval_samples = r.interval_samples;
    out.band_hz = r.band_hz;
    out.pulses = Some(r.pulses);
    out.unpaired_pulses = Some(r.unpaired_pulses);
    out.band_cycles = r.band_cycles;
    out.capture_cell_samples = Some(r.capture_cell_samples);
    out.snr_bpfo_db = r.snr_bpfo_db;
    out.snr_bpfi_db = r.snr_bpfi_db;
    out.load_n = Some(r.load_n);
    out.load_source = Some(r.load_source);
    out.size_at_load_range_mm = r.size_at_load_range_mm;
    out.fs_hz = Some(out.fs_hz.unwrap_or(r.fs_hz));
    out
}

/// A finished batch: the results and what it took.
#[derive(Debug, Clone)]
pub struct BatchRun {
    /// The results, one row per manifest row, in manifest order.
    pub results: BatchResults,
    /// Samples fed to the estimator over all rows.
    pub samples: u64,
    /// Threads the rows ran on.
    pub threads: usize,
}

/// Run every row of the manifest at `manifest_path` on [`BatchOptions::threads`] threads,
/// calling `line` with one line per file, in manifest order.
///
/// Every row's table is resolved and read first: one that cannot be stops the batch before
/// any row runs ([`BatchError::Table`]).
pub fn run_manifest(
    manifest_path: &Path,
    opts: &BatchOptions,
    mut line: impl FnMut(&str),
) -> Result<BatchRun, BatchError> {
    let mut manifest = Manifest::read(manifest_path)?;
    for row in &mut manifest.rows {
        opts.defaults.fill(row);
    }
    let Tables {
        rows: tables,
        bytes,
    } = resolve_tables(&manifest, opts)?;
    let count = manifest.rows.len().min(tables.len());
    let mut rows = Vec::with_capacity(count);
    let mut samples = 0;
    line(&BatchRow::header());
    let bar = parallel::progress_bar(opts.progress, count);
    let job = |i: usize| {
        let (row, t) = (manifest.rows.get(i)?, tables.get(i)?);
        let b = bytes.get(&t.path).cloned().unwrap_or_default();
        Some(run_row_counted(
            &manifest, row, &t.label, &t.path, b, opts.block,
        ))
    };
    let threads = parallel::ordered(count, opts.threads, job, |_, r| {
        if let Some((r, n)) = r {
            match &bar {
                Some(b) => {
                    b.suspend(|| line(&r.to_string()));
                    b.inc(1);
                }
                None => line(&r.to_string()),
            }
            samples += n;
            rows.push(r);
        }
    })
    .map_err(|source| BatchError::Threads {
        threads: opts.threads,
        source,
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(BatchRun {
        results: BatchResults { rows },
        samples,
        threads,
    })
}

impl BatchResults {
    /// Rows that could not run (status `error`).
    pub fn failed(&self) -> usize {
        self.rows.iter().filter(|r| r.error.is_some()).count()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::float_cmp, clippy::indexing_slicing)]
mod tests {
    use std::path::Path;

    use super::{resolve_table, table_for_bearing, TableRefError};

    #[test]
    fn table_values_resolve_as_paths_or_names() {
        let tables = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables");
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        // A name, in the tables folder.
        assert_eq!(
            resolve_table("NU1007", Path::new("/nowhere"), &tables).unwrap(),
            tables.join("NU1007.tbl")
        );
        // A path, relative to the base, or absolute.
        assert_eq!(
            resolve_table("../tables/MFPT.tbl", here, Path::new("/nowhere")).unwrap(),
            here.join("../tables/MFPT.tbl")
        );
        let abs = tables.join("6205.tbl");
        assert_eq!(
            resolve_table(abs.to_str().unwrap(), here, &tables).unwrap(),
            abs
        );
        // Neither: typed, naming what was looked for.
        let e = resolve_table("NU9999", here, &tables).unwrap_err();
        assert!(matches!(e, TableRefError::NoName { .. }));
        let text = e.to_string();
        assert!(
            text.contains("\"NU9999\"") && text.contains("NU1007"),
            "{text}"
        );
        let e = resolve_table("x/none.tbl", here, &tables).unwrap_err();
        assert!(matches!(e, TableRefError::NoFile { .. }), "{e}");
    }

    #[test]
    fn maps_the_manifest_bearings() {
        assert_eq!(
            table_for_bearing("SKF 6205-2RS JEM", "CWRU"),
            Some("6205.tbl")
        );
        assert_eq!(
            table_for_bearing("NICE (8 rollers)", "MFPT"),
            Some("MFPT.tbl")
        );
        assert_eq!(
            table_for_bearing("SKF 6203-2RS JEM", "CWRU"),
            Some("6203.tbl")
        );
        assert_eq!(table_for_bearing("mystery", "X"), None);
    }

    #[test]
    fn hit_sm_rows_get_their_own_table() {
        // The bearing text names a 6205, but the rig is not CWRU's: the data set decides.
        assert_eq!(
            table_for_bearing("6205 (HIT-SM SpectraQuest MFS rig)", "HIT-SM"),
            Some("HIT-SM.tbl")
        );
        assert_eq!(table_for_bearing("6205", "hit-sm"), Some("HIT-SM.tbl"));
        assert_eq!(table_for_bearing("SKF 6205", "CWRU"), Some("6205.tbl"));
    }
}
