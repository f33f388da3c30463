//! Readers for test-rig recordings: WAV, CSV, NPY and MATLAB Level-5 MAT files.
//!
//! [`open`] picks the format from the file extension, reads what metadata the file carries
//! (sampling rate, shaft speed, radial load) and returns a [`RecordingReader`] that hands out
//! `f32` samples block by block, as a firmware acquisition loop would receive them.
//!
//! | format | streaming | signal selection (`OpenOptions::signal`) | sampling rate from the file |
//! | --- | --- | --- | --- |
//! | `.wav` | yes (hound) | channel index, default `0` | header |
//! | `.csv` | yes, line by line | column name or 0-based index, default: first non-time column | median step of a `t`/`time`/`time_s` column |
//! | `.npy` | yes (npyz) | column index of a 2-D array, default `0` | never: must be given |
//! | `.mat` | no: the variable is loaded whole | variable name, `struct.field` inside structs; default `*_DE_time` (CWRU) or `bearing.gs` (MFPT) | a struct sibling `sr`/`fs` or a top-level scalar `fs`/`sr` |
//!
//! An explicit [`OpenOptions::fs_hz`] always wins over the file's own rate; the file's rate is
//! still reported in [`Recording::file_fs_hz`]. When neither exists, [`open`] fails with
//! [`RecordingError::MissingSampleRate`].
//!
//! Integer WAV samples are scaled to ±1.0 full scale; integer NPY samples are passed through
//! unscaled (they are usually raw ADC counts); MAT values are converted to `f32` unchanged.
//!
//! ```no_run
//! use firmware_sim::recording::{open, OpenOptions};
//! let opts = OpenOptions { signal: None, fs_hz: Some(12_000.0) };
//! let mut rec = open("cwru/12k_Drive_End_OR021@6_0_234.mat", &opts)?;
//! let mut block = [0.0_f32; 1024];
//! loop {
//!     let n = rec.read_block(&mut block)?;
//!     if n == 0 {
//!         break;
//!     }
//!     // feed block[..n] to the estimator
//! }
//! # Ok::<(), firmware_sim::recording::RecordingError>(())
//! ```

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

pub mod csv;
pub mod mat;
pub mod npy;
pub mod wav;

#[cfg(test)]
mod tests;

/// Pounds-force to newtons.
pub const LBF_TO_N: f64 = 4.448_222;

/// A recording file format, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// RIFF WAVE (`.wav`), integer 8/16/24/32-bit or 32-bit float.
    Wav,
    /// Comma-, semicolon- or tab-separated text (`.csv`).
    Csv,
    /// NumPy array file (`.npy`).
    Npy,
    /// MATLAB Level-5 MAT-file (`.mat`, MATLAB v5/v6/v7, not the HDF5-based v7.3).
    Mat,
}

impl Format {
    /// The format for a path's extension (case-insensitive), if it is one this crate reads.
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "wav" => Some(Format::Wav),
            "csv" => Some(Format::Csv),
            "npy" => Some(Format::Npy),
            "mat" => Some(Format::Mat),
            _ => None,
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Wav => "WAV",
            Format::Csv => "CSV",
            Format::Npy => "NPY",
            Format::Mat => "MAT",
        })
    }
}

/// How to open a recording.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OpenOptions {
    /// Which signal to read: a WAV channel index, a CSV column name or index, an NPY column
    /// index, or a MAT variable name (`struct.field` inside a struct). `None` picks the default
    /// described in the [module docs](self).
    pub signal: Option<String>,
    /// Sampling rate in Hz. Overrides the file's own rate; required where the file has none.
    pub fs_hz: Option<f64>,
}

/// What is known about an opened recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Sampling rate in Hz in use: [`OpenOptions::fs_hz`] if given, else the file's own.
    /// Always `Some` for a recording returned by [`open`].
    pub fs_hz: Option<f64>,
    /// The sampling rate the file itself states (header, time column, `sr` variable), if any.
    pub file_fs_hz: Option<f64>,
    /// Shaft speed in Hz if the file gives it (CWRU `X###RPM` / 60, MFPT `bearing.rate`).
    pub shaft_hz: Option<f64>,
    /// Radial load on the bearing in N if the file gives it (MFPT `bearing.load`, lbs).
    pub radial_load_n: Option<f64>,
    /// Name of the signal being read: channel index, column name, variable path.
    pub signal_name: String,
    /// The file this was read from.
    pub source: PathBuf,
    /// The file's format.
    pub format: Format,
    /// Total number of samples of the selected signal, if known before reading.
    pub samples: Option<u64>,
    /// Names of all signals that [`OpenOptions::signal`] could select in this file.
    pub signals: Vec<String>,
}

