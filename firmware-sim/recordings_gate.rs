// The shared recordings' gate of `firmware-sim/build.rs` and `tests/build.rs` (included by
// both: one source of truth for when those tests run; see firmware-sim/build.rs).

use std::path::PathBuf;

/// Must match `firmware_sim::manifest::RECORDINGS_ENV`.
const RECORDINGS_ENV: &str = "SPALLGAUGE_RECORDINGS";

/// The gate, for a build script whose crate reaches this file at `gate_path`.
fn gate(gate_path: &str) {
    println!("cargo::rustc-check-cfg=cfg(no_shared_recordings)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed={gate_path}");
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
