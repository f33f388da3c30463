//! Run every recording of a manifest ([`crate::manifest`]) through the estimator.
//!
//! The table is chosen from the row's bearing by [`table_for_bearing`]; each row runs with
//! its own sampling rate, signal, shaft speed and (where given) radial load, fault `auto`.

use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

use estimator_core::estimator::FaultSelect;
use serde::Serialize;

use crate::explain::explain;
use crate::manifest::{FaultKind, Manifest, ManifestError, ManifestRow};
use crate::run::{run, RefineSpeed, RunOptions};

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
    /// Where the load came from.
    pub load_source: Option<String>,
    /// Unknown load: size at the ends of the table's load axis, mm.
    pub size_at_load_range_mm: Option<[Option<f64>; 2]>,
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// Error message (full chain) if the row could not run.
    pub error: Option<String>,
}

/// A size within this many percent of the documented size counts as right.
pub const WITHIN_PCT: f64 = 15.0;

/// An `ok` size more than this many percent off the documented size is *confident wrong*:
/// the product must never give one.
pub const CONFIDENT_WRONG_PCT: f64 = 30.0;

/// Size accuracy of one data set against its documented sizes: the estimator over its `ok`
/// rows, and the naive reading `v·T` over the same rows' intervals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SizeAccuracy {
    /// Data set, or `all`.
    pub dataset: String,
    /// Rows.
    pub files: usize,
    /// Rows with a documented size.
    pub documented: usize,
    /// Of those, rows with status `ok` (a size is given).
    pub ok: usize,
    /// Of those, sizes within ±[`WITHIN_PCT`] of the documented size.
    pub within: usize,
    /// Median |size error| of the `ok` rows, %.
    pub median_abs_error_pct: Option<f64>,
    /// Largest |size error| of the `ok` rows, %.
    pub worst_abs_error_pct: Option<f64>,
    /// The naive reading of the same rows within ±[`WITHIN_PCT`].
    pub naive_within: usize,
    /// Median |naive error| over the same rows, %.
    pub naive_median_abs_error_pct: Option<f64>,
    /// Largest |naive error| over the same rows, %.
    pub naive_worst_abs_error_pct: Option<f64>,
    /// `ok` rows more than [`CONFIDENT_WRONG_PCT`] off.
    pub confident_wrong: usize,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => v.get(n / 2).copied(),
        _ => Some((v.get(n / 2 - 1)? + v.get(n / 2)?) / 2.0),
    }
}

impl SizeAccuracy {
    fn of<'a>(dataset: &str, rows: impl Iterator<Item = &'a BatchRow>) -> Self {
        let mut files = 0;
        let mut documented = 0;
        let mut est = Vec::new();
        let mut naive = Vec::new();
        for r in rows {
            files += 1;
            if r.true_size_mm.is_some() {
                documented += 1;
            }
            if let Some(e) = r.size_error_pct {
                est.push(e.abs());
                if let Some(n) = r.naive_error_pct {
                    naive.push(n.abs());
                }
            }
        }
        let within = |v: &[f64]| v.iter().filter(|e| **e <= WITHIN_PCT).count();
        let worst = |v: &[f64]| v.iter().copied().reduce(f64::max);
        SizeAccuracy {
            dataset: dataset.to_string(),
            files,
            documented,
            ok: est.len(),
            within: within(&est),
            median_abs_error_pct: median(est.clone()),
            worst_abs_error_pct: worst(&est),
            naive_within: within(&naive),
            naive_median_abs_error_pct: median(naive.clone()),
            naive_worst_abs_error_pct: worst(&naive),
            confident_wrong: est.iter().filter(|e| **e > CONFIDENT_WRONG_PCT).count(),
        }
    }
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
            let pct = |v: Option<f64>| match (v, row.size_mm) {
                (Some(s), Some(t)) if t > 0.0 => Some(100.0 * (s - t) / t),
                _ => None,
            };
            out.naive_size_mm = r.naive_size_mm;
            out.naive_error_pct = pct(r.naive_size_mm);
            out.why = explain(&r);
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

fn num(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "-".into())
}

impl BatchRow {
    /// Status `ok` with a documented size and more than [`CONFIDENT_WRONG_PCT`] off it.
    pub fn confident_wrong(&self) -> bool {
        self.size_error_pct
            .is_some_and(|e| e.abs() > CONFIDENT_WRONG_PCT)
    }

    /// Column header matching the `Display` lines.
    pub fn header() -> String {
        format!(
            "{:<42} {:<6} {:<9} {:<8} {:<22} {:>9} {:>9} {:>8} {:>9} {:>8} {:>8} {:>8}  why",
            "file",
            "true",
            "decided",
            "kind_ok",
            "status",
            "size_mm",
            "true_mm",
            "err_%",
            "naive_mm",
            "naive_%",
            "T_smp",
            "load_N"
        )
    }
}

