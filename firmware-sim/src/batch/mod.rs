//! Run every recording of a manifest ([`crate::manifest`]) through the estimator.
//!
//! The table is chosen from the row's bearing by [`table_for_bearing`]; each row runs with
//! its own sampling rate, signal, shaft speed and (where given) radial load, fault `auto`.
//!
//! Here: running the rows. The results' size accuracy against the documented sizes
//! ([`SizeAccuracy`], [`BatchResults::summary`]) is in `accuracy`; their text, CSV and JSON
//! forms ([`BatchResults::write`]) in `output`.

mod accuracy;
mod output;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use estimator_core::estimator::{FaultSelect, Status};
use estimator_core::table::FaultKind as Kind;
use serde::Serialize;

use crate::explain::explain;
use crate::manifest::{FaultKind, Manifest, ManifestError, ManifestRow};
use crate::report::{FaultFinding, LoadSource, RunStatus};
use crate::run::{run, RefineSpeed, RunOptions};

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

/// Errors that stop a batch (a failing row is recorded in its result instead).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    /// The manifest could not be read.
    #[error("manifest")]
    Manifest(#[from] ManifestError),
    /// The results file could not be written.
    #[error("cannot write {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The results file's extension is neither `.csv` nor `.json`.
    #[error("{}: results file must end in .csv or .json", path.display())]
    OutFormat {
        /// The file.
        path: PathBuf,
    },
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
    /// Table file used.
    pub table: Option<String>,
    /// True fault kind (`outer`, `inner`, `none`, or the manifest's text).
    pub true_kind: FaultKind,
    /// Decided kind (`outer`, `inner`, `none`, `undecided`, or `error`).
    pub decided_kind: RowKind,
    /// Whether the decided kind matches.
    pub kind_correct: bool,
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
    /// Sampling rate, Hz.
    pub fs_hz: f64,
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

/// Run one manifest row.
pub fn run_row(manifest: &Manifest, row: &ManifestRow, tables: &Path, block: usize) -> BatchRow {
    let table = table_for_bearing(&row.bearing, &row.dataset);
    let mut out = BatchRow {
        file: row.path.display().to_string(),
        dataset: row.dataset.clone(),
        table: table.map(str::to_string),
        true_kind: row.fault.clone(),
        decided_kind: RowKind::Error,
        kind_correct: false,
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
        snr_bpfo_db: None,
        snr_bpfi_db: None,
        load_n: None,
        load_source: None,
        size_at_load_range_mm: None,
        fs_hz: row.fs_hz,
        error: None,
    };
    let Some(table) = table else {
        let e = format!("no table for bearing {:?}", row.bearing);
        out.why = Some(format!("could not run: {e}"));
        out.error = Some(e);
        return out;
    };
    let table_path = tables.join(table);
    if !table_path.is_file() {
        let e = format!(
            "table {} is missing (no table for data set {} yet)",
            table_path.display(),
            row.dataset
        );
        out.why = Some(format!("could not run: {e}"));
        out.error = Some(e);
        return out;
    }
    let opts = RunOptions {
        signal: Some(row.signal_variable.clone()),
        fs_hz: Some(row.fs_hz),
        speed_hz: Some(row.shaft_hz()),
        load_n: row.radial_load_n,
        // The manifest's rpm is nominal where the file records none (HIT-SM: from the file
        // name): refined from the signal there.
        refine_speed: RefineSpeed::UnlessInFile,
        fault: FaultSelect::Auto,
        block,
        ..RunOptions::new(table_path, manifest.file(row))
    };
    match run(&opts) {
        Ok(o) => {
            let r = o.report;
            out.decided_kind = RowKind::Decided(r.fault_kind);
            out.kind_correct = match row.fault {
                FaultKind::Outer => r.fault_kind == FaultFinding::Kind(Kind::Outer),
                FaultKind::Inner => r.fault_kind == FaultFinding::Kind(Kind::Inner),
                FaultKind::None => r.fault_kind == FaultFinding::NoFault,
                FaultKind::Other(_) => false,
            };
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
            out.why = explain(&r);
            out.status = RowStatus::Run(r.status);
            out.size_mm = r.size_mm;
            out.size_low_mm = r.size_low_mm;
            out.size_high_mm = r.size_high_mm;
            out.interval_s = r.interval_s;
            out.interval_samples = r.interval_samples;
            out.snr_bpfo_db = r.snr_bpfo_db;
            out.snr_bpfi_db = r.snr_bpfi_db;
            out.load_n = Some(r.load_n);
            out.load_source = Some(r.load_source);
            out.size_at_load_range_mm = r.size_at_load_range_mm;
        }
        Err(e) => {
            let e = error_chain(&e);
            out.why = Some(format!("could not run: {e}"));
            out.error = Some(e);
        }
    }
    out
}

/// Run every row of the manifest at `manifest_path`, calling `line` with one line per file.
pub fn run_manifest(
    manifest_path: &Path,
    tables: &Path,
    block: usize,
    mut line: impl FnMut(&str),
) -> Result<BatchResults, BatchError> {
    let manifest = Manifest::read(manifest_path)?;
    let mut rows = Vec::with_capacity(manifest.rows.len());
    line(&BatchRow::header());
    for row in &manifest.rows {
        let r = run_row(&manifest, row, tables, block);
        line(&r.to_string());
        rows.push(r);
    }
    Ok(BatchResults { rows })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::float_cmp, clippy::indexing_slicing)]
mod tests {
    use super::table_for_bearing;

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
