//! Build script: decides, once per build, whether the tests that read the shared recordings
//! (`../shared/recordings`, or `$SPALLGAUGE_RECORDINGS`) run or are ignored: the same gate
//! as `firmware-sim/build.rs` (whose readers they use), for this crate's tests.
//!
//! libtest can only ignore a test statically, so the decision is a cfg: where the folder is
//! absent and `CI` is not `true`/`1`, this sets `no_shared_recordings`, and such tests carry
//! `#[cfg_attr(no_shared_recordings, ignore = "...")]`: `cargo test` lists them as ignored,
//! with the reason, instead of passing them. Under CI the cfg is never set, so they run and
//! fail with a clear message where the folder is missing. A test that runs looks the folder
//! up again at run time and fails if it is gone.
//!
//! The script reruns when `CI` or `SPALLGAUGE_RECORDINGS` changes and when the folder's
//! `manifest.csv` changes or disappears. A folder that appears after a build without it is
//! noticed at the next change of either variable or of this file (the ignore reason says so):
//! watching a path that does not exist would rerun the script, and rebuild the crate, on
//! every build.

include!("../firmware-sim/recordings_gate.rs");

fn main() {
    gate("../firmware-sim/recordings_gate.rs");
}
