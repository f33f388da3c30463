//! Run every recording of a manifest ([`crate::manifest`]) through the estimator.
//!
//! The table is chosen from the row's bearing by [`table_for_bearing`]; each row runs with
//! its own sampling rate, signal, shaft speed and (where given) radial load, fault `auto`.

use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

use estimator_core::estimator::FaultSelect;
use serde::Serialize;

use crate::manifest::{FaultKind, Manifest, ManifestError, ManifestRow};
use crate::run::{run, RunOptions};

/// The table file name (in the tables folder) for a manifest row's bearing and data set.
pub fn table_for_bearing(bearing: &str, dataset: &str) -> Option<&'static str> {
    let b = bearing.to_ascii_uppercase();
    let d = dataset.to_ascii_uppercase();
    if b.contains("6205") {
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

/// One row's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchRow {
    /// File, as in the manifest.
    pub file: String,
    /// Data set.
    pub dataset: String,
    /// Table file used.
    pub table: Option<String>,
    /// True fault kind (`outer`, `inner`, `none`).
    pub true_kind: String,
    /// Decided kind (`outer`, `inner`, `none`, `undecided`, or `error`).
    pub decided_kind: String,
    /// Whether the decided kind matches.
    pub kind_correct: bool,
    /// Run status (or `error`).
    pub status: String,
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
    /// Where the load came from.
    pub load_source: Option<String>,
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
        true_kind: row.fault.to_string(),
        decided_kind: "error".into(),
        kind_correct: false,
        status: "error".into(),
        size_mm: None,
        size_low_mm: None,
        size_high_mm: None,
        true_size_mm: row.size_mm,
        size_error_pct: None,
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
        out.error = Some(format!("no table for bearing {:?}", row.bearing));
        return out;
    };
    let opts = RunOptions {
        signal: Some(row.signal_variable.clone()),
        fs_hz: Some(row.fs_hz),
        speed_hz: Some(row.shaft_hz()),
        load_n: row.radial_load_n,
        fault: FaultSelect::Auto,
        block,
        ..RunOptions::new(tables.join(table), manifest.file(row))
    };
    match run(&opts) {
        Ok(o) => {
            let r = o.report;
            out.decided_kind = r.fault_kind.clone();
            out.kind_correct = match row.fault {
                FaultKind::Outer => r.fault_kind == "outer",
                FaultKind::Inner => r.fault_kind == "inner",
                FaultKind::None => r.fault_kind == "none",
                FaultKind::Other(_) => false,
            };
            out.size_error_pct = match (r.status.as_str(), r.size_mm, row.size_mm) {
                ("ok", Some(s), Some(t)) if t > 0.0 => Some(100.0 * (s - t) / t),
                _ => None,
            };
            out.status = r.status;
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
        Err(e) => out.error = Some(error_chain(&e)),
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

fn num(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "-".into())
}

impl BatchRow {
    /// Column header matching the `Display` lines.
    pub fn header() -> String {
        format!(
            "{:<42} {:<6} {:<9} {:<8} {:<22} {:>9} {:>9} {:>8} {:>8} {:>8}",
            "file",
            "true",
            "decided",
            "kind_ok",
            "status",
            "size_mm",
            "true_mm",
            "err_%",
            "T_smp",
            "load_N"
        )
    }
}

impl fmt::Display for BatchRow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:<42} {:<6} {:<9} {:<8} {:<22} {:>9} {:>9} {:>8} {:>8} {:>8}",
            self.file,
            self.true_kind,
            self.decided_kind,
            if self.kind_correct { "yes" } else { "NO" },
            self.status,
            num(self.size_mm, 3),
            num(self.true_size_mm, 4),
            num(self.size_error_pct, 1),
            num(self.interval_samples, 1),
            match (self.load_n, self.load_source.as_deref()) {
                (Some(q), Some("given" | "file")) => format!("{q:.0}"),
                (Some(q), _) => format!("{q:.0}?"),
                (None, _) => "-".into(),
            },
        )?;
        if let Some(e) = &self.error {
            write!(f, "  error: {e}")?;
        }
        Ok(())
    }
}