/// Errors from opening or reading a recording.
///
/// `Display` gives one line, without the cause; the underlying error (I/O, the zlib, WAV or
/// NPY decoder's) is its [`std::error::Error::source`] (anyhow prints the chain with `{:#}`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordingError {
    /// The file could not be opened or read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: io::Error,
    },
    /// The extension is not `.wav`, `.csv`, `.npy` or `.mat`.
    #[error("{}: unknown recording format (expected .wav, .csv, .npy or .mat)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file is not a valid file of its format.
    #[error("malformed {format} file: {detail}")]
    Malformed {
        /// The format.
        format: Format,
        /// What is wrong, with an offset or line where known.
        detail: String,
        /// The decoder's or the I/O layer's own error, where one says why.
        #[source]
        source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
    },
    /// The file is valid but uses a feature this reader does not support.
    #[error("unsupported {format} file: {detail}")]
    Unsupported {
        /// The format.
        format: Format,
        /// What is not supported.
        detail: String,
    },
    /// The file ends before the data it declares.
    #[error("truncated {format} file: {detail}")]
    Truncated {
        /// The format.
        format: Format,
        /// Where it ends and what was expected.
        detail: String,
    },
    /// The file (or the selected signal) holds no samples.
    #[error("{format} file holds no samples{}", if detail.is_empty() { String::new() } else { format!(" ({detail})") })]
    Empty {
        /// The format.
        format: Format,
        /// Which signal, if relevant.
        detail: String,
    },
    /// The requested signal (variable, column, channel) does not exist.
    #[error("no signal {name:?} in the file (available: {})", if available.is_empty() { "none".to_string() } else { available.join(", ") })]
    MissingVariable {
        /// What was asked for (`*_DE_time` etc. for the default choice).
        name: String,
        /// What could be selected instead.
        available: Vec<String>,
    },
    /// The requested signal exists but is not a readable real numeric vector.
    #[error("signal {name:?} is {found}, expected {expected}")]
    WrongType {
        /// The signal.
        name: String,
        /// What it is.
        found: String,
        /// What would be readable.
        expected: String,
    },
    /// Neither the options nor the file give a sampling rate.
    #[error(
        "sampling rate unknown: the file does not state it, so it must be given (fs_hz / --fs)"
    )]
    MissingSampleRate,
    /// A sampling rate that is not finite and positive.
    #[error("invalid sampling rate {0} Hz (must be finite and > 0)")]
    InvalidSampleRate(f64),
    /// A CSV cell that should hold a number does not.
    #[error("non-numeric cell {value:?} at line {row}, column {col} (0-based)")]
    NonNumeric {
        /// 1-based line number in the file.
        row: u64,
        /// 0-based column index.
        col: usize,
        /// The cell's text (cut to 40 characters).
        value: String,
    },
}

impl RecordingError {
    pub(crate) fn malformed(format: Format, detail: impl Into<String>) -> Self {
        RecordingError::Malformed {
            format,
            detail: detail.into(),
            source: None,
        }
    }
    /// Malformed, with the decoder's or the I/O layer's error as the cause.
    pub(crate) fn malformed_by(
        format: Format,
        detail: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        RecordingError::Malformed {
            format,
            detail: detail.into(),
            source: Some(Box::new(source)),
        }
    }
    pub(crate) fn truncated(format: Format, detail: impl Into<String>) -> Self {
        RecordingError::Truncated {
            format,
            detail: detail.into(),
        }
    }
    pub(crate) fn unsupported(format: Format, detail: impl Into<String>) -> Self {
        RecordingError::Unsupported {
            format,
            detail: detail.into(),
        }
    }
    pub(crate) fn empty(format: Format, detail: impl Into<String>) -> Self {
        RecordingError::Empty {
            format,
            detail: detail.into(),
        }
    }
    pub(crate) fn io(path: &Path, source: io::Error) -> Self {
        RecordingError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
    /// An I/O error while reading data: end of file means truncation, anything else is Io.
    pub(crate) fn read(format: Format, path: &Path, source: io::Error, what: &str) -> Self {
        match source.kind() {
            io::ErrorKind::UnexpectedEof => {
                RecordingError::truncated(format, format!("file ends inside {what}"))
            }
            io::ErrorKind::InvalidData => RecordingError::malformed_by(format, what, source),
            _ => RecordingError::io(path, source),
        }
    }
}

/// The per-format sample source behind a [`RecordingReader`].
enum Source {
    Wav(wav::WavSource),
    Csv(csv::CsvSource),
    Npy(npy::NpySource),
    Mat(mat::MatSource),
}

/// A recording opened for reading: metadata plus a stream of `f32` samples.
pub struct RecordingReader {
    meta: Recording,
    fs_hz: f64,
    delivered: u64,
    source: Source,
}

impl fmt::Debug for RecordingReader {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("RecordingReader")
            .field("meta", &self.meta)
            .field("delivered", &self.delivered)
            .finish_non_exhaustive()
    }
}

