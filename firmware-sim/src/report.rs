//! The result of one run: a serialisable [`RunReport`], the words its fields take
//! ([`RunStatus`], [`LoadSource`], [`SpeedProvenance`], [`FaultFinding`]) and its
//! human-readable form.
//!
//! Each of those types serialises to one stable string (the JSON of `firmware-sim run --json`
//! and of the batch's results), the same one its `as_str` or `Display` gives; the estimator's
//! status and input-problem names are the core's ([`Status::as_str`], [`InputProblem::as_str`]).

use std::fmt::{self, Write as _};

use estimator_core::estimator::{Estimate, FaultSelect, InputProblem, Status};
use estimator_core::speed::{KeptBecause, SpeedFix, SpeedSource};
use estimator_core::table::FaultKind;
use serde::{Serialize, Serializer};

/// Final state of a run: the estimator's [`Status`] plus the harness's resolution check.
///
/// Serialised as its [`as_str`](Self::as_str): the core's [`Status::as_str`] (`measuring`,
/// `ok`, `no_fault_found`, `below_detection_limit`, `outside_table`, `input_problem`,
/// `inconsistent`, `capture_too_short`, `unpaired`, `ambiguous`) or `interval_unresolved`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunStatus {
    /// The estimator's own status.
    Estimator(Status),
    /// The interval spans fewer samples than the data resolves: no size is given.
    IntervalUnresolved,
}

impl RunStatus {
    /// Stable snake_case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            RunStatus::Estimator(s) => s.as_str(),
            RunStatus::IntervalUnresolved => "interval_unresolved",
        }
    }
}

/// Where the load came from. Serialised as its [`as_str`](Self::as_str).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadSource {
    /// Given on the command line / by the caller.
    Given,
    /// Stated in the recording file.
    File,
    /// Unknown: the table's rig load (or, without one, the middle of its load axis) is used.
    Unknown,
    /// Only a range is known: the rig load clamped into it is used, bounds cover it.
    Range,
    /// From a conditions file (`--conditions`), changing over the recording.
    Conditions,
}

impl LoadSource {
    /// Text for reports.
    pub fn as_str(&self) -> &'static str {
        match self {
            LoadSource::Given => "given",
            LoadSource::File => "file",
            LoadSource::Unknown => "unknown: rig load from table",
            LoadSource::Range => "range: rig load within the given range",
            LoadSource::Conditions => "conditions file",
        }
    }
}

impl LoadSource {
    /// Whether the load is known: given, or stated in the file.
    pub fn is_known(&self) -> bool {
        matches!(
            self,
            LoadSource::Given | LoadSource::File | LoadSource::Conditions
        )
    }
}

/// Where the sampling rate in use came from. Serialised as its [`as_str`](Self::as_str).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FsSource {
    /// The file states it (a WAV header, a CSV time column, a MAT `sr`/`fs` variable), and
    /// no other rate was given (or the same one, to 0.1 %).
    File,
    /// Given (`--fs-hz`, a manifest's `fs_hz`, a raw stream's flag) where the file states
    /// none.
    Given,
    /// Given with `--fs-hz-override` over a different rate the file states
    /// ([`RunReport::file_fs_hz`]).
    Override,
}

impl FsSource {
    /// `file`, `given` or `given, overriding the file's`.
    pub fn as_str(&self) -> &'static str {
        match self {
            FsSource::File => "file",
            FsSource::Given => "given",
            FsSource::Override => "given, overriding the file's",
        }
    }
}

/// Where the nominal shaft speed came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedOrigin {
    /// Given on the command line / by the caller.
    Given,
    /// Stated in the recording file.
    File,
    /// From a conditions file (`--conditions`), changing over the recording.
    Conditions,
}

impl SpeedOrigin {
    /// `given`, `file` or `conditions file`.
    pub fn as_str(&self) -> &'static str {
        match self {
            SpeedOrigin::Given => "given",
            SpeedOrigin::File => "file",
            SpeedOrigin::Conditions => "conditions file",
        }
    }
}

