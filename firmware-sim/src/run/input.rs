//! The read step: the recording opened with the run's signal and sampling rate, as a source
//! of blocks.

use std::path::PathBuf;

use super::setup::Stated;
use super::stream::Blocks;
use super::{RunError, RunOptions};
use crate::raw::RawReader;
use crate::recording::{open, Format, OpenOptions, Recording, RecordingError, RecordingReader};
use crate::report::FsSource;

/// A given rate within this fraction of the file's is the same rate (a CSV's time column
/// gives the rate to its digits only).
const SAME_RATE: f64 = 1e-3;

/// An opened recording file.
pub(super) struct FileInput {
    path: PathBuf,
    reader: RecordingReader,
    fs_source: FsSource,
}

impl FileInput {
    /// Open `opts.recording` with `opts.signal` and `opts.fs_hz`.
    pub fn open(opts: &RunOptions) -> Result<FileInput, RunError> {
        let path = opts.recording.clone();
        let reader = open(
            &path,
            &OpenOptions {
                signal: opts.signal.clone(),
                fs_hz: opts.fs_hz,
            },
        )
        .map_err(|source| match source {
            RecordingError::MissingSampleRate => RunError::MissingSampleRate { path: path.clone() },
            source => RunError::Recording {
                path: path.clone(),
                source,
            },
        })?;
        let fs_source = fs_source(opts, reader.recording())?;
        Ok(FileInput {
            path,
            reader,
            fs_source,
        })
    }

    /// Where the sampling rate in use came from.
    pub fn fs_source(&self) -> FsSource {
        self.fs_source
    }

    /// The file's metadata.
    pub fn meta(&self) -> &Recording {
        self.reader.recording()
    }

    /// The sampling rate in use, Hz.
    pub fn fs_hz(&self) -> f64 {
        self.reader.fs_hz()
    }

    /// The samples the file holds, where known before reading.
    pub fn len_hint(&self) -> Option<u64> {
        self.reader.len_hint()
    }

    /// What the file states of the conditions.
    pub fn stated(&self) -> Stated {
        Stated {
            shaft_hz: self.meta().shaft_hz,
            radial_load_n: self.meta().radial_load_n,
        }
    }
}

impl Blocks for FileInput {
    fn read_block(&mut self, buf: &mut [f32]) -> Result<usize, RunError> {
        self.reader
            .read_block(buf)
            .map_err(|source| RunError::Recording {
                path: self.path.clone(),
                source,
            })
    }
}

/// Where the rate in use comes from; a given rate that contradicts the file's is an error
/// unless `opts.fs_hz_override` says it is meant.
fn fs_source(opts: &RunOptions, meta: &Recording) -> Result<FsSource, RunError> {
    match (opts.fs_hz, meta.file_fs_hz) {
        (None, _) => Ok(FsSource::File),
        (Some(_), None) => Ok(FsSource::Given),
        (Some(given), Some(file)) if (given - file).abs() <= SAME_RATE * file.abs() => {
            Ok(FsSource::File)
        }
        (Some(_), Some(_)) if opts.fs_hz_override => Ok(FsSource::Override),
        (Some(given_hz), Some(file_hz)) => Err(RunError::SampleRateConflict {
            path: opts.recording.clone(),
            given_hz,
            file_hz,
            where_: match meta.format {
                Format::Wav => "header",
                Format::Csv => "time column",
                Format::Npy | Format::Mat => "sampling-rate variable",
            },
        }),
    }
}

/// A raw stream of samples ([`crate::raw`]), as a source of blocks.
pub(super) struct RawInput<R>(pub RawReader<R>);

impl<R: std::io::Read> Blocks for RawInput<R> {
    fn read_block(&mut self, buf: &mut [f32]) -> Result<usize, RunError> {
        self.0
            .read_block(buf)
            .map_err(|source| RunError::Stream { source })
    }
}
