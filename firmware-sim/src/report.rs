//! The result of one run: a serialisable [`RunReport`] and its human-readable form.

use std::fmt::{self, Write as _};

use serde::Serialize;

/// The calibration table used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableInfo {
    /// The table file.
    pub file: String,
    /// Bearing name stored in the table.
    pub name: String,
    /// Byte-layout version.
    pub format_version: u16,
    /// Model version that produced the values.
    pub model_version: u32,
    /// CRC-32 of the table, lowercase hex (8 digits).
    pub crc32: String,
}

/// Everything a run found. Serialised as one JSON object by `firmware-sim run --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    /// The recording file.
    pub recording: String,
    /// The signal read from it.
    pub signal: String,
    /// The table.
    pub table: TableInfo,
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// Shaft speed, Hz.
    pub shaft_hz: f64,
    /// `given` or `file`.
    pub speed_source: String,
    /// Radial load the estimator ran with, N.
    pub load_n: f64,
    /// `given`, `file` or `unknown: rig load from table`.
    pub load_source: String,
    /// Whether the load is known (given or from the file).
    pub load_known: bool,
    /// `auto`, `outer` or `inner`.
    pub fault_select: String,
    /// `outer`, `inner`, `none` (no fault found) or `undecided`.
    pub fault_kind: String,
    /// Final status, stable snake_case: `measuring`, `ok`, `no_fault_found`,
    /// `below_detection_limit`, `outside_table`, `input_problem`, `interval_unresolved`.
    pub status: String,
    /// The estimator's own status (before the harness's resolution check).
    pub estimator_status: String,
    /// `non_finite` or `clipping` when the status is `input_problem`.
    pub input_problem: Option<String>,
    /// Median dual-impulse interval, s.
    pub interval_s: Option<f64>,
    /// 1.4826·MAD of the intervals, s.
    pub interval_spread_s: Option<f64>,
    /// The interval in sample periods.
    pub interval_samples: Option<f64>,
    /// Shortest interval the data resolves: max(5 samples, 1 / band width), s.
    pub resolution_s: f64,
    /// Fault size at `load_n`, mm (absent when unresolved or not measured).
    pub size_mm: Option<f64>,
    /// Size for `median − spread`, mm.
    pub size_low_mm: Option<f64>,
    /// Size for `median + spread`, mm.
    pub size_high_mm: Option<f64>,
    /// Unknown load only: the table's load axis ends, N.
    pub load_range_n: Option<[f64; 2]>,
    /// Unknown load only: the size at those loads from the same interval, mm.
    pub size_at_load_range_mm: Option<[Option<f64>; 2]>,
    /// Smallest measurable size at this load and speed, mm.
    pub detection_limit_mm: Option<f64>,
    /// Samples it takes to cross a fault at the detection limit (fewer than 5: unresolved).
    pub detection_limit_crossing_samples: Option<f64>,
    /// Fault size worth one sample of interval (surface speed / fs), mm.
    pub size_per_sample_mm: f64,
    /// Raceway surface speed relative to the rolling elements at this shaft speed, m/s (the
    /// table geometry's `v`).
    pub surface_speed_m_s: f64,
    /// The naive reading: the same median interval read as an arc length, `v·T`, mm (given
    /// wherever an interval is; it ignores the load, which is what the table corrects).
    pub naive_size_mm: Option<f64>,
    /// Why the table could not invert the interval (names the axis and the value), where it
    /// could not.
    pub lookup_error: Option<String>,
    /// Intervals the estimator needs before it gives a size.
    pub min_pulses: usize,
    /// Largest spread / median of the intervals the estimator accepts (beyond: `inconsistent`).
    pub max_interval_cv: f64,
    /// Intervals kept after outlier rejection.
    pub pulses_used: usize,
    /// Pulses captured.
    pub pulses: u32,
    /// Captures without a second impulse.
    pub unpaired_pulses: u32,
    /// Outer-race fault frequency, Hz.
    pub bpfo_hz: f64,
    /// Inner-race fault frequency, Hz.
    pub bpfi_hz: f64,
    /// Envelope-spectrum SNR at the BPFO harmonics, dB.
    pub snr_bpfo_db: Option<f64>,
    /// Envelope-spectrum SNR at the BPFI harmonics and sidebands, dB.
    pub snr_bpfi_db: Option<f64>,
    /// Envelope-spectrum blocks accumulated.
    pub spectrum_blocks: u32,
    /// Demodulation band `[low, high]`, Hz.
    pub band_hz: Option<[f64; 2]>,
    /// `size_of` the estimator type (its whole RAM state).
    pub estimator_ram_bytes: usize,
    /// Samples per `process` call.
    pub block: usize,
    /// Samples processed.
    pub samples: u64,
    /// Non-finite samples (skipped by the estimator).
    pub nonfinite_samples: u64,
    /// Samples at or above the clip level.
    pub clipped_samples: u64,
    /// PNG files written.
    pub plots: Vec<String>,
}

fn opt(v: Option<f64>, scale: f64, digits: usize, unit: &str) -> String {
    match v {
        Some(x) => format!("{:.*} {unit}", digits, x * scale),
        None => "-".to_string(),
    }
}