/// Where the shaft speed came from and, where the estimator refined it, how. Serialised as
/// its `Display`: `given` or `file` where the speed was used as it came, else as
/// [`speed_fix_str`] words it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedProvenance {
    /// Where the nominal speed came from.
    pub origin: SpeedOrigin,
    /// The nominal speed, Hz.
    pub nominal_hz: f64,
    /// The estimator's refinement, where it refined the speed.
    pub fix: Option<SpeedFix>,
}

impl fmt::Display for SpeedProvenance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.fix {
            None => f.pad(self.origin.as_str()),
            Some(fix) => f.pad(&speed_fix_str(self.origin.as_str(), self.nominal_hz, fix)),
        }
    }
}

/// How the speed was found, for the report: e.g. `given 15 Hz (nominal), refined from the
/// inner-race harmonics: 15.055 Hz (+0.37 %, 9.5 dB)` or `... kept: no line family stands out`.
pub fn speed_fix_str(source: &str, nominal_hz: f64, fix: &SpeedFix) -> String {
    let family = match fix.source {
        SpeedSource::Nominal => None,
        SpeedSource::OuterHarmonics => Some("outer-race harmonics"),
        SpeedSource::InnerHarmonics => Some("inner-race harmonics"),
        SpeedSource::ShaftLines => Some("1x and 2x shaft lines"),
    };
    let head = format!("{source} {nominal_hz:.4} Hz (nominal)");
    match family {
        Some(f) => format!(
            "{head}, refined from the {f}: {:.4} Hz ({:+.2} %, {:.1} dB)",
            fix.shaft_hz,
            100.0 * (f64::from(fix.shaft_hz) / nominal_hz - 1.0),
            fix.strength_db
        ),
        None => {
            let why = match fix.kept {
                Some(KeptBecause::NoEvidence) => "no usable envelope spectrum",
                Some(KeptBecause::AtEdge) => "the strongest lines peak at the edge of the search",
                Some(KeptBecause::Conflict) => "the line families disagree",
                Some(KeptBecause::Weak) | None => "no line family stands out",
            };
            format!("{head}, kept: {why}")
        }
    }
}

/// What the estimator found the fault to be. Serialised as its [`as_str`](Self::as_str).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultFinding {
    /// A fault of this kind (`outer` or `inner`, the core's [`FaultKind::as_str`]).
    Kind(FaultKind),
    /// No fault found in the envelope spectrum: `none`.
    NoFault,
    /// Not decided (yet): `undecided`.
    Undecided,
}

impl FaultFinding {
    /// The finding of an estimate.
    pub fn of(e: &Estimate) -> Self {
        match (e.kind, e.status) {
            (Some(k), _) => FaultFinding::Kind(k),
            (None, Status::NoFaultFound) => FaultFinding::NoFault,
            (None, _) => FaultFinding::Undecided,
        }
    }

    /// `outer`, `inner`, `none` (no fault found) or `undecided`.
    pub fn as_str(&self) -> &'static str {
        match self {
            FaultFinding::Kind(k) => k.as_str(),
            FaultFinding::NoFault => "none",
            FaultFinding::Undecided => "undecided",
        }
    }
}

/// `auto`, `outer` or `inner`: the name of a fault selection, as the report gives it.
pub fn fault_select_str(s: FaultSelect) -> &'static str {
    match s {
        FaultSelect::Auto => "auto",
        FaultSelect::Outer => "outer",
        FaultSelect::Inner => "inner",
    }
}

/// `Display` and `Serialize` as the type's `as_str` (one stable string per value).
macro_rules! as_str_text {
    ($($t:ty),*) => {$(
        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.pad(self.as_str())
            }
        }

        impl ::serde::Serialize for $t {
            fn serialize<S: ::serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.as_str())
            }
        }
    )*};
}
pub(crate) use as_str_text;