impl RecordingReader {
    /// The recording's metadata.
    pub fn recording(&self) -> &Recording {
        &self.meta
    }

    /// The sampling rate in use, Hz (the same as `recording().fs_hz`).
    pub fn fs_hz(&self) -> f64 {
        self.fs_hz
    }

    /// Total number of samples of the signal, if known before reading (not for CSV).
    pub fn len_hint(&self) -> Option<u64> {
        self.meta.samples
    }

    /// Number of samples handed out so far.
    pub fn samples_read(&self) -> u64 {
        self.delivered
    }

    /// Fill `buf` with the next samples; returns how many were written.
    ///
    /// Fills the whole buffer unless the signal ends first; returns 0 at the end (or for an
    /// empty `buf`). An error leaves the reader at an unspecified position.
    pub fn read_block(&mut self, buf: &mut [f32]) -> Result<usize, RecordingError> {
        let n = match &mut self.source {
            Source::Wav(s) => s.read_block(buf)?,
            Source::Csv(s) => s.read_block(buf)?,
            Source::Npy(s) => s.read_block(buf)?,
            Source::Mat(s) => s.read_block(buf),
        };
        self.delivered += n as u64;
        Ok(n)
    }

    /// Read all remaining samples.
    pub fn read_to_end(&mut self) -> Result<Vec<f32>, RecordingError> {
        let hint = self
            .len_hint()
            .map_or(0, |n| n.saturating_sub(self.delivered))
            .min(1 << 28);
        let mut out = Vec::with_capacity(usize::try_from(hint).unwrap_or(0));
        let mut block = vec![0.0_f32; 8192];
        loop {
            let n = self.read_block(&mut block)?;
            if n == 0 {
                return Ok(out);
            }
            out.extend_from_slice(block.get(..n).unwrap_or_default());
        }
    }
}

/// Metadata a format reader found, before the sampling rate is settled.
pub(crate) struct Opened {
    pub(crate) file_fs_hz: Option<f64>,
    pub(crate) shaft_hz: Option<f64>,
    pub(crate) radial_load_n: Option<f64>,
    pub(crate) signal_name: String,
    pub(crate) samples: Option<u64>,
    pub(crate) signals: Vec<String>,
}

fn check_fs(fs: f64) -> Result<f64, RecordingError> {
    if fs.is_finite() && fs > 0.0 {
        Ok(fs)
    } else {
        Err(RecordingError::InvalidSampleRate(fs))
    }
}

/// Open a recording; the format is chosen by the file's extension.
///
/// Fails with [`RecordingError::UnknownFormat`] for other extensions, and with
/// [`RecordingError::MissingSampleRate`] when neither `opts.fs_hz` nor the file gives a rate.
pub fn open(path: impl AsRef<Path>, opts: &OpenOptions) -> Result<RecordingReader, RecordingError> {
    let path = path.as_ref();
    let format = Format::from_path(path).ok_or_else(|| RecordingError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    let given_fs = opts.fs_hz.map(check_fs).transpose()?;
    let signal = opts.signal.as_deref();
    let (opened, source) = match format {
        Format::Wav => {
            let (o, s) = wav::WavSource::open(path, signal)?;
            (o, Source::Wav(s))
        }
        Format::Csv => {
            let (o, s) = csv::CsvSource::open(path, signal)?;
            (o, Source::Csv(s))
        }
        Format::Npy => {
            let (o, s) = npy::NpySource::open(path, signal)?;
            (o, Source::Npy(s))
        }
        Format::Mat => {
            let (o, s) = mat::MatSource::open(path, signal)?;
            (o, Source::Mat(s))
        }
    };
    let fs_hz = match (given_fs, opened.file_fs_hz) {
        (Some(fs), _) => fs,
        (None, Some(fs)) => check_fs(fs)?,
        (None, None) => return Err(RecordingError::MissingSampleRate),
    };
    Ok(RecordingReader {
        meta: Recording {
            fs_hz: Some(fs_hz),
            file_fs_hz: opened.file_fs_hz,
            shaft_hz: opened.shaft_hz,
            radial_load_n: opened.radial_load_n,
            signal_name: opened.signal_name,
            source: path.to_path_buf(),
            format,
            samples: opened.samples,
            signals: opened.signals,
        },
        fs_hz,
        delivered: 0,
        source,
    })
}

/// Open a recording and read it whole.
pub fn read_all(
    path: impl AsRef<Path>,
    opts: &OpenOptions,
) -> Result<(Recording, Vec<f32>), RecordingError> {
    let mut reader = open(path, opts)?;
    let samples = reader.read_to_end()?;
    Ok((reader.meta, samples))
}
