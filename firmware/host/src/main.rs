//! The firmware image's scenario run on the host: the same signal, the same half buffers,
//! the same sensor updates at the same points, and the same `estimate` lines, which
//! `check.sh` compares with the emulated M4F's and M7's bit for bit.

#[path = "../../src/scenario.rs"]
#[allow(dead_code)]
mod scenario;
#[path = "../../src/signal.rs"]
mod signal;

use scenario::{FirmwareEstimator, Mode, HALF};

fn main() -> Result<(), String> {
    let table = scenario::table().map_err(|e| format!("table: {e}"))?;
    let x: Vec<i16> = signal::train()
        .samples()
        .take(signal::LEN)
        .map(signal::to_code)
        .collect();
    let halves = (scenario::LEN / HALF) as u32;
    for mode in [Mode::Fixed, Mode::Auto] {
        let mut est =
            FirmwareEstimator::new(mode.config(), table).map_err(|e| format!("estimator: {e}"))?;
        let mut updates = 0;
        for (done, half) in (1..).zip(x.chunks(HALF)) {
            scenario::feed(&mut est, half, |e, x| e.process(x));
            if scenario::update_due(done, updates, halves) {
                updates += 1;
                scenario::update(&mut est, updates).map_err(|e| format!("update: {e}"))?;
            }
        }
        println!("{}", scenario::Bits(mode, &est.estimate()));
    }
    Ok(())
}
