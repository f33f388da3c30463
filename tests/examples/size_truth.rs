//! The true size of a synthetic scenario: the fault size whose table interval is the
//! scenario's dual-impulse interval, by the table's inverse lookup (`Table::size_m`, f64) at
//! the scenario's load and speed. `scripts/callgrind.sh` holds the measured runs' sizes to it:
//!
//! ```text
//! cargo run --release -p spallgauge-tests --example size_truth -- \
//!     TABLE.tbl outer|inner LOAD_N SPEED_HZ INTERVAL_S
//! ```
//!
//! Prints the size in metres (`{:e}`); exits 1 if the lookup fails or the size is clamped to
//! an end of the table (a truth outside the table is no truth), 2 on bad arguments.

use estimator_core::table::{Clamp, FaultKind, Table};
use std::process::ExitCode;

fn main() -> ExitCode {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let usage = || {
        eprintln!("usage: size_truth TABLE.tbl outer|inner LOAD_N SPEED_HZ INTERVAL_S");
        ExitCode::from(2)
    };
    let [path, kind, load, speed, interval] = a.as_slice() else {
        return usage();
    };
    let (Ok(kind), Ok(load), Ok(speed), Ok(interval)) = (
        kind.parse::<FaultKind>(),
        load.parse::<f64>(),
        speed.parse::<f64>(),
        interval.parse::<f64>(),
    ) else {
        return usage();
    };
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("size_truth: cannot read {path}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let table = match Table::from_bytes(&bytes) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("size_truth: {path}: {e}");
            return ExitCode::FAILURE;
        }
    };
    match table.size_m(kind, load, speed, interval) {
        Ok(s) if s.clamped == Clamp::None => {
            println!("{:e}", s.size_m);
            ExitCode::SUCCESS
        }
        Ok(s) => {
            eprintln!(
                "size_truth: {interval} s at {load} N, {speed} Hz is outside the table ({:?})",
                s.clamped
            );
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("size_truth: {interval} s at {load} N, {speed} Hz: {e}");
            ExitCode::FAILURE
        }
    }
}
