//! Issue 34, a real fault change: the HIT-SM outer 3.28 mm fault at 900 rpm, then the 2.05 mm
//! one, then 3.28 and 2.05 again, streamed as one signal through one estimator (as
//! `firmware-sim run` runs a recording: the nominal speed refined once, the load unknown so
//! bounded over the table's axis), the estimate every second against each segment's truth:
//! `cargo run --release -p spallgauge-tests --example fault_change [FILE...]` (other files of the
//! manifest, streamed in that order, instead).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use spallgauge_tests::real_stream::{fault_change_trace, judge_fault_change, stream_files};

fn main() {
    // Other files (leaked: `stream_files` takes the manifest's names for the run's life).
    let args: Vec<&'static str> = std::env::args()
        .skip(1)
        .map(|a| &*Box::leak(a.into_boxed_str()))
        .collect();
    let run = if args.is_empty() {
        fault_change_trace()
    } else {
        stream_files(&args)
    };
    let Some((segments, trace, bpfo_hz)) = run else {
        println!("../shared/recordings not found");
        return;
    };
    for p in &trace {
        println!("{}", p.line(&segments));
    }
    let last = segments.last().map(|s| s.file).unwrap();
    let alone = stream_files(&[last])
        .and_then(|(_, t, _)| t.last().and_then(|p| p.ok_mm()))
        .unwrap_or(f64::NAN);
    println!("{last} alone: {alone:.3} mm");
    let v = judge_fault_change(&segments, &trace, bpfo_hz, alone);
    for f in &v {
        println!("FAIL {f}");
    }
    println!("{} failures", v.len());
}
