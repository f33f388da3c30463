//! Truncation and corruption sweeps over valid files, and garbage in every format: an error
//! or the original samples, never a panic or different data.

use super::*;

/// Every truncation of a valid file gives an error or (cut inside trailing padding only)
/// exactly the original samples; never a panic or different data.
pub(super) fn truncation_sweep(name: &str, bytes: &[u8], o: &OpenOptions) {
    let dir = tempfile::tempdir().unwrap();
    let full = try_read(&write(dir.path(), name, bytes), o).unwrap().1;
    for len in 0..bytes.len() {
        let p = write(dir.path(), name, &bytes[..len]);
        match try_read(&p, o) {
            Err(_) => {}
            Ok((_, got)) => assert_eq!(got, full, "{name} cut at {len} read different data"),
        }
    }
}

/// Overwrite each byte in turn with a few values: no panic, whatever the result.
pub(super) fn corruption_sweep(name: &str, bytes: &[u8], o: &OpenOptions) {
    let dir = tempfile::tempdir().unwrap();
    for i in 0..bytes.len() {
        for v in [0x00, 0xff, bytes[i] ^ 0x01, 0x80] {
            let mut b = bytes.to_vec();
            b[i] = v;
            let p = write(dir.path(), name, &b);
            let _ = try_read(&p, o);
        }
    }
}

#[test]
fn garbage_in_every_format_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["wav", "npy", "mat"] {
        for seed in 0..30 {
            let b = garbage(seed, (seed as usize * 37) % 600);
            let p = write(dir.path(), &format!("g.{ext}"), &b);
            assert!(
                try_read(&p, &opts(None, Some(1.0))).is_err(),
                "{ext} seed {seed}"
            );
        }
    }
    // Right magic, garbage after it.
    let mut wav = b"RIFF\x00\x10\x00\x00WAVE".to_vec();
    wav.extend(garbage(9, 500));
    let mut npy = b"\x93NUMPY\x01\x00\x40\x00".to_vec();
    npy.extend(garbage(10, 500));
    for (name, b) in [("m.wav", wav), ("m.npy", npy)] {
        let p = write(dir.path(), name, &b);
        assert!(try_read(&p, &opts(None, Some(1.0))).is_err(), "{name}");
    }
}
