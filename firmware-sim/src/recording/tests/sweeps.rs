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

/// Overwrite each byte in turn with a few values: an error that says what is wrong with the
/// file's contents (it exists and its extension is known, so never `Io` or `UnknownFormat`),
/// or samples as many as the reader stated, at a positive finite rate where it states one.
pub(super) fn corruption_sweep(name: &str, bytes: &[u8], o: &OpenOptions) {
    let dir = tempfile::tempdir().unwrap();
    let (mut errors, mut reads) = (0usize, 0usize);
    for i in 0..bytes.len() {
        for v in [0x00, 0xff, bytes[i] ^ 0x01, 0x80] {
            let mut b = bytes.to_vec();
            b[i] = v;
            let p = write(dir.path(), name, &b);
            match try_read(&p, o) {
                Err(e @ (RecordingError::Io { .. } | RecordingError::UnknownFormat { .. })) => {
                    panic!("{name}: byte {i} = {v:#04x}: {e:?}, not an error of the contents")
                }
                Err(_) => errors += 1,
                Ok((rec, got)) => {
                    reads += 1;
                    if let Some(n) = rec.samples {
                        assert_eq!(
                            got.len() as u64,
                            n,
                            "{name}: byte {i} = {v:#04x}: read other than the stated count"
                        );
                    }
                    if let Some(fs) = rec.fs_hz {
                        assert!(
                            fs.is_finite() && fs > 0.0,
                            "{name}: byte {i} = {v:#04x}: sample rate {fs}"
                        );
                    }
                }
            }
        }
    }
    assert_eq!(errors + reads, 4 * bytes.len());
    assert!(errors > 0, "{name}: no corruption was detected");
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
