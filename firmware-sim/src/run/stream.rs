//! The stream: blocks of [`RunOptions::block`] samples fed to the estimator as firmware would
//! (a DMA half-buffer at a time), the conditions file's speed and load applied between blocks
//! as the stream reaches them, and the trace kept.

use std::io::IsTerminal as _;

use super::setup::Settings;
use super::trace::{Trace, TracePoint};
use super::{FirmwareEstimator, RunError, RunOptions};
use crate::conditions::Conditions;

/// A source of `f32` samples, a block at a time: a recording file or a raw stream.
pub(crate) trait Blocks {
    /// Fill `buf` with the next samples; how many (fewer only at the end; 0: the end).
    fn read_block(&mut self, buf: &mut [f32]) -> Result<usize, RunError>;
}

/// Whether the stream goes on after a block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Flow {
    /// Read the next block.
    Go,
    /// End the stream here (the reader of the output has gone).
    Stop,
}

/// Where the stream ended.
pub(super) struct Streamed {
    /// The radial load in use at the end, N (the conditions' last where they change it).
    pub load_n: f64,
    /// What was kept of the course, where asked.
    pub trace: Option<Trace>,
}

/// Feed `input` to `est` block by block until it ends (or `after`, called after every
/// block with the stream time at its end, s, and the load in use, N, says [`Flow::Stop`]).
pub(super) fn stream<B: Blocks>(
    opts: &RunOptions,
    est: &mut FirmwareEstimator<'_>,
    conds: Option<&Conditions>,
    settings: &Settings,
    input: &mut B,
    len_hint: Option<u64>,
    mut after: impl FnMut(&FirmwareEstimator<'_>, f64, f64) -> Result<Flow, RunError>,
) -> Result<Streamed, RunError> {
    let bar = progress_bar(opts.progress, len_hint);
    let mut trace = (opts.keep_trace || opts.trace_every_s.is_some()).then(Trace::default);
    let mut buf = vec![0.0_f32; opts.block];
    // The conditions after t = 0, applied as the stream reaches them.
    let rows = conds.map_or(&[][..], |c| c.rows.as_slice());
    let mut pending = rows.iter().skip_while(|r| r.t_s <= 0.0).peekable();
    let fs_hz = settings.fs_hz;
    let (mut speed_now, mut load_now) = (settings.nominal_hz, settings.load_n);
    let mut samples_done: u64 = 0;
    let mut next_point: u64 = 1;
    loop {
        let n = input.read_block(&mut buf)?;
        if n == 0 {
            break;
        }
        let block = buf.get(..n).unwrap_or_default();
        let end_s = (samples_done + n as u64) as f64 / fs_hz;
        while let Some(r) = pending.next_if(|r| r.t_s < end_s) {
            let refused = |source| RunError::ConditionRefused {
                path: opts.conditions.clone().unwrap_or_default(),
                line: r.line,
                t_s: r.t_s,
                source,
            };
            // A value equal to the one in use changes nothing (as a tachometer reading the
            // same speed).
            if let Some(s) = r.speed_hz.filter(|&s| s != speed_now) {
                est.set_speed_hz(s as f32).map_err(refused)?;
                speed_now = s;
            }
            if let Some(q) = r.load_n.filter(|&q| q != load_now) {
                est.set_load_n(q as f32).map_err(refused)?;
                load_now = q;
            }
        }
        est.process(block);
        samples_done += n as u64;
        if let Some(t) = trace.as_mut() {
            keep(opts, t, est, block, end_s, load_now, &mut next_point);
        }
        if let Some(b) = &bar {
            b.inc(n as u64);
        }
        if after(est, end_s, load_now)? == Flow::Stop {
            break;
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let end_s = samples_done as f64 / fs_hz;
    if let (Some(t), Some(_)) = (trace.as_mut(), opts.trace_every_s) {
        if t.points.last().is_none_or(|p| p.t_s < end_s) {
            t.points.push(TracePoint {
                t_s: end_s,
                estimate: est.estimate(),
                load_n: load_now,
            });
        }
    }
    Ok(Streamed {
        load_n: load_now,
        trace,
    })
}

/// Keep what the trace asks for after the block `block` that ends at `end_s`, s.
fn keep(
    opts: &RunOptions,
    t: &mut Trace,
    est: &FirmwareEstimator<'_>,
    block: &[f32],
    end_s: f64,
    load_n: f64,
    next_point: &mut u64,
) {
    if opts.keep_trace {
        t.samples.extend_from_slice(block);
        t.estimates.push((end_s, est.estimate()));
    }
    if let Some(every) = opts.trace_every_s {
        if end_s >= *next_point as f64 * every {
            t.points.push(TracePoint {
                t_s: end_s,
                estimate: est.estimate(),
                load_n,
            });
            while end_s >= *next_point as f64 * every {
                *next_point += 1;
            }
        }
    }
}

/// A bar on stderr, only where it is a terminal and one is wanted.
fn progress_bar(wanted: bool, len: Option<u64>) -> Option<indicatif::ProgressBar> {
    if !wanted || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(len.unwrap_or(0));
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{spinner} [{bar:40}] {pos}/{len} samples ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    Some(bar)
}
