//! Tests of the recording readers: fixtures are generated in a temp dir; the shared real
//! recordings are used where present.
//!
//! One file per format (with its fixtures and its truncation and corruption sweep), the MAT
//! fixture writer, the sweeps themselves, and the shared real recordings; here the helpers
//! they share and the tests of [`open`] and [`RecordingError`] that are not about a format.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing,
    clippy::float_cmp
)]

use std::io::Write;
use std::path::{Path, PathBuf};

use super::*;

mod csv_reader;
mod mat_reader;
mod mat_writer;
mod npy_reader;
mod real;
mod sweeps;
mod wav_reader;

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    // Replacing is much faster than truncating an existing file on some file systems.
    let _ = std::fs::remove_file(&p);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn opts(signal: Option<&str>, fs: Option<f64>) -> OpenOptions {
    OpenOptions {
        signal: signal.map(str::to_string),
        fs_hz: fs,
    }
}

/// Read everything in awkward block sizes to exercise block boundaries.
fn read_blocks(r: &mut RecordingReader) -> Vec<f32> {
    let mut out = Vec::new();
    let mut buf = [0.0_f32; 7];
    loop {
        let n = r.read_block(&mut buf).unwrap();
        if n == 0 {
            break;
        }
        out.extend_from_slice(&buf[..n]);
    }
    assert_eq!(r.read_block(&mut buf).unwrap(), 0, "stays at the end");
    out
}

fn approx(a: &[f32], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "length");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((f64::from(*x) - y).abs() <= tol, "sample {i}: {x} vs {y}");
    }
}

/// Deterministic pseudo-random bytes.
fn garbage(seed: u64, n: usize) -> Vec<u8> {
    let mut rng = estimator_core::testing::Lcg64(seed);
    rng.next_u64();
    (0..n).map(|_| (rng.next_u64() >> 33) as u8).collect()
}

/// Open and read a file whole.
fn try_read(path: &Path, o: &OpenOptions) -> Result<(Recording, Vec<f32>), RecordingError> {
    read_all(path, o)
}

#[test]
fn unknown_extension_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["x.flac", "x", "x.txt"] {
        let p = write(dir.path(), name, b"1,2,3\n");
        let e = open(&p, &OpenOptions::default()).unwrap_err();
        assert!(matches!(e, RecordingError::UnknownFormat { .. }), "{e}");
    }
    assert_eq!(Format::from_path(Path::new("A.WAV")), Some(Format::Wav));
}

#[test]
fn missing_file_is_io_error_with_source() {
    let e = open("/nonexistent/dir/x.wav", &OpenOptions::default()).unwrap_err();
    assert!(matches!(e, RecordingError::Io { .. }));
    assert!(std::error::Error::source(&e).is_some());
    assert!(e.to_string().contains("/nonexistent/dir/x.wav"));
}

#[test]
fn invalid_fs_option_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "a.csv", b"1\n2\n");
    for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = open(&p, &opts(None, Some(fs))).unwrap_err();
        assert!(matches!(e, RecordingError::InvalidSampleRate(_)), "{e}");
    }
}

#[test]
fn error_display_is_one_readable_line() {
    let e = RecordingError::MissingVariable {
        name: "X1_DE_time".into(),
        available: vec!["a".into(), "b".into()],
    };
    assert_eq!(
        e.to_string(),
        "no signal \"X1_DE_time\" in the file (available: a, b)"
    );
    let e = RecordingError::NonNumeric {
        row: 3,
        col: 1,
        value: "x".into(),
    };
    assert_eq!(
        e.to_string(),
        "non-numeric cell \"x\" at line 3, column 1 (0-based)"
    );
    let mut f = Vec::new();
    write!(f, "{}", RecordingError::MissingSampleRate).unwrap();
    assert!(!f.is_empty());
}
