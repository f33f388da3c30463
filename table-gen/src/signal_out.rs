//! Writing a simulated vibration signal (one channel, uniformly sampled) to disk.
//!
//! The format follows the file extension (case-insensitive):
//!
//! | extension | content |
//! |---|---|
//! | `.wav` | mono 32-bit IEEE float WAV (via `hound`); sample rate = `fs_hz`, which must be an integer (within 1e-6 relative) in `1..=u32::MAX`. Samples are narrowed to `f32`. |
//! | `.csv` | header `time_s,accel_m_s2`, one row per sample, `time_s = i / fs_hz`; both columns printed with full (round-trip) `f64` precision. |
//! | `.npy` | 1-D `float64` (`<f8`) array of the samples (via `npyz`). **The sample rate is not stored**: keep it alongside (e.g. in the file name or a side-car file). |

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// The extensions [`write_signal`] understands.
pub const SUPPORTED_EXTENSIONS: [&str; 3] = ["wav", "csv", "npy"];

/// Why a signal could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SignalOutError {
    /// The path's extension is not one of [`SUPPORTED_EXTENSIONS`] (`None`: no extension).
    #[error(
        "{}; supported: .wav, .csv, .npy",
        match .0 {
            Some(e) => format!("unsupported signal file extension \".{e}\""),
            None => "signal file name has no extension".to_string(),
        }
    )]
    UnsupportedExtension(Option<String>),
    /// The sample rate is not usable for this format.
    #[error("invalid sample rate {fs_hz} Hz: {reason}")]
    InvalidSampleRate {
        /// The rate given.
        fs_hz: f64,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// Creating or writing the file failed.
    #[error("writing the signal failed: {0}")]
    Io(#[from] io::Error),
    /// The WAV encoder failed.
    #[error("writing the WAV file failed: {0}")]
    Wav(#[source] hound::Error),
}

impl From<hound::Error> for SignalOutError {
    fn from(e: hound::Error) -> Self {
        match e {
            hound::Error::IoError(e) => SignalOutError::Io(e),
            e => SignalOutError::Wav(e),
        }
    }
}

/// Writes `samples` (acceleration, m/s²), sampled at `fs_hz`, to `path` in the format given by its
/// extension (see the module docs: `.wav`, `.csv` or `.npy`). `fs_hz` must be positive and
/// finite for every format; for `.npy` it is otherwise not used (not stored in the file).
pub fn write_signal(path: &Path, fs_hz: f64, samples: &[f64]) -> Result<(), SignalOutError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let kind = match ext.as_deref() {
        Some("wav") => Kind::Wav,
        Some("csv") => Kind::Csv,
        Some("npy") => Kind::Npy,
        _ => return Err(SignalOutError::UnsupportedExtension(ext)),
    };
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(SignalOutError::InvalidSampleRate {
            fs_hz,
            reason: "must be positive and finite",
        });
    }
    match kind {
        Kind::Wav => write_wav(path, wav_rate(fs_hz)?, samples),
        Kind::Csv => write_csv(path, fs_hz, samples),
        Kind::Npy => write_npy(path, samples),
    }
}

enum Kind {
    Wav,
    Csv,
    Npy,
}

/// `fs_hz` as a WAV sample rate: an integer within 1e-6 relative, in `1..=u32::MAX`.
fn wav_rate(fs_hz: f64) -> Result<u32, SignalOutError> {
    let rounded = fs_hz.round();
    if !(1.0..=u32::MAX as f64).contains(&rounded) {
        return Err(SignalOutError::InvalidSampleRate {
            fs_hz,
            reason: "a WAV sample rate must be in 1..=4294967295 Hz",
        });
    }
    if (fs_hz - rounded).abs() > 1e-6 * fs_hz {
        return Err(SignalOutError::InvalidSampleRate {
            fs_hz,
            reason: "a WAV sample rate must be an integer number of Hz (use .csv or .npy)",
        });
    }
    Ok(rounded as u32)
}

fn write_wav(path: &Path, rate: u32, samples: &[f64]) -> Result<(), SignalOutError> {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: rate,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let mut w = hound::WavWriter::create(path, spec)?;
    for &s in samples {
        w.write_sample(s as f32)?;
    }
    w.finalize()?;
    Ok(())
}

fn write_csv(path: &Path, fs_hz: f64, samples: &[f64]) -> Result<(), SignalOutError> {
    let mut w = BufWriter::new(File::create(path)?);
    writeln!(w, "time_s,accel_m_s2")?;
    for (i, s) in samples.iter().enumerate() {
        // `{}` on f64 prints the shortest text that parses back to the same value.
        writeln!(w, "{},{}", i as f64 / fs_hz, s)?;
    }
    w.flush()?;
    Ok(())
}

