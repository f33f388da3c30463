//! Replay one recording through the streaming estimator, block by block, as firmware would.
//!
//! [`run`] opens the recording, reads the calibration table, builds an
//! [`Estimator`] and feeds it `f32` blocks of [`RunOptions::block`] samples straight from the
//! reader (no look-ahead, no whole-file buffering unless plots are asked for). The outcome is a
//! [`RunReport`].
//!
//! A conditions file ([`RunOptions::conditions`]) changes the speed and the load while the
//! recording plays, and [`RunOptions::trace_every_s`] keeps the estimate every so often of
//! stream ([`Trace::points`], written by [`Trace::write_csv`]).
//!
//! [`run_live`] streams raw samples from a byte stream (stdin) instead of a file, writing a
//! JSON line of the report every so often of stream (`firmware-sim run --recording -`).
//!
//! Where the radial load is unknown, the estimator runs at the table's rig load and the report
//! also gives the size inverted at both ends of the table's load axis from the same interval.
//! Where the measured interval spans too few samples (or is shorter than the envelope's time
//! resolution) the status is [`RunStatus::IntervalUnresolved`] and no size is given.

use std::path::{Path, PathBuf};

use estimator_core::estimator::{ConfigError, Estimate, Estimator, FaultSelect};
use estimator_core::table::{Table, TableError};

use crate::conditions;
use crate::recording::RecordingError;
pub use crate::report::{speed_fix_str, LoadSource, RunStatus};
use crate::report::{FaultFinding, RunReport};

mod input;
mod live;
mod load_range;
mod outcome;
mod resolution;
mod setup;
mod stream;
mod trace;

use input::FileInput;
pub use live::{run_live, LiveEnd};
use outcome::Named;
use stream::Flow;
pub use trace::{Trace, TracePoint, TRACE_HEADER};

/// An interval shorter than this many sample periods is not resolved by the data.
pub const MIN_RESOLVED_SAMPLES: f64 = 5.0;

/// The estimator type the harness runs, as firmware would instantiate it: a 1024-sample
/// capture (15.9 KiB of RAM, within the 16 KiB budget), so that at 48-51.2 kHz it holds the
/// dual impulse of a 7.5 mm fault on a 6205 at 10 Hz (12 ms); the default 512 holds 7.6 ms.
pub type FirmwareEstimator<'a> = Estimator<'a, 1024>;

/// Default samples per `process` call: a typical DMA half-buffer.
pub const DEFAULT_BLOCK: usize = 512;

/// What to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Calibration table file (`.tbl`).
    pub table: PathBuf,
    /// Recording file.
    pub recording: PathBuf,
    /// Signal to read (channel, column, variable); `None`: the reader's default.
    pub signal: Option<String>,
    /// Sampling rate, Hz; required where the file does not state it. Where the file states
    /// a different one (beyond 0.1 %), the run fails ([`RunError::SampleRateConflict`])
    /// unless `fs_hz_override`.
    pub fs_hz: Option<f64>,
    /// `fs_hz` is meant to replace the rate the file states (a header known to be wrong).
    pub fs_hz_override: bool,
    /// Shaft speed, Hz; `None`: from the file.
    pub speed_hz: Option<f64>,
    /// Radial load, N; `None`: from the file, else unknown.
    pub load_n: Option<f64>,
    /// The radial load lies in `(low, high)`, N: the size bounds cover the range and the
    /// report gives the size at both ends (the estimator runs at `load_n`, else the table's
    /// rig load clamped into the range).
    pub load_range_n: Option<(f64, f64)>,
    /// Whether to refine the shaft speed from the signal ([`RefineSpeed`]).
    pub refine_speed: RefineSpeed,
    /// Fault kind selection.
    pub fault: FaultSelect,
    /// Samples per `process` call (≥ 1).
    pub block: usize,
    /// |sample| at or above this counts as clipped.
    pub clip_level: Option<f32>,
    /// Keep the samples and the estimate after every block (for plots).
    pub keep_trace: bool,
    /// Time-varying speed and load (a CSV, [`crate::conditions`]): applied between blocks,
    /// a row inside a block before that block. Where it gives a speed (a load), it is the
    /// source of the speed (the load) after t = 0; its rows at t = 0 give the initial
    /// values, else `speed_hz` / `load_n` (or the file) do and are then required. Where it
    /// gives a load, `load_range_n` is not used.
    pub conditions: Option<PathBuf>,
    /// Keep the estimate (with the speed and load in use) every this many seconds of stream,
    /// and at the end, in [`Trace::points`].
    pub trace_every_s: Option<f64>,
    /// Show a progress bar (only drawn if stderr is a terminal).
    pub progress: bool,
}