impl BatchResults {
    /// Fault-kind accuracy and size errors.
    pub fn summary(&self) -> String {
        let n = self.rows.len();
        let right = self.rows.iter().filter(|r| r.kind_correct).count();
        let errors = self.rows.iter().filter(|r| r.error.is_some()).count();
        let mut s = format!(
            "summary: fault kind right for {right}/{n} files ({:.0} %)",
            if n > 0 {
                100.0 * right as f64 / n as f64
            } else {
                0.0
            }
        );
        let wrong: Vec<&str> = self
            .rows
            .iter()
            .filter(|r| !r.kind_correct)
            .map(|r| r.file.as_str())
            .collect();
        if !wrong.is_empty() {
            let _ = write!(s, "; wrong: {}", wrong.join(", "));
        }
        let errs: Vec<f64> = self.rows.iter().filter_map(|r| r.size_error_pct).collect();
        let assumed = self
            .rows
            .iter()
            .filter(|r| r.size_error_pct.is_some())
            .filter(|r| !matches!(r.load_source.as_deref(), Some("given" | "file")))
            .count();
        if errs.is_empty() {
            s.push_str("; no file with a known size has status ok (no size error to report)");
        } else {
            let mean_abs = errs.iter().map(|e| e.abs()).sum::<f64>() / errs.len() as f64;
            let max_abs = errs.iter().map(|e| e.abs()).fold(0.0, f64::max);
            let _ = write!(
                s,
                "; size error over {} files with known size and status ok: mean |err| {mean_abs:.1} %, max |err| {max_abs:.1} %",
                errs.len()
            );
            if assumed > 0 {
                let _ = write!(
                    s,
                    " ({assumed} of them at the table's rig load: radial load unknown)"
                );
            }
        }
        let mut by_status: Vec<(String, usize)> = Vec::new();
        for r in &self.rows {
            match by_status.iter_mut().find(|(k, _)| *k == r.status) {
                Some((_, c)) => *c += 1,
                None => by_status.push((r.status.clone(), 1)),
            }
        }
        let st: Vec<String> = by_status.iter().map(|(k, c)| format!("{k} {c}")).collect();
        let _ = write!(s, "; statuses: {}", st.join(", "));
        if errors > 0 {
            let _ = write!(s, "; {errors} files failed to run");
        }
        s
    }

    /// Write as CSV or JSON, by the extension of `path`.
    pub fn write(&self, path: &Path) -> Result<(), BatchError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let text = match ext.as_deref() {
            Some("json") => serde_json::to_string_pretty(self).unwrap_or_default() + "\n",
            Some("csv") => self.to_csv(),
            _ => {
                return Err(BatchError::OutFormat {
                    path: path.to_path_buf(),
                })
            }
        };
        std::fs::write(path, text).map_err(|source| BatchError::Write {
            path: path.to_path_buf(),
            source,
        })
    }

    /// CSV text, header plus one line per row.
    pub fn to_csv(&self) -> String {
        fn q(s: &str) -> String {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.to_string()
            }
        }
        let o = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
        let mut s = String::from(
            "file,dataset,table,true_kind,decided_kind,kind_correct,status,size_mm,size_low_mm,size_high_mm,true_size_mm,size_error_pct,interval_s,interval_samples,snr_bpfo_db,snr_bpfi_db,load_n,load_source,size_at_min_load_mm,size_at_max_load_mm,fs_hz,error\n",
        );
        for r in &self.rows {
            let [lo, hi] = r.size_at_load_range_mm.unwrap_or([None, None]);
            let fields = [
                q(&r.file),
                q(&r.dataset),
                q(r.table.as_deref().unwrap_or("")),
                q(&r.true_kind),
                q(&r.decided_kind),
                r.kind_correct.to_string(),
                q(&r.status),
                o(r.size_mm),
                o(r.size_low_mm),
                o(r.size_high_mm),
                o(r.true_size_mm),
                o(r.size_error_pct),
                o(r.interval_s),
                o(r.interval_samples),
                o(r.snr_bpfo_db),
                o(r.snr_bpfi_db),
                o(r.load_n),
                q(r.load_source.as_deref().unwrap_or("")),
                o(lo),
                o(hi),
                format!("{}", r.fs_hz),
                q(r.error.as_deref().unwrap_or("")),
            ];
            s.push_str(&fields.join(","));
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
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
}
