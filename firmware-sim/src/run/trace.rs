//! What a run keeps of its course: the samples and the estimate after every block (for the
//! plots), and the estimate every so often of stream, written as CSV (`--trace`).

use std::io::Write as _;
use std::path::Path;

use estimator_core::estimator::{Estimate, Status};

/// What a run keeps of its course: samples and per-block estimates for plots
/// ([`RunOptions::keep_trace`](super::RunOptions::keep_trace)), and the estimate every so
/// often of stream ([`RunOptions::trace_every_s`](super::RunOptions::trace_every_s)).
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Every sample fed to the estimator (with `keep_trace`).
    pub samples: Vec<f32>,
    /// `(time at the end of the block s, estimate)` after every block (with `keep_trace`).
    pub estimates: Vec<(f64, Estimate)>,
    /// The estimate every `trace_every_s` of stream and at the end (with `trace_every_s`).
    pub points: Vec<TracePoint>,
}

/// One estimate of [`Trace::points`] and the conditions it was made under.
#[derive(Debug, Clone, Copy)]
pub struct TracePoint {
    /// Stream time at the end of the block after which the estimate was read, s.
    pub t_s: f64,
    /// The estimator's estimate (its own status: no harness resolution check).
    pub estimate: Estimate,
    /// The radial load in use, N.
    pub load_n: f64,
}

/// The columns of [`Trace::write_csv`].
pub const TRACE_HEADER: &str = "t_s,status,input_problem,kind,size_mm,size_low_mm,size_high_mm,interval_s,evidence_age_s,speed_hz,load_n,pulses,pulses_used,unpaired_pulses";

impl Trace {
    /// Write [`Trace::points`] as CSV: [`TRACE_HEADER`], one row per point, an empty cell
    /// where the estimate has no value.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(w, "{TRACE_HEADER}")?;
        let cell =
            |v: Option<f32>, scale: f32| v.map(|v| (v * scale).to_string()).unwrap_or_default();
        for p in &self.points {
            let e = &p.estimate;
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                p.t_s,
                e.status.as_str(),
                match e.status {
                    Status::InputProblem(q) => q.as_str(),
                    _ => "",
                },
                e.kind.map(|k| k.as_str()).unwrap_or_default(),
                cell(e.size_m, 1e3),
                cell(e.size_low_m, 1e3),
                cell(e.size_high_m, 1e3),
                cell(e.interval_s, 1.0),
                cell(e.evidence_age_s, 1.0),
                e.shaft_hz,
                p.load_n,
                e.counters.pulses,
                e.pulses_used,
                e.counters.unpaired_pulses
            )?;
        }
        w.flush()
    }
}