impl RunOptions {
    /// Options with defaults for everything but the two files.
    pub fn new(table: impl Into<PathBuf>, recording: impl Into<PathBuf>) -> Self {
        Self {
            table: table.into(),
            recording: recording.into(),
            signal: None,
            fs_hz: None,
            fs_hz_override: false,
            speed_hz: None,
            load_n: None,
            load_range_n: None,
            refine_speed: RefineSpeed::No,
            fault: FaultSelect::Auto,
            block: DEFAULT_BLOCK,
            clip_level: None,
            keep_trace: false,
            conditions: None,
            trace_every_s: None,
            progress: false,
        }
    }
}

/// Errors from [`run`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The table file could not be read.
    #[error("cannot read table {}", path.display())]
    TableIo {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The table file is not a valid table.
    #[error("invalid table {}", path.display())]
    Table {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: TableError,
    },
    /// The recording could not be opened or read.
    #[error("recording {}", path.display())]
    Recording {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: RecordingError,
    },
    /// Neither the options nor the file give the sampling rate.
    #[error("{}: the sampling rate is unknown (the file does not state it): pass --fs-hz", path.display())]
    MissingSampleRate {
        /// The recording.
        path: PathBuf,
    },
    /// The rate given is not the one the file states, and no override says it is meant.
    #[error(
        "{}: --fs-hz {given_hz} Hz, but the file's {where_} says {file_hz} Hz: pass \
         --fs-hz-override to replay it at {given_hz} Hz, or leave out --fs-hz",
        path.display()
    )]
    SampleRateConflict {
        /// The recording.
        path: PathBuf,
        /// The rate given, Hz.
        given_hz: f64,
        /// The rate the file states, Hz.
        file_hz: f64,
        /// Where the file states it: `header`, `time column`, `sampling-rate variable`.
        where_: &'static str,
    },
    /// Neither the options nor the file give the shaft speed.
    #[error("{}: the shaft speed is unknown (the file does not state it): pass --speed-hz or --speed-rpm", path.display())]
    UnknownSpeed {
        /// The recording.
        path: PathBuf,
    },
    /// A block size of 0.
    #[error("block size must be at least 1 sample")]
    BadBlock,
    /// A raw stream (`--recording -`) that cannot be read or ends inside a frame.
    #[error("stdin (raw samples)")]
    Stream {
        /// Why.
        #[source]
        source: crate::raw::RawError,
    },
    /// The live stream's lines could not be written (other than a closed pipe).
    #[error("cannot write the stream's lines")]
    Output {
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A live stream's line period that is not positive and finite.
    #[error("--every-s must be positive and finite, got {0} s")]
    BadEvery(f64),
    /// The conditions file could not be read or is refused.
    #[error("conditions file {}", path.display())]
    Conditions {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: conditions::ReadError,
    },
    /// The conditions file gives a speed or load from a later time only, and nothing else
    /// gives its value at t = 0.
    #[error("conditions file {}: no {what} at t = 0 (the file's first {what} is at {first_s} s): pass {flag}", path.display())]
    ConditionsStart {
        /// The file.
        path: PathBuf,
        /// `speed` or `load`.
        what: &'static str,
        /// The time of the file's first value of it, s.
        first_s: f64,
        /// The option to pass.
        flag: &'static str,
    },
    /// The estimator refused a row of the conditions file.
    #[error("conditions file {} line {line} (t {t_s} s)", path.display())]
    ConditionRefused {
        /// The file.
        path: PathBuf,
        /// The line.
        line: usize,
        /// Its time, s.
        t_s: f64,
        /// The estimator's reason.
        #[source]
        source: ConfigError,
    },
    /// A trace period that is not positive and finite.
    #[error("the trace period must be positive and finite, got {0} s")]
    BadTraceEvery(f64),
    /// The estimator refused the settings.
    #[error("estimator settings (fs {fs_hz} Hz, shaft {shaft_hz} Hz, load {load_n} N)")]
    Config {
        /// Sampling rate, Hz.
        fs_hz: f64,
        /// Shaft speed, Hz.
        shaft_hz: f64,
        /// Load, N.
        load_n: f64,
        /// The estimator's reason.
        #[source]
        source: ConfigError,
    },
}

/// When the shaft speed is refined from the envelope spectrum (the estimator's
/// `Config::speed_span`, ±[`estimator_core::speed::DEFAULT_SPAN`] around the speed given).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefineSpeed {
    /// Use the speed as given or stated in the file (a tachometer's).
    No,
    /// The speed is nominal: refine it.
    Yes,
    /// Refine it unless the file states the speed (the batch: a manifest's rpm taken from a
    /// file name is nominal, a recorded rpm channel is measured).
    UnlessInFile,
}

