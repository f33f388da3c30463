//! The firmware image's scenarios run on the host: the same signals, the same half buffers,
//! the same sensor updates at the same points (published after a half, applied before the
//! next, as the interrupt does), and the same `estimate` lines (after the last half), which
//! `check.sh` compares with the emulated M4F's and M7's bit for bit.
//!
//! Then one `truth` line per scenario: the size whose table interval, at the scenario's load
//! and speed, is the signal's dual-impulse interval (`Table::size_m` in f64, the lookup's
//! inverse), against which `check.sh` holds the measured runs' sizes.

#[path = "../../src/scenario.rs"]
#[allow(dead_code)]
mod scenario;
#[path = "../../src/signal.rs"]
mod signal;

use estimator_core::table::{Clamp, FaultKind, Table};
use scenario::{FirmwareEstimator, Mode, Scenario, HALF};

fn main() -> Result<(), String> {
    for s in Scenario::ALL {
        let table = scenario::table(s).map_err(|e| format!("{} table: {e}", s.name()))?;
        run(s, table).map_err(|e| format!("{}: {e}", s.name()))?;
        truth(s, table).map_err(|e| format!("{} truth: {e}", s.name()))?;
    }
    Ok(())
}

/// Both modes' runs of `s`, as the image makes them; prints their `estimate` lines.
fn run(s: Scenario, table: Table<'static>) -> Result<(), String> {
    let x: Vec<i16> = signal::train(s)
        .samples()
        .take(signal::LEN)
        .map(signal::to_code)
        .collect();
    let halves = (scenario::LEN / HALF) as u32;
    for mode in [Mode::Fixed, Mode::Auto] {
        let mut est =
            FirmwareEstimator::new(mode.config(s), table).map_err(|e| format!("estimator: {e}"))?;
        // The reading thread mode published for the interrupt to apply before its next half.
        let mut pending = None;
        let mut published = 0;
        for (done, half) in (1..).zip(x.chunks_exact(HALF)) {
            let half = half.try_into().map_err(|_| "a short half buffer")?;
            if let Some((speed_hz, load_n)) = pending.take() {
                scenario::apply(&mut est, speed_hz, load_n).map_err(|e| format!("update: {e}"))?;
            }
            scenario::feed(&mut est, half, |e, x| e.process(x));
            if scenario::update_due(done, published, halves) {
                published += 1;
                pending = Some(scenario::sensors(s, published));
            }
        }
        println!("{}", scenario::Bits(s, mode, &est.estimate()));
    }
    Ok(())
}

/// `s`'s `truth` line. Its pulses come at BPFO (signal.rs): an outer-race fault.
fn truth(s: Scenario, table: Table<'static>) -> Result<(), String> {
    let interval_s = signal::train(s).interval_s;
    let (load_n, speed_hz) = (f64::from(s.load_n()), f64::from(s.shaft_hz()));
    let truth = table
        .size_m(FaultKind::Outer, load_n, speed_hz, interval_s)
        .map_err(|e| e.to_string())?;
    if truth.clamped != Clamp::None {
        return Err(format!(
            "{interval_s} s is outside the table ({:?})",
            truth.clamped
        ));
    }
    println!(
        "truth {}: kind={:?} interval_s={interval_s:e} load_n={load_n} speed_hz={speed_hz} size_m={:e}",
        s.name(),
        FaultKind::Outer,
        truth.size_m
    );
    Ok(())
}