fn write_npy(path: &Path, samples: &[f64]) -> Result<(), SignalOutError> {
    use npyz::WriterBuilder;
    let file = BufWriter::new(File::create(path)?);
    let mut w = npyz::WriteOptions::<f64>::new()
        .default_dtype()
        .shape(&[samples.len() as u64])
        .writer(file)
        .begin_nd()?;
    w.extend(samples.iter().copied())?;
    w.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh, empty directory under the system temp dir.
    fn temp_dir(name: &str) -> PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        let d = std::env::temp_dir().join(format!(
            "spallgauge-signal-{name}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn signal() -> Vec<f64> {
        (0..500)
            .map(|i| {
                let t = i as f64 / 25_600.0;
                12.5 * (std::f64::consts::TAU * 2800.0 * t).sin() * (-t * 300.0).exp()
                    + 1e-7 * i as f64
            })
            .collect()
    }

    #[test]
    fn wav_round_trip() {
        let d = temp_dir("wav");
        let p = d.join("sig.WAV");
        let x = signal();
        write_signal(&p, 25_600.0, &x).unwrap();
        let mut r = hound::WavReader::open(&p).unwrap();
        let spec = r.spec();
        assert_eq!(spec.channels, 1);
        assert_eq!(spec.sample_rate, 25_600);
        assert_eq!(spec.bits_per_sample, 32);
        assert_eq!(spec.sample_format, hound::SampleFormat::Float);
        let y: Vec<f32> = r.samples::<f32>().map(|s| s.unwrap()).collect();
        assert_eq!(y.len(), x.len());
        for (a, b) in x.iter().zip(&y) {
            assert_eq!(*a as f32, *b);
        }
        std::fs::remove_dir_all(d).ok();
    }

    #[test]
    fn wav_rate_checks() {
        let d = temp_dir("wavrate");
        let p = d.join("sig.wav");
        // within 1e-6 relative: accepted and rounded
        write_signal(&p, 100_000.0 * (1.0 + 1e-9), &[0.0, 1.0]).unwrap();
        assert_eq!(
            hound::WavReader::open(&p).unwrap().spec().sample_rate,
            100_000
        );
        for fs in [25_600.5, 0.2, 5e9] {
            match write_signal(&p, fs, &[0.0]) {
                Err(SignalOutError::InvalidSampleRate { .. }) => {}
                other => panic!("fs = {fs}: expected InvalidSampleRate, got {other:?}"),
            }
        }
        for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                write_signal(&d.join("x.csv"), fs, &[0.0]),
                Err(SignalOutError::InvalidSampleRate { .. })
            ));
        }
        std::fs::remove_dir_all(d).ok();
    }

    #[test]
    fn csv_round_trip() {
        let d = temp_dir("csv");
        let p = d.join("sig.csv");
        let x = signal();
        let fs = 100_000.0 / 3.0; // non-integer rate is fine for CSV
        write_signal(&p, fs, &x).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("time_s,accel_m_s2"));
        let rows: Vec<(f64, f64)> = lines
            .map(|l| {
                let (t, a) = l.split_once(',').unwrap();
                (t.parse().unwrap(), a.parse().unwrap())
            })
            .collect();
        assert_eq!(rows.len(), x.len());
        for (i, ((t, a), xi)) in rows.iter().zip(&x).enumerate() {
            assert_eq!(*t, i as f64 / fs);
            assert_eq!(a, xi, "full precision lost at row {i}");
        }
        std::fs::remove_dir_all(d).ok();
    }

    #[test]
    fn npy_round_trip() {
        let d = temp_dir("npy");
        let p = d.join("sig.npy");
        let x = signal();
        write_signal(&p, 25_600.0, &x).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
        assert_eq!(npy.shape(), &[x.len() as u64]);
        assert_eq!(npy.dtype(), npyz::DType::Plain("<f8".parse().unwrap()));
        let y: Vec<f64> = npy.into_vec().unwrap();
        assert_eq!(y, x);
        std::fs::remove_dir_all(d).ok();
    }

    #[test]
    fn empty_signal_is_written() {
        let d = temp_dir("empty");
        write_signal(&d.join("e.npy"), 1000.0, &[]).unwrap();
        write_signal(&d.join("e.wav"), 1000.0, &[]).unwrap();
        write_signal(&d.join("e.csv"), 1000.0, &[]).unwrap();
        let bytes = std::fs::read(d.join("e.npy")).unwrap();
        let y: Vec<f64> = npyz::NpyFile::new(&bytes[..]).unwrap().into_vec().unwrap();
        assert!(y.is_empty());
        assert_eq!(hound::WavReader::open(d.join("e.wav")).unwrap().len(), 0);
        std::fs::remove_dir_all(d).ok();
    }

    #[test]
    fn unknown_extension_is_rejected() {
        let d = temp_dir("ext");
        let e = write_signal(&d.join("sig.mat"), 1000.0, &[1.0]).unwrap_err();
        assert!(matches!(&e, SignalOutError::UnsupportedExtension(Some(x)) if x == "mat"));
        let msg = e.to_string();
        for ext in SUPPORTED_EXTENSIONS {
            assert!(msg.contains(ext), "{msg}");
        }
        assert!(matches!(
            write_signal(&d.join("noext"), 1000.0, &[1.0]),
            Err(SignalOutError::UnsupportedExtension(None))
        ));
        assert!(!d.join("sig.mat").exists());
        std::fs::remove_dir_all(d).ok();
    }

    #[test]
    fn io_error_is_reported() {
        let d = temp_dir("io");
        let p = d.join("missing-dir").join("sig.csv");
        assert!(matches!(
            write_signal(&p, 1000.0, &[1.0]),
            Err(SignalOutError::Io(_))
        ));
        std::fs::remove_dir_all(d).ok();
    }
}