/// A finished run: the report plus what plots need.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The report.
    pub report: RunReport,
    /// The final estimate.
    pub estimate: Estimate,
    /// The trace, if kept.
    pub trace: Option<Trace>,
    /// The table bytes (for host-side lookups by plots).
    pub table_bytes: Vec<u8>,
}

/// Read and validate a table file.
pub fn read_table(path: &Path) -> Result<Vec<u8>, RunError> {
    let bytes = std::fs::read(path).map_err(|source| RunError::TableIo {
        path: path.to_path_buf(),
        source,
    })?;
    Table::from_bytes(&bytes).map_err(|source| RunError::Table {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(bytes)
}

/// Replay a recording through the estimator.
pub fn run(opts: &RunOptions) -> Result<RunOutcome, RunError> {
    if opts.block == 0 {
        return Err(RunError::BadBlock);
    }
    run_with_table(opts, read_table(&opts.table)?)
}

/// As [`run`], with the table's bytes already in memory (`opts.table` only names them in the
/// report and in errors).
///
/// The steps: read (open the recording, settle the speed and the load, configure the
/// estimator: `setup`), stream (the blocks through the estimator: `stream`), report (the
/// estimate, the harness's checks: `outcome`).
pub fn run_with_table(opts: &RunOptions, table_bytes: Vec<u8>) -> Result<RunOutcome, RunError> {
    if opts.block == 0 {
        return Err(RunError::BadBlock);
    }
    let table = Table::from_bytes(&table_bytes).map_err(|source| RunError::Table {
        path: opts.table.clone(),
        source,
    })?;
    let mut input = FileInput::open(opts)?;
    let named = Named {
        recording: opts.recording.display().to_string(),
        signal: input.meta().signal_name.clone(),
        fs_source: input.fs_source(),
        file_fs_hz: input.meta().file_fs_hz,
    };
    let mut setup = setup::settle(opts, input.stated(), input.fs_hz(), table, &opts.recording)?;
    let len_hint = input.len_hint();
    let streamed = stream::stream(
        opts,
        &mut setup.est,
        setup.conds.as_ref(),
        &setup.settings,
        &mut input,
        len_hint,
        |_, _, _| Ok(Flow::Go),
    )?;
    let e = setup.est.estimate();
    let report = outcome::report(opts, &named, &setup.settings, &table, &e, streamed.load_n);
    Ok(RunOutcome {
        report,
        estimate: e,
        trace: streamed.trace,
        table_bytes,
    })
}

/// `"outer"`, `"inner"`, `"none"` (no fault found) or `"undecided"`: [`FaultFinding`]'s name
/// for the estimate.
pub fn fault_kind_str(e: &Estimate) -> &'static str {
    FaultFinding::of(e).as_str()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
mod tests {
    use super::{run, RunError, RunOptions};

    const TABLE: &str = "../tables/NU1007.tbl";
    const RECORDING: &str = "../tables/samples/NU1007_outer_0.62mm_1200N_3Hz.wav";

    /// The error as `main` prints it: anyhow's `{:#}`, the whole chain.
    fn printed(e: RunError) -> String {
        format!("{:#}", anyhow::Error::from(e).context("run failed"))
    }

    #[test]
    fn a_corrupt_table_names_the_file_and_the_reason() {
        let dir = tempfile::tempdir().unwrap();
        let mut bytes = std::fs::read(TABLE).unwrap();
        let last = bytes.len() - 1;
        bytes[last] ^= 0x01; // the CRC no longer matches
        let bad = dir.path().join("bad.tbl");
        std::fs::write(&bad, &bytes).unwrap();
        let e = run(&RunOptions::new(&bad, RECORDING)).unwrap_err();
        let RunError::Table { source, .. } = &e else {
            panic!("{e:?}");
        };
        let reason = source.to_string();
        let text = printed(e);
        assert!(
            text.starts_with(&format!("run failed: invalid table {}: ", bad.display())),
            "{text}"
        );
        assert!(text.ends_with(&reason), "{text}");
    }

    #[test]
    fn a_refused_setting_names_the_settings_and_the_reason() {
        let opts = RunOptions {
            speed_hz: Some(3.0),
            load_n: Some(f64::NAN),
            ..RunOptions::new(TABLE, RECORDING)
        };
        let e = run(&opts).unwrap_err();
        let RunError::Config { source, .. } = &e else {
            panic!("{e:?}");
        };
        let reason = source.to_string();
        assert!(!reason.is_empty());
        let outer = e.to_string();
        assert!(
            !outer.contains(&reason),
            "the reason is the source, not in {outer:?}"
        );
        let text = printed(e);
        assert_eq!(text, format!("run failed: {outer}: {reason}"));
        assert!(
            text.starts_with(
                "run failed: estimator settings (fs 20000 Hz, shaft 3 Hz, load NaN N): "
            ),
            "{text}"
        );
    }
}