impl RunReport {
    /// The report as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
    }

    /// One-sentence verdict on the size.
    pub fn size_sentence(&self) -> String {
        let size = |v: Option<f64>| opt(v, 1.0, 3, "mm");
        match self.status.as_str() {
            "ok" if self.load_known => format!(
                "fault size {} (bound {} .. {}) at {:.0} N",
                size(self.size_mm),
                size(self.size_low_mm),
                size(self.size_high_mm),
                self.load_n
            ),
            "ok" => {
                let given = self.load_source.starts_with("range");
                let mut s = if given {
                    format!(
                        "fault size {} at {:.0} N, bound {} .. {} over the given load range",
                        size(self.size_mm),
                        self.load_n,
                        size(self.size_low_mm),
                        size(self.size_high_mm),
                    )
                } else {
                    format!(
                        "radial load UNKNOWN: fault size {} only if the load is the table's rig load {:.0} N (bound {} .. {} over the table's load axis)",
                        size(self.size_mm),
                        self.load_n,
                        size(self.size_low_mm),
                        size(self.size_high_mm),
                    )
                };
                if let (Some([ql, qh]), Some([sl, sh])) =
                    (self.load_range_n, self.size_at_load_range_mm)
                {
                    let _ = write!(
                        s,
                        "; at {ql:.0} N the same interval means {}, at {qh:.0} N {}",
                        size(sl),
                        size(sh)
                    );
                }
                s
            }
            "below_detection_limit" => format!(
                "interval shorter than that of the smallest measurable size: size at most {}",
                size(self.size_mm)
            ),
            "outside_table" => format!(
                "outside the table (load, speed, or an interval longer than the largest size's){}",
                self.size_mm
                    .map(|_| format!(": size at least {}", size(self.size_mm)))
                    .unwrap_or_default()
            ),
            "interval_unresolved" => format!(
                "the data cannot resolve the dual-impulse interval: measured {} ({:.1} samples, shortest resolvable {}); \
                 a fault at the detection limit is crossed in {} samples, one sample is worth {:.3} mm: no size",
                opt(self.interval_s, 1e3, 4, "ms"),
                self.interval_samples.unwrap_or(f64::NAN),
                opt(Some(self.resolution_s), 1e3, 4, "ms"),
                self.detection_limit_crossing_samples
                    .map(|n| format!("{n:.1}"))
                    .unwrap_or_else(|| "-".into()),
                self.size_per_sample_mm
            ),
            "no_fault_found" => "no fault found in the envelope spectrum".to_string(),
            "measuring" => "not enough data for an estimate (still measuring)".to_string(),
            "input_problem" => format!(
                "input problem: {}",
                self.input_problem.as_deref().unwrap_or("?")
            ),
            other => other.to_string(),
        }
    }
}

impl fmt::Display for RunReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "recording  {} (signal {})", self.recording, self.signal)?;
        writeln!(
            f,
            "table      {} {} (format {}, model {}, crc32 {})",
            self.table.file,
            self.table.name,
            self.table.format_version,
            self.table.model_version,
            self.table.crc32
        )?;
        writeln!(
            f,
            "input      fs {} Hz, shaft {:.3} Hz ({}), load {:.0} N ({}), {} samples in blocks of {}",
            self.fs_hz,
            self.shaft_hz,
            self.speed_source,
            self.load_n,
            self.load_source,
            self.samples,
            self.block
        )?;
        if self.nonfinite_samples > 0 || self.clipped_samples > 0 {
            writeln!(
                f,
                "           {} non-finite, {} clipped samples",
                self.nonfinite_samples, self.clipped_samples
            )?;
        }
        writeln!(
            f,
            "band       {}",
            self.band_hz
                .map(|[a, b]| format!("{a:.0} .. {b:.0} Hz"))
                .unwrap_or_else(|| "-".into())
        )?;
        writeln!(
            f,
            "fault      {} (select {}; SNR at BPFO {:.2} Hz: {}, at BPFI {:.2} Hz: {})",
            self.fault_kind,
            self.fault_select,
            self.bpfo_hz,
            opt(self.snr_bpfo_db, 1.0, 1, "dB"),
            self.bpfi_hz,
            opt(self.snr_bpfi_db, 1.0, 1, "dB")
        )?;
        writeln!(
            f,
            "interval   {} ± {} ({} samples), {} pulses used of {} ({} unpaired)",
            opt(self.interval_s, 1e3, 4, "ms"),
            opt(self.interval_spread_s, 1e3, 4, "ms"),
            self.interval_samples
                .map(|n| format!("{n:.1}"))
                .unwrap_or_else(|| "-".into()),
            self.pulses_used,
            self.pulses,
            self.unpaired_pulses
        )?;
        writeln!(f, "status     {}", self.status)?;
        writeln!(f, "result     {}", self.size_sentence())?;
        if let Some(l) = self.detection_limit_mm {
            writeln!(
                f,
                "           detection limit here {l:.3} mm (crossed in {} samples); one sample of interval = {:.4} mm",
                self.detection_limit_crossing_samples
                    .map(|n| format!("{n:.1}"))
                    .unwrap_or_else(|| "-".into()),
                self.size_per_sample_mm
            )?;
        }
        writeln!(f, "estimator  {} bytes of RAM", self.estimator_ram_bytes)?;
        for p in &self.plots {
            writeln!(f, "plot       {p}")?;
        }
        Ok(())
    }
}