impl fmt::Display for BatchRow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:<42} {:<6} {:<9} {:<8} {:<22} {:>9} {:>9} {:>8} {:>9} {:>8} {:>8} {:>8}",
            self.file,
            self.true_kind,
            self.decided_kind,
            if self.kind_correct { "yes" } else { "NO" },
            self.status,
            num(self.size_mm, 3),
            num(self.true_size_mm, 4),
            num(self.size_error_pct, 1),
            num(self.naive_size_mm, 3),
            num(self.naive_error_pct, 1),
            num(self.interval_samples, 1),
            match (self.load_n, self.load_source.as_deref()) {
                (Some(q), Some("given" | "file")) => format!("{q:.0}"),
                (Some(q), _) => format!("{q:.0}?"),
                (None, _) => "-".into(),
            },
        )?;
        match (&self.error, &self.why) {
            (Some(e), _) => write!(f, "  error: {e}")?,
            (None, Some(w)) => write!(f, "  {w}")?,
            (None, None) => {}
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
            .filter(|r| !r.kind_correct && r.error.is_none())
            .map(|r| r.file.as_str())
            .collect();
        if !wrong.is_empty() {
            let _ = write!(s, "; wrong: {}", wrong.join(", "));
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
            let _ = write!(s, "; {errors} files failed to run (no kind decided)");
        }
        s.push('\n');
        s.push_str(&self.accuracy_text());
        s
    }

    /// Size accuracy against the documented sizes, per data set (in order of first
    /// appearance) and, last, over all rows (`dataset` `all`).
    pub fn accuracy(&self) -> Vec<SizeAccuracy> {
        let mut sets: Vec<&str> = Vec::new();
        for r in &self.rows {
            if !sets.contains(&r.dataset.as_str()) {
                sets.push(&r.dataset);
            }
        }
        let mut out: Vec<SizeAccuracy> = sets
            .iter()
            .map(|d| SizeAccuracy::of(d, self.rows.iter().filter(|r| r.dataset == *d)))
            .collect();
        out.push(SizeAccuracy::of("all", self.rows.iter()));
        out
    }

    /// The per-data-set accuracy table of [`BatchResults::summary`], with the confident-wrong
    /// rows listed after it.
    pub fn accuracy_text(&self) -> String {
        let acc = self.accuracy();
        let pct = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{x:.1} %"));
        let mut s = format!(
            "size against the documented size (estimator: rows with status ok; naive: v*T of the same intervals; \
             confident wrong: status ok and more than {CONFIDENT_WRONG_PCT:.0} % off):\n"
        );
        let _ = writeln!(
            s,
            "  {:<8} {:>5} {:>10} {:>4} {:>9} {:>12} {:>11}   {:>11} {:>12} {:>11}   {:>15}",
            "data set",
            "files",
            "documented",
            "ok",
            "ok ±15 %",
            "median |err|",
            "worst |err|",
            "naive ±15 %",
            "naive median",
            "naive worst",
            "confident wrong"
        );
        for a in &acc {
            let _ = writeln!(
                s,
                "  {:<8} {:>5} {:>10} {:>4} {:>9} {:>12} {:>11}   {:>11} {:>12} {:>11}   {:>15}",
                a.dataset,
                a.files,
                a.documented,
                a.ok,
                a.within,
                pct(a.median_abs_error_pct),
                pct(a.worst_abs_error_pct),
                a.naive_within,
                pct(a.naive_median_abs_error_pct),
                pct(a.naive_worst_abs_error_pct),
                a.confident_wrong
            );
        }
        let unknown_load = self
            .rows
            .iter()
            .filter(|r| r.size_error_pct.is_some())
            .filter(|r| !matches!(r.load_source.as_deref(), Some("given" | "file")))
            .count();
        if unknown_load > 0 {
            let _ = writeln!(
                s,
                "  {unknown_load} of the sized rows are at the table's rig load (radial load unknown)"
            );
        }
        let missing: Vec<&str> = {
            let mut m: Vec<&str> = Vec::new();
            for r in &self.rows {
                if let (Some(t), Some(e)) = (r.table.as_deref(), r.error.as_deref()) {
                    if e.contains("is missing") && !m.contains(&t) {
                        m.push(t);
                    }
                }
            }
            m
        };
        if !missing.is_empty() {
            let _ = writeln!(
                s,
                "  not run, table missing: {} (those rows count as documented but not sized)",
                missing.join(", ")
            );
        }
        for r in self.rows.iter().filter(|r| r.confident_wrong()) {
            let _ = writeln!(
                s,
                "  confident wrong: {} {} mm for {} mm ({:+.1} %; naive {})",
                r.file,
                num(r.size_mm, 3),
                num(r.true_size_mm, 3),
                r.size_error_pct.unwrap_or(f64::NAN),
                r.naive_size_mm.map_or_else(
                    || "-".to_string(),
                    |n| format!("{n:.3} mm, {}", pct(r.naive_error_pct.map(|e| e.abs())))
                )
            );
        }
        s.trim_end().to_string()
    }

    /// Write as CSV or JSON, by the extension of `path`.
    pub fn write(&self, path: &Path) -> Result<(), BatchError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let text = match ext.as_deref() {
            Some("json") => {
                let v = serde_json::json!({ "rows": self.rows, "accuracy": self.accuracy() });
                serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
            }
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
            "file,dataset,table,true_kind,decided_kind,kind_correct,status,size_mm,size_low_mm,size_high_mm,true_size_mm,size_error_pct,naive_size_mm,naive_error_pct,why,interval_s,interval_samples,snr_bpfo_db,snr_bpfi_db,load_n,load_source,size_at_min_load_mm,size_at_max_load_mm,fs_hz,error\n",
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
                o(r.naive_size_mm),
                o(r.naive_error_pct),
                q(r.why.as_deref().unwrap_or("")),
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
#[allow(clippy::unwrap_used, clippy::float_cmp, clippy::indexing_slicing)]
mod tests {
    use super::{table_for_bearing, BatchResults, BatchRow};

    fn row(dataset: &str, truth: Option<f64>, size: Option<f64>, naive: Option<f64>) -> BatchRow {
        let pct = |v: Option<f64>| match (v, truth) {
            (Some(s), Some(t)) => Some(100.0 * (s - t) / t),
            _ => None,
        };
        BatchRow {
            file: format!("{dataset}/x.mat"),
            dataset: dataset.into(),
            table: Some("t.tbl".into()),
            true_kind: "outer".into(),
            decided_kind: "outer".into(),
            kind_correct: true,
            status: if size.is_some() { "ok" } else { "unpaired" }.into(),
            size_mm: size,
            size_low_mm: None,
            size_high_mm: None,
            true_size_mm: truth,
            size_error_pct: pct(size),
            naive_size_mm: naive,
            naive_error_pct: pct(naive),
            why: size.is_none().then(|| "because".to_string()),
            interval_s: None,
            interval_samples: None,
            snr_bpfo_db: None,
            snr_bpfi_db: None,
            load_n: Some(100.0),
            load_source: Some("given".into()),
            size_at_load_range_mm: None,
            fs_hz: 1.0,
            error: None,
        }
    }

    #[test]
    fn accuracy_per_data_set() {
        let res = BatchResults {
            rows: vec![
                row("A", Some(1.0), Some(1.10), Some(0.5)), // +10 %, naive -50 %
                row("A", Some(2.0), Some(1.60), Some(1.9)), // -20 %, naive -5 %
                row("A", Some(1.0), Some(0.60), Some(0.4)), // -40 %: confident wrong
                row("A", Some(1.0), None, Some(0.4)),       // not sized: not counted
                row("B", None, Some(1.0), Some(0.5)),       // no documented size
            ],
        };
        let acc = res.accuracy();
        assert_eq!(acc.len(), 3);
        let a = &acc[0];
        assert_eq!(a.dataset, "A");
        assert_eq!((a.files, a.documented, a.ok, a.within), (4, 4, 3, 1));
        assert!((a.median_abs_error_pct.unwrap() - 20.0).abs() < 1e-9);
        assert!((a.worst_abs_error_pct.unwrap() - 40.0).abs() < 1e-9);
        assert_eq!(a.naive_within, 1);
        assert!((a.naive_median_abs_error_pct.unwrap() - 50.0).abs() < 1e-9);
        assert!((a.naive_worst_abs_error_pct.unwrap() - 60.0).abs() < 1e-9);
        assert_eq!(a.confident_wrong, 1);
        let b = &acc[1];
        assert_eq!((b.files, b.documented, b.ok), (1, 0, 0));
        assert_eq!(b.median_abs_error_pct, None);
        assert_eq!(acc[2].dataset, "all");
        assert_eq!(acc[2].files, 5);
        let text = res.summary();
        assert!(
            text.starts_with("summary: fault kind right for 5/5 files"),
            "{text}"
        );
        assert!(
            text.contains("confident wrong: A/x.mat 0.600 mm for 1.000 mm (-40.0 %"),
            "{text}"
        );
        let csv = res.to_csv();
        assert_eq!(csv.lines().count(), 6);
        assert!(csv.lines().nth(4).unwrap().contains(",because,"), "{csv}");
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
