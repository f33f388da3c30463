//! WAV reader (via `hound`): integer 8/16/24/32-bit scaled to ±1.0 full scale, 32-bit float
//! as stored; one channel of a multichannel file, selected by index.

use std::fs::File;
use std::io::{self, BufReader};
use std::path::{Path, PathBuf};

use super::{Format, Opened, RecordingError};

const F: Format = Format::Wav;

enum Kind {
    /// Integer samples; multiply by this to get ±1.0 full scale.
    Int(f64),
    Float,
}

/// Streaming sample source for a WAV file.
pub(crate) struct WavSource {
    reader: hound::WavReader<BufReader<File>>,
    path: PathBuf,
    channels: usize,
    channel: usize,
    kind: Kind,
}

fn map_err(e: hound::Error, path: &Path) -> RecordingError {
    match e {
        // hound's own short read ("Failed to read enough bytes."): a chunk that declares more
        // bytes than the file holds.
        hound::Error::IoError(e) if e.kind() == io::ErrorKind::Other => {
            RecordingError::truncated(F, "file ends inside a chunk it declares")
        }
        hound::Error::IoError(e) => RecordingError::read(F, path, e, "the header or data chunk"),
        hound::Error::FormatError(s) => RecordingError::malformed(F, s),
        hound::Error::Unsupported => RecordingError::unsupported(
            F,
            "sample format not supported (PCM int 8-32 bit or 32-bit float)",
        ),
        other => RecordingError::malformed_by(F, "header or samples", other),
    }
}

impl WavSource {
    pub(crate) fn open(
        path: &Path,
        signal: Option<&str>,
    ) -> Result<(Opened, WavSource), RecordingError> {
        let file = File::open(path).map_err(|e| RecordingError::io(path, e))?;
        let file_len = file
            .metadata()
            .map_err(|e| RecordingError::io(path, e))?
            .len();
        if file_len == 0 {
            return Err(RecordingError::empty(F, "zero-length file"));
        }
        let reader = hound::WavReader::new(BufReader::new(file)).map_err(|e| map_err(e, path))?;
        let spec = reader.spec();
        let channels = usize::from(spec.channels);
        if channels == 0 {
            return Err(RecordingError::malformed(F, "zero channels"));
        }
        let kind = match (spec.sample_format, spec.bits_per_sample) {
            (hound::SampleFormat::Int, b @ 1..=32) => Kind::Int(1.0 / f64::from(1_u32 << (b - 1))),
            (hound::SampleFormat::Float, 32) => Kind::Float,
            (fmt, b) => {
                return Err(RecordingError::unsupported(
                    F,
                    format!("{b}-bit {fmt:?} samples (PCM int 8-32 bit or 32-bit float)"),
                ))
            }
        };
        let names: Vec<String> = (0..channels).map(|c| c.to_string()).collect();
        let channel = match signal {
            None => 0,
            Some(s) => match s.trim().parse::<usize>() {
                Ok(c) if c < channels => c,
                _ => {
                    return Err(RecordingError::MissingVariable {
                        name: s.to_string(),
                        available: names,
                    })
                }
            },
        };
        let frames = u64::from(reader.duration());
        if frames == 0 {
            return Err(RecordingError::empty(F, "data chunk has no samples"));
        }
        // The data chunk's declared length must fit in the file (so the length hint, and
        // anything sized from it, is bounded by the real file). Samples take at least
        // ceil(bits / 8) bytes each.
        let declared = u64::from(reader.len()) * u64::from(spec.bits_per_sample).div_ceil(8);
        if declared > file_len {
            return Err(RecordingError::truncated(
                F,
                format!("data chunk declares {declared} bytes, the file has {file_len} in all"),
            ));
        }
        let opened = Opened {
            file_fs_hz: Some(f64::from(spec.sample_rate)),
            shaft_hz: None,
            radial_load_n: None,
            signal_name: channel.to_string(),
            samples: Some(frames),
            signals: names,
        };
        Ok((
            opened,
            WavSource {
                reader,
                path: path.to_path_buf(),
                channels,
                channel,
                kind,
            },
        ))
    }

    pub(crate) fn read_block(&mut self, buf: &mut [f32]) -> Result<usize, RecordingError> {
        match self.kind {
            Kind::Int(scale) => {
                let (channels, channel) = (self.channels, self.channel);
                let path = &self.path;
                let mut it = self.reader.samples::<i32>();
                fill(buf, channels, channel, path, || {
                    it.next().map(|r| r.map(|v| (f64::from(v) * scale) as f32))
                })
            }
            Kind::Float => {
                let (channels, channel) = (self.channels, self.channel);
                let path = &self.path;
                let mut it = self.reader.samples::<f32>();
                fill(buf, channels, channel, path, || it.next())
            }
        }
    }
}

/// Fill `buf` with one channel of interleaved frames pulled from `next`.
fn fill(
    buf: &mut [f32],
    channels: usize,
    channel: usize,
    path: &Path,
    mut next: impl FnMut() -> Option<hound::Result<f32>>,
) -> Result<usize, RecordingError> {
    let mut n = 0;
    for slot in buf.iter_mut() {
        let mut value = 0.0;
        for ch in 0..channels {
            match next() {
                None if ch == 0 => return Ok(n),
                None => {
                    return Err(RecordingError::truncated(
                        F,
                        format!("last frame has {ch} of {channels} channels"),
                    ))
                }
                Some(Err(hound::Error::IoError(e))) if e.kind() == io::ErrorKind::UnexpectedEof => {
                    return Err(RecordingError::truncated(
                        F,
                        "file ends before the length its data chunk declares",
                    ))
                }
                Some(Err(e)) => return Err(map_err(e, path)),
                Some(Ok(v)) => {
                    if ch == channel {
                        value = v;
                    }
                }
            }
        }
        *slot = value;
        n += 1;
    }
    Ok(n)
}
