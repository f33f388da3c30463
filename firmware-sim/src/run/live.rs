//! A live stream (`firmware-sim run --recording -`): raw samples from a byte stream (stdin)
//! through the estimator block by block, as the firmware would, and one JSON line of the
//! report (`--json`'s fields plus the stream time `t_s`) every `every_s` of stream and at its
//! end.
//!
//! The stream ends at the end of its input, or where the reader of the lines has gone (a
//! closed pipe, `EPIPE`): then it stops reading, cleanly. Every line is flushed as written,
//! so a signal that ends the process loses no line already made.

use std::io::{self, Read, Write};
use std::path::Path;

use estimator_core::table::Table;
use serde::Serialize;

use super::input::RawInput;
use super::outcome::{self, Named};
use super::stream::{self, Flow};
use super::{setup, RunError, RunOptions, Trace};
use crate::raw::{RawLayout, RawReader};
use crate::report::{FsSource, RunReport};

/// How a live stream ended.
#[derive(Debug, Clone)]
pub struct LiveEnd {
    /// The report on the last estimate (the one the last line gave, where it was written).
    pub report: RunReport,
    /// Stream time at the end, s.
    pub t_s: f64,
    /// Lines written.
    pub lines: u64,
    /// The reader of the lines went away (`EPIPE`) before the input ended.
    pub closed: bool,
    /// The trace, where one was asked for.
    pub trace: Option<Trace>,
}

/// One line: the stream time, then the report's fields.
#[derive(Serialize)]
struct Line<'a> {
    /// Stream time at the end of the block the estimate was read after, s.
    t_s: f64,
    #[serde(flatten)]
    report: &'a RunReport,
}

/// Writes the lines; notes a closed pipe instead of failing.
struct Lines<W> {
    out: W,
    written: u64,
    closed: bool,
}

impl<W: Write> Lines<W> {
    /// Write `report` at `t_s` as one line; `Ok(false)` where the reader has gone.
    fn write(&mut self, t_s: f64, report: &RunReport) -> Result<bool, RunError> {
        let text = serde_json::to_string(&Line { t_s, report }).unwrap_or_default();
        let r = writeln!(self.out, "{text}").and_then(|()| self.out.flush());
        match r {
            Ok(()) => {
                self.written += 1;
                Ok(true)
            }
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(false)
            }
            Err(source) => Err(RunError::Output { source }),
        }
    }
}

/// Stream `input`, laid out as `layout`, at `opts.fs_hz` through the estimator with the table
/// `table_bytes`, writing a line to `out` every `every_s` of stream, s, and at the end.
pub fn run_live(
    opts: &RunOptions,
    table_bytes: &[u8],
    input: impl Read,
    layout: RawLayout,
    every_s: f64,
    out: impl Write,
) -> Result<LiveEnd, RunError> {
    if opts.block == 0 {
        return Err(RunError::BadBlock);
    }
    if !(every_s.is_finite() && every_s > 0.0) {
        return Err(RunError::BadEvery(every_s));
    }
    let fs_hz = opts.fs_hz.ok_or(RunError::MissingSampleRate {
        path: opts.recording.clone(),
    })?;
    let table = Table::from_bytes(table_bytes).map_err(|source| RunError::Table {
        path: opts.table.clone(),
        source,
    })?;
    let reader = RawReader::new(input, layout).map_err(|source| RunError::Stream { source })?;
    let mut input = RawInput(reader);
    let named = Named {
        recording: opts.recording.display().to_string(),
        signal: format!(
            "{} channel {} of {}",
            layout.format, layout.channel, layout.channels
        ),
        fs_source: FsSource::Given,
        file_fs_hz: None,
    };
    let mut setup = setup::settle(opts, setup::Stated::default(), fs_hz, table, Path::new("-"))?;
    let mut lines = Lines {
        out,
        written: 0,
        closed: false,
    };
    let mut next: u64 = 1;
    let mut last_t_s = 0.0;
    let settings = &setup.settings;
    let streamed = stream::stream(
        opts,
        &mut setup.est,
        setup.conds.as_ref(),
        settings,
        &mut input,
        None,
        |est, end_s, load_n| {
            if end_s < next as f64 * every_s {
                return Ok(Flow::Go);
            }
            while end_s >= next as f64 * every_s {
                next += 1;
            }
            last_t_s = end_s;
            let report = outcome::report(opts, &named, settings, &table, &est.estimate(), load_n);
            Ok(if lines.write(end_s, &report)? {
                Flow::Go
            } else {
                Flow::Stop
            })
        },
    );
    let e = setup.est.estimate();
    let t_s = e.counters.samples as f64 / fs_hz;
    // The input's error (a partial frame at its end) after the last whole frames' line.
    let (load_n, trace, failed) = match streamed {
        Ok(s) => (s.load_n, s.trace, None),
        Err(err) => (setup.settings.load_n, None, Some(err)),
    };
    let report = outcome::report(opts, &named, &setup.settings, &table, &e, load_n);
    if !lines.closed && (lines.written == 0 || last_t_s < t_s) {
        lines.write(t_s, &report)?;
    }
    if let Some(err) = failed {
        return Err(err);
    }
    Ok(LiveEnd {
        report,
        t_s,
        lines: lines.written,
        closed: lines.closed,
        trace,
    })
}
