//! firmware-sim: replays test-rig recordings through estimator-core block by block.
//!
//! Not built yet: the harness lands with the estimator.

fn main() -> std::process::ExitCode {
    eprintln!("firmware-sim: not built yet (the harness lands with the estimator)");
    std::process::ExitCode::from(2)
}
