//! Real recordings streamed as one signal (issue 34, "a real fault change"): the HIT-SM
//! outer-race faults at 900 rpm, 3.28 mm then 2.05 mm then 3.28 and 2.05 again, through one
//! estimator configured as `firmware-sim run` configures one for such a file (the nominal
//! speed refined once from the signal, the load unknown so the bounds cover the table's
//! load axis), the estimate read every second and judged against each segment's truth.
//! The recordings are read from `../shared/recordings` (or `$SPALLGAUGE_RECORDINGS`) with
//! firmware-sim's readers and the manifest's options.

use estimator_core::estimator::{Config, Estimate, Estimator, Status, DEFAULT_SILENT_S};
use estimator_core::table::Table;
use firmware_sim::manifest::{recordings_dir, Manifest};
use firmware_sim::recording::open;

use crate::model_suite::root;

/// The segments' files, in stream order.
pub const FAULT_CHANGE_FILES: [&str; 4] = [
    "hitsm-sq/OR8_900.mat",
    "hitsm-sq/OR5_900.mat",
    "hitsm-sq/OR8_900.mat",
    "hitsm-sq/OR5_900.mat",
];

/// After a change of fault the estimate must be `ok` at the new size within this many
/// fault (BPFO) passages.
pub const CHANGE_PASSAGES: f64 = 100.0;
/// An `ok` within this fraction of the documented size is taken as that size (HIT-SM's
/// documented sizes are an arc on an assumed geometry: the README's accuracy is ±15 %).
pub const REAL_TOLERANCE: f64 = 0.15;

/// One recording of the stream.
#[derive(Debug, Clone)]
pub struct Segment {
    /// Its file, relative to the recordings folder.
    pub file: &'static str,
    /// Stream time it starts at, s.
    pub start_s: f64,
    /// Stream time it ends at, s.
    pub end_s: f64,
    /// The documented fault size, mm.
    pub size_mm: f64,
}

/// One estimate of the stream.
#[derive(Debug, Clone, Copy)]
pub struct Point {
    /// Stream time, s.
    pub t_s: f64,
    /// The segment it falls in.
    pub segment: usize,
    /// The estimate.
    pub est: Estimate,
}

impl Point {
    /// The `ok` size, mm.
    pub fn ok_mm(&self) -> Option<f64> {
        (self.est.status == Status::Ok)
            .then_some(self.est.size_m)
            .flatten()
            .map(|s| f64::from(s) * 1e3)
    }

    /// The estimate as one line of a trace.
    pub fn line(&self, segments: &[Segment]) -> String {
        let s = segments.get(self.segment);
        format!(
            "{:6.2} s seg {} ({:.2} mm) | {:>16} size {:>8} [{:>6}, {:>6}] entry {:>5} pulses {}/{}",
            self.t_s,
            self.segment,
            s.map_or(f64::NAN, |s| s.size_mm),
            self.est.status.as_str(),
            self.est
                .size_m
                .map_or("-".into(), |v| format!("{:.3}", f64::from(v) * 1e3)),
            self.est
                .size_low_m
                .map_or("-".into(), |v| format!("{:.3}", f64::from(v) * 1e3)),
            self.est
                .size_high_m
                .map_or("-".into(), |v| format!("{:.3}", f64::from(v) * 1e3)),
            self.est
                .entry_prominence
                .map_or("-".into(), |v| format!("{v:.3}")),
            self.est.counters.pulses - self.est.counters.unpaired_pulses,
            self.est.counters.pulses,
        )
    }
}

/// The stream of [`FAULT_CHANGE_FILES`] and its per-second estimates (`None` where the
/// shared recordings are absent). `bpfo_hz` of the segments' nominal speed is returned too.
pub fn fault_change_trace() -> Option<(Vec<Segment>, Vec<Point>, f64)> {
    stream_files(&FAULT_CHANGE_FILES)
}

