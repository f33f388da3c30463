//! The read step: the recording opened with the run's signal and sampling rate, as a source
//! of blocks.

use std::path::PathBuf;

use super::setup::Stated;
use super::stream::Blocks;
use super::{RunError, RunOptions};
use crate::recording::{open, OpenOptions, Recording, RecordingError, RecordingReader};

/// An opened recording file.
pub(super) struct FileInput {
    path: PathBuf,
    reader: RecordingReader,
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
        Ok(FileInput { path, reader })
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
