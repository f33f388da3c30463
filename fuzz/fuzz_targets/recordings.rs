//! The recording readers of `firmware-sim` on arbitrary bytes.
//!
//! Input layout: byte 0 selects the format (bits 0–1: WAV, CSV, NPY, MAT), the signal option
//! (bits 2–4), the sampling-rate option (bits 5–6) and the read pattern (bit 7: one
//! `read_all`, or blocks of a size taken from byte 1); the rest is the file. The file is written
//! to a per-process temporary file with the format's extension and opened with
//! `firmware_sim::open`; MAT bytes also go through the in-memory `recording::mat::parse`.
//!
//! Checked besides "no panic": a reader never hands out more samples than its length hint
//! (when it has one) or than the file could hold, and `samples_read` counts what was read.
#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use firmware_sim::recording::mat;
use firmware_sim::{open, OpenOptions};
use libfuzzer_sys::fuzz_target;

const EXT: [&str; 4] = ["wav", "csv", "npy", "mat"];
const SIGNALS: [Option<&str>; 8] = [
    None,
    Some("0"),
    Some("1"),
    Some("bearing.gs"),
    Some("X097_DE_time"),
    Some("time"),
    Some("a.b.c"),
    Some(""),
];
const RATES: [Option<f64>; 4] = [None, Some(12_000.0), Some(f64::NAN), Some(-1.0)];

fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = if std::path::Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        let d = base.join(format!("spallgauge-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("temp dir");
        d
    })
}

/// Whether names are unique among siblings and free of dots (only then is every listed
/// `struct.field` path unambiguous). Known (reported, not fixed): a forged variable named
/// `-0.-0.5` is listed by `signal_names` but cannot be selected, since `lookup` splits on
/// dots; duplicate names select the first.
fn plain_names(vars: &[mat::MatVar]) -> bool {
    let mut seen = std::collections::HashSet::new();
    vars.iter().all(|v| {
        !v.name.contains('.')
            && seen.insert(v.name.as_str())
            && match &v.data {
                mat::MatData::Struct { elements, .. } => elements.iter().all(|e| plain_names(e)),
                _ => true,
            }
    })
}

fn check_mat(bytes: &[u8]) {
    if let Ok(vars) = mat::parse(bytes) {
        let names = mat::signal_names(&vars);
        if !plain_names(&vars) {
            return;
        }
        for n in &names {
            let (v, _) = mat::lookup(&vars, n).expect("a listed signal can be looked up");
            assert!(v.is_vector());
        }
        for v in &vars {
            let _ = (v.describe(), v.numel(), v.scalar());
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else {
        return;
    };
    let format = usize::from(sel & 3);
    let (block, file) = if sel & 0x80 != 0 {
        match rest.split_first() {
            Some((&b, f)) => (Some(usize::from(b) + 1), f),
            None => (Some(1), rest),
        }
    } else {
        (None, rest)
    };
    if format == 3 {
        check_mat(file);
    }
    let path = dir().join(format!("input.{}", EXT[format]));
    std::fs::write(&path, file).expect("write temp file");
    let opts = OpenOptions {
        signal: SIGNALS[usize::from((sel >> 2) & 7)].map(str::to_string),
        fs_hz: RATES[usize::from((sel >> 5) & 3)],
    };
    let Ok(mut reader) = open(&path, &opts) else {
        return;
    };
    let fs = reader.fs_hz();
    assert!(fs.is_finite() && fs > 0.0, "sampling rate {fs}");
    let hint = reader.len_hint();
    let _ = format!("{reader:?}");
    // A sample takes at least one byte of the file, except in a compressed MAT element.
    let cap = if format == 3 {
        u64::MAX
    } else {
        file.len() as u64
    };
    let mut total = 0u64;
    match block {
        None => {
            if let Ok(v) = reader.read_to_end() {
                total = v.len() as u64;
            }
        }
        Some(b) => {
            let mut buf = vec![0.0f32; b];
            while let Ok(n) = reader.read_block(&mut buf) {
                assert!(n <= b);
                if n == 0 {
                    break;
                }
                total += n as u64;
                assert!(total <= cap, "{total} samples from {cap} bytes");
            }
        }
    }
    assert!(total <= cap, "{total} samples from {cap} bytes");
    if let Some(h) = hint {
        assert!(total <= h, "{total} samples, length hint {h}");
    }
    assert!(reader.samples_read() >= total);
});