as_str_text!(RunStatus, LoadSource, SpeedOrigin, FaultFinding, FsSource);

impl Serialize for SpeedProvenance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

fn status_name<S: Serializer>(v: &Status, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(v.as_str())
}

fn input_problem_name<S: Serializer>(v: &Option<InputProblem>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(p) => s.serialize_some(p.as_str()),
        None => s.serialize_none(),
    }
}

fn fault_select_name<S: Serializer>(v: &FaultSelect, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(fault_select_str(*v))
}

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
    /// Sampling rate in use, Hz.
    pub fs_hz: f64,
    /// Where it came from: `file`, `given` or `given, overriding the file's` ([`FsSource`]).
    pub fs_source: FsSource,
    /// The rate the file itself states, Hz, where it states one.
    pub file_fs_hz: Option<f64>,
    /// Shaft speed, Hz.
    pub shaft_hz: f64,
    /// `given`, `file` or `conditions file`; where the speed was refined, how (see
    /// [`SpeedProvenance`]).
    pub speed_source: SpeedProvenance,
    /// Radial load the estimator ran with at the end, N.
    pub load_n: f64,
    /// `given`, `file`, `conditions file`, `unknown: rig load from table` or `range: rig
    /// load within the given range` ([`LoadSource`]).
    pub load_source: LoadSource,
    /// Whether the load is known (given, from the file or from the conditions file).
    pub load_known: bool,
    /// The conditions file that changed the speed and load over the recording, if any.
    pub conditions: Option<String>,
    /// The trace file written (`--trace`), if any.
    pub trace: Option<String>,
    /// `auto`, `outer` or `inner`.
    #[serde(serialize_with = "fault_select_name")]
    pub fault_select: FaultSelect,
    /// `outer`, `inner`, `none` (no fault found) or `undecided` ([`FaultFinding`]).
    pub fault_kind: FaultFinding,
    /// Final status, stable snake_case ([`RunStatus`]): `measuring`, `ok`, `no_fault_found`,
    /// `below_detection_limit`, `outside_table`, `input_problem`, `inconsistent`,
    /// `capture_too_short`, `unpaired`, `ambiguous`, `below_resolution`, `band_limited` (the
    /// estimator's) or
    /// `interval_unresolved` (the harness's resolution check).
    pub status: RunStatus,
    /// Why no size is given: one sentence from the status and the numbers behind it
    /// ([`crate::explain::explain`], as `batch`'s `why` column); `None` where the status is
    /// `ok`.
    pub why: Option<String>,
    /// The estimator's own status (before the harness's resolution check): any of `status`'s
    /// values but `interval_unresolved`.
    #[serde(serialize_with = "status_name")]
    pub estimator_status: Status,
    /// `non_finite`, `clipping` or `silent` when the status is `input_problem`.
    #[serde(serialize_with = "input_problem_name")]
    pub input_problem: Option<InputProblem>,
    /// Median dual-impulse interval, s.
    pub interval_s: Option<f64>,
    /// 1.4826·MAD of the intervals, s.
    pub interval_spread_s: Option<f64>,
    /// The interval in sample periods.
    pub interval_samples: Option<f64>,
    /// Shortest interval the data resolves: max(5 samples, 1 / band width), s.
    pub resolution_s: f64,
    /// The entry's prominence in the averaged pulse, a fraction of the impact.
    pub entry_prominence: Option<f64>,
    /// Shortest interval the band in use resolves: 1.5 / band width, at least 5 samples, s
    /// (shorter: the estimator's `below_resolution`).
    pub band_resolution_s: Option<f64>,
    /// Systematic timing uncertainty of the entry in the band in use, s: 0.5 / band width, or
    /// 2 / band width where the band does not resolve the entry (`band_limited`); it widens
    /// the bounds.
    pub timing_bias_s: Option<f64>,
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
    /// Signal samples per captured value: 1 at the full rate, more in a long capture (an
    /// interval longer than the full-rate capture holds, timed in cells of this many samples).
    pub capture_cell_samples: u32,
    /// Envelope-spectrum blocks accumulated.
    pub spectrum_blocks: u32,
    /// Demodulation band `[low, high]`, Hz.
    pub band_hz: Option<[f64; 2]>,
    /// Cycles of the band's lower edge while the element rolls compressed inside the spall,
    /// `f_low·(L/v − T)`, for the size reported: the band times the entry only from
    /// `estimator_core::estimator::MIN_BAND_CYCLES` (1.3) on (`band_limited` below).
    pub band_cycles: Option<f64>,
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
        match self.status {
            RunStatus::Estimator(Status::Ok) if self.load_known => format!(
                "fault size {} (bound {} .. {}) at {:.0} N",
                size(self.size_mm),
                size(self.size_low_mm),
                size(self.size_high_mm),
                self.load_n
            ),
            RunStatus::Estimator(Status::Ok) => {
                let given = self.load_source == LoadSource::Range;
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
            RunStatus::Estimator(Status::BelowDetectionLimit) => format!(
                "interval shorter than that of the smallest measurable size: size at most {}",
                size(self.size_mm)
            ),
            RunStatus::Estimator(Status::OutsideTable) => format!(
                "outside the table (load, speed, or an interval longer than the largest size's){}",
                self.size_mm
                    .map(|_| format!(": size at least {}", size(self.size_mm)))
                    .unwrap_or_default()
            ),
            RunStatus::IntervalUnresolved => format!(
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
            RunStatus::Estimator(Status::NoFaultFound) => "no fault found in the envelope spectrum".to_string(),
            RunStatus::Estimator(Status::Measuring) => "not enough data for an estimate (still measuring)".to_string(),
            RunStatus::Estimator(Status::InputProblem(_)) => format!(
                "input problem: {}",
                self.input_problem.map_or("?", InputProblem::as_str)
            ),
            other => other.as_str().to_string(),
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
            "input      fs {} Hz ({}), shaft {:.3} Hz ({}), load {:.0} N ({}), {} samples in blocks of {}",
            self.fs_hz,
            match (self.fs_source, self.file_fs_hz) {
                (FsSource::Override, Some(f)) => format!("given, overriding the file's {f} Hz"),
                (s, _) => s.as_str().to_string(),
            },
            self.shaft_hz,
            self.speed_source,
            self.load_n,
            self.load_source,
            self.samples,
            self.block
        )?;
        if let Some(c) = &self.conditions {
            writeln!(
                f,
                "           speed and load over time from the conditions file {c} (shaft and load above: at the end)"
            )?;
        }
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
                .map(|[a, b]| format!(
                    "{a:.0} .. {b:.0} Hz, learnt from the signal (the most impulsive of the kurtogram's \
                     five bands); it resolves intervals from {} and times the entry to ±{}{}",
                    opt(self.band_resolution_s, 1e3, 3, "ms"),
                    opt(self.timing_bias_s, 1e3, 3, "ms"),
                    self.band_cycles
                        .map(|c| format!(
                            ", its lower edge {c:.1} cycles while the element rolls compressed in \
                             the spall (from {:.1} on it times the entry)",
                            estimator_core::estimator::MIN_BAND_CYCLES
                        ))
                        .unwrap_or_default()
                ))
                .unwrap_or_else(|| "-".into())
        )?;
        writeln!(
            f,
            "fault      {} (select {}; SNR at BPFO {:.2} Hz: {}, at BPFI {:.2} Hz: {})",
            self.fault_kind,
            fault_select_str(self.fault_select),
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
        if self.capture_cell_samples > 1 {
            writeln!(
                f,
                "capture    in cells of {} samples (the interval is longer than the full-rate capture holds)",
                self.capture_cell_samples
            )?;
        }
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
        if let Some(t) = &self.trace {
            writeln!(f, "trace      {t}")?;
        }
        Ok(())
    }
}
