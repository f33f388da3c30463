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

use std::path::PathBuf;

/// Must match `firmware_sim::manifest::RECORDINGS_ENV`.
const RECORDINGS_ENV: &str = "SPALLGAUGE_RECORDINGS";

fn main() {
    println!("cargo::rustc-check-cfg=cfg(no_shared_recordings)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed={RECORDINGS_ENV}");
    println!("cargo::rerun-if-env-changed=CI");
    let dir = match std::env::var_os(RECORDINGS_ENV) {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default())
            .join("../../shared/recordings"),
    };
    let ci = std::env::var("CI").is_ok_and(|v| {
        let v = v.trim();
        v.eq_ignore_ascii_case("true") || v == "1"
    });
    if dir.is_dir() {
        println!(
            "cargo::rerun-if-changed={}",
            dir.join("manifest.csv").display()
        );
    } else if !ci {
        println!("cargo::rustc-cfg=no_shared_recordings");
    }
}