/// `files` (relative to the recordings folder, each in the manifest, all at one rate and
/// speed) streamed as one signal: see [`fault_change_trace`].
pub fn stream_files(files: &[&'static str]) -> Option<(Vec<Segment>, Vec<Point>, f64)> {
    let dir = recordings_dir()?;
    let m = Manifest::read(dir.join("manifest.csv")).unwrap();
    let mut signal: Vec<f32> = Vec::new();
    let mut segments = Vec::new();
    let mut fs_hz = 0.0;
    let mut shaft_hz = 0.0;
    for &file in files {
        let row = m
            .find(file)
            .unwrap_or_else(|| panic!("{file} not in the manifest"));
        let mut r = open(m.file(row), &row.open_options()).unwrap();
        fs_hz = r.fs_hz();
        shaft_hz = row.shaft_hz().unwrap();
        let x = r.read_to_end().unwrap();
        let start_s = signal.len() as f64 / fs_hz;
        signal.extend_from_slice(&x);
        segments.push(Segment {
            file,
            start_s,
            end_s: signal.len() as f64 / fs_hz,
            size_mm: row.size_mm.unwrap(),
        });
    }
    let bytes = std::fs::read(root().join("tables/HIT-SM.tbl")).unwrap();
    let table = Table::from_bytes(&bytes).unwrap();
    let loads: Vec<f64> = table.load_axis_n().iter().collect();
    let rig = table.rig_load_n().unwrap_or(loads[loads.len() / 2]);
    let mut cfg = Config::new(fs_hz as f32, shaft_hz as f32, rig as f32);
    cfg.load_range_n = Some((loads[0] as f32, loads[loads.len() - 1] as f32));
    cfg.speed_span = Some(estimator_core::speed::DEFAULT_SPAN);
    cfg.silent_s = Some(DEFAULT_SILENT_S);
    let mut est: Estimator<'_, 1024> = Estimator::new(cfg, table).unwrap();
    let block = 512;
    let mut next = 1.0;
    let mut trace = Vec::new();
    for (i, chunk) in signal.chunks(block).enumerate() {
        est.process(chunk);
        let end = (i * block + chunk.len()) as f64 / fs_hz;
        while end >= next {
            let segment = segments
                .iter()
                .position(|s| end <= s.end_s)
                .unwrap_or(segments.len() - 1);
            trace.push(Point {
                t_s: end,
                segment,
                est: est.estimate(),
            });
            next += 1.0;
        }
    }
    let bpfo_hz = table.geometry().frequencies(shaft_hz).bpfo_hz;
    Some((segments, trace, bpfo_hz))
}

/// What the trace shows against the segments' truth: after each change of fault an `ok`
/// within [`REAL_TOLERANCE`] of the new size within [`CHANGE_PASSAGES`] passages, no `ok`
/// nearer the old size than the new one after that, and the last estimate `ok` at the last
/// segment's size and within 5 % of `last_alone_mm`, what that segment's recording reads
/// alone. Returns the failures.
pub fn judge_fault_change(
    segments: &[Segment],
    trace: &[Point],
    bpfo_hz: f64,
    last_alone_mm: f64,
) -> Vec<String> {
    let mut fails = Vec::new();
    let near = |mm: f64, size: f64| (mm / size - 1.0).abs() <= REAL_TOLERANCE;
    for (k, w) in segments.windows(2).enumerate() {
        let (old, new) = (&w[0], &w[1]);
        let allowance = CHANGE_PASSAGES / bpfo_hz;
        let seg: Vec<&Point> = trace.iter().filter(|p| p.segment == k + 1).collect();
        let first = seg
            .iter()
            .find(|p| p.ok_mm().is_some_and(|mm| near(mm, new.size_mm)));
        match first {
            Some(p) if p.t_s <= new.start_s + allowance => {}
            Some(p) => fails.push(format!(
                "{} → {} mm at {:.2} s: first ok at the new size at {:.2} s, allowed {:.2} s",
                old.size_mm,
                new.size_mm,
                new.start_s,
                p.t_s,
                new.start_s + allowance
            )),
            None => fails.push(format!(
                "{} → {} mm at {:.2} s: never ok at the new size",
                old.size_mm, new.size_mm, new.start_s
            )),
        }
        let after = first.map_or(new.start_s + allowance, |p| p.t_s);
        for p in seg.iter().filter(|p| p.t_s > after) {
            if let Some(mm) = p.ok_mm() {
                if (mm - old.size_mm).abs() < (mm - new.size_mm).abs() {
                    fails.push(format!(
                        "{:.2} s: ok {mm:.3} mm, the old size ({} mm), not the new ({} mm)",
                        p.t_s, old.size_mm, new.size_mm
                    ));
                }
            }
        }
    }
    match (trace.last(), segments.last()) {
        (Some(p), Some(s))
            if p.ok_mm().is_some_and(|mm| {
                near(mm, s.size_mm) && (mm / last_alone_mm - 1.0).abs() <= 0.05
            }) => {}
        (Some(p), Some(s)) => fails.push(format!(
            "the last estimate, at {:.2} s, is {} {:?}: not ok at {} mm (alone: {last_alone_mm:.3} mm)",
            p.t_s,
            p.est.status.as_str(),
            p.est.size_m,
            s.size_mm
        )),
        _ => fails.push("no estimate".into()),
    }
    fails
}
