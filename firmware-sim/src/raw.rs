//! Raw little-endian samples from a byte stream (`firmware-sim run --recording -`): a live
//! acquisition piped in, frames of `channels` interleaved samples, one channel read.
//!
//! | format | sample | value |
//! | --- | --- | --- |
//! | `s16le` | 2 bytes, signed | code × scale (default 1/32768: ±1.0 full scale, as the WAV reader) |
//! | `s32le` | 4 bytes, signed | code × scale (default 1/2³¹) |
//! | `f32le` | 4 bytes, IEEE 754 | value × scale (default 1) |
//!
//! A read that returns fewer bytes than asked (a pipe) is not an error: the reader waits for
//! the rest of the block. At the end of the stream the whole frames are handed out first; then
//! trailing bytes that are not a whole frame are an error ([`RawError::PartialSample`] where
//! they are not even a whole sample, [`RawError::PartialFrame`] where they are whole samples
//! of an unfinished frame), so a cut or misaligned stream is never read as samples.
//! NaN and infinite values are passed on: the estimator counts them (`input_problem`
//! `non_finite`).

use std::fmt;
use std::io::{self, Read};

/// The sample encoding of a raw stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RawFormat {
    /// Signed 16-bit integers, little-endian.
    S16le,
    /// Signed 32-bit integers, little-endian.
    S32le,
    /// 32-bit floats, little-endian.
    F32le,
}

impl RawFormat {
    /// Bytes per sample.
    pub fn sample_bytes(self) -> usize {
        match self {
            RawFormat::S16le => 2,
            RawFormat::S32le | RawFormat::F32le => 4,
        }
    }

    /// The scale that makes integer codes ±1.0 at full scale (1 for floats).
    pub fn default_scale(self) -> f64 {
        match self {
            RawFormat::S16le => 1.0 / 32_768.0,
            RawFormat::S32le => 1.0 / 2_147_483_648.0,
            RawFormat::F32le => 1.0,
        }
    }

    /// `s16le`, `s32le` or `f32le`.
    pub fn as_str(self) -> &'static str {
        match self {
            RawFormat::S16le => "s16le",
            RawFormat::S32le => "s32le",
            RawFormat::F32le => "f32le",
        }
    }

    /// The sample's value from its bytes (`b` is [`sample_bytes`](Self::sample_bytes) long).
    fn decode(self, b: &[u8]) -> f64 {
        let four = |b: &[u8]| [0, 1, 2, 3].map(|i| b.get(i).copied().unwrap_or(0));
        match self {
            RawFormat::S16le => f64::from(i16::from_le_bytes([
                b.first().copied().unwrap_or(0),
                b.get(1).copied().unwrap_or(0),
            ])),
            RawFormat::S32le => f64::from(i32::from_le_bytes(four(b))),
            RawFormat::F32le => f64::from(f32::from_le_bytes(four(b))),
        }
    }
}

impl fmt::Display for RawFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.as_str())
    }
}

/// How to read a raw stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawLayout {
    /// Sample encoding.
    pub format: RawFormat,
    /// Interleaved channels per frame (≥ 1).
    pub channels: usize,
    /// The channel read, 0-based (< `channels`).
    pub channel: usize,
    /// Multiplies each value (units per code); `None`: [`RawFormat::default_scale`].
    pub scale: Option<f64>,
}

impl RawLayout {
    /// Bytes per frame.
    pub fn frame_bytes(&self) -> usize {
        self.format.sample_bytes() * self.channels
    }
}

/// Errors from a raw stream.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RawError {
    /// The layout is impossible.
    #[error("channel {channel} of {channels}: --channel must be below --channels (0-based), and --channels at least 1")]
    BadChannel {
        /// The channel asked for.
        channel: usize,
        /// Channels per frame.
        channels: usize,
    },
    /// A scale that is not finite and non-zero.
    #[error("--scale must be finite and not 0, got {0}")]
    BadScale(f64),
    /// The stream could not be read.
    #[error("cannot read the stream")]
    Io(#[source] io::Error),
    /// The stream ends inside a sample.
    #[error("the stream ends inside a sample: {trailing_bytes} trailing bytes after {frames} whole frames ({format} samples are {sample_bytes} bytes): not {format} data, or cut off")]
    PartialSample {
        /// Bytes after the last whole frame.
        trailing_bytes: usize,
        /// Bytes per sample.
        sample_bytes: usize,
        /// Whole frames read before them.
        frames: u64,
        /// The format.
        format: RawFormat,
    },
    /// The stream ends inside a frame (whole samples, but not all channels).
    #[error("the stream ends inside a frame: {trailing_bytes} trailing bytes after {frames} whole frames (a frame is {frame_bytes} bytes: {channels} channels of {format}): is --channels right?")]
    PartialFrame {
        /// Bytes after the last whole frame.
        trailing_bytes: usize,
        /// Bytes per frame.
        frame_bytes: usize,
        /// Channels per frame.
        channels: usize,
        /// Whole frames read before them.
        frames: u64,
        /// The format.
        format: RawFormat,
    },
}

/// Samples of one channel from a raw byte stream, a block at a time.
pub struct RawReader<R> {
    inner: R,
    layout: RawLayout,
    scale: f64,
    bytes: Vec<u8>,
    frames: u64,
    /// The error to give once the whole frames before it are handed out.
    ended: Option<RawError>,
    eof: bool,
}

impl<R: Read> RawReader<R> {
    /// A reader of `inner` laid out as `layout`.
    pub fn new(inner: R, layout: RawLayout) -> Result<Self, RawError> {
        if layout.channels == 0 || layout.channel >= layout.channels {
            return Err(RawError::BadChannel {
                channel: layout.channel,
                channels: layout.channels,
            });
        }
        let scale = layout.scale.unwrap_or(layout.format.default_scale());
        if !(scale.is_finite() && scale != 0.0) {
            return Err(RawError::BadScale(scale));
        }
        Ok(RawReader {
            inner,
            layout,
            scale,
            bytes: Vec::new(),
            frames: 0,
            ended: None,
            eof: false,
        })
    }

    /// Whole frames read so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Fill `buf` with the next samples of the channel; how many (fewer only at the end of
    /// the stream; 0: the end). Trailing bytes that are not a whole frame are an error after
    /// the whole frames before them are handed out.
    pub fn read_block(&mut self, buf: &mut [f32]) -> Result<usize, RawError> {
        if let Some(e) = self.ended.take() {
            return Err(e);
        }
        let frame = self.layout.frame_bytes();
        let want = buf.len() * frame;
        self.bytes.resize(want, 0);
        let mut got = 0;
        while got < want && !self.eof {
            match self
                .inner
                .read(self.bytes.get_mut(got..).unwrap_or_default())
            {
                Ok(0) => self.eof = true,
                Ok(n) => got += n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(RawError::Io(e)),
            }
        }
        let whole = got / frame;
        let (size, off) = (self.layout.format.sample_bytes(), self.layout.channel);
        for (i, out) in buf.iter_mut().take(whole).enumerate() {
            let at = i * frame + off * size;
            let b = self.bytes.get(at..at + size).unwrap_or_default();
            *out = (self.layout.format.decode(b) * self.scale) as f32;
        }
        self.frames += whole as u64;
        let trailing = got - whole * frame;
        if trailing > 0 {
            let e = self.partial(trailing);
            if whole == 0 {
                return Err(e);
            }
            self.ended = Some(e);
        }
        Ok(whole)
    }

    fn partial(&self, trailing_bytes: usize) -> RawError {
        let format = self.layout.format;
        if !trailing_bytes.is_multiple_of(format.sample_bytes()) {
            RawError::PartialSample {
                trailing_bytes,
                sample_bytes: format.sample_bytes(),
                frames: self.frames,
                format,
            }
        } else {
            RawError::PartialFrame {
                trailing_bytes,
                frame_bytes: self.layout.frame_bytes(),
                channels: self.layout.channels,
                frames: self.frames,
                format,
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::float_cmp)]
mod tests {
    use super::{RawError, RawFormat, RawLayout, RawReader};

    /// A reader that hands out at most 3 bytes a call, as a pipe may.
    struct Trickle(std::io::Cursor<Vec<u8>>);

    impl std::io::Read for Trickle {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            let n = buf.len().min(3);
            self.0.read(&mut buf[..n])
        }
    }

    fn layout(format: RawFormat, channels: usize, channel: usize) -> RawLayout {
        RawLayout {
            format,
            channels,
            channel,
            scale: None,
        }
    }

    #[test]
    fn short_reads_fill_the_block_and_one_channel_is_read() {
        // Two channels of s16le: channel 1 holds 1000, 2000, ..., channel 0 garbage.
        let mut bytes = Vec::new();
        for i in 1..=5_i16 {
            bytes.extend_from_slice(&(-7_i16).to_le_bytes());
            bytes.extend_from_slice(&(i * 1000).to_le_bytes());
        }
        let src = Trickle(std::io::Cursor::new(bytes));
        let mut r = RawReader::new(src, layout(RawFormat::S16le, 2, 1)).unwrap();
        let mut buf = [0.0_f32; 4];
        assert_eq!(r.read_block(&mut buf).unwrap(), 4);
        assert_eq!(buf, [1000.0, 2000.0, 3000.0, 4000.0].map(|v| v / 32768.0));
        assert_eq!(r.read_block(&mut buf).unwrap(), 1);
        assert_eq!(buf[0], 5000.0 / 32768.0);
        assert_eq!(r.read_block(&mut buf).unwrap(), 0);
        assert_eq!(r.frames(), 5);
    }

    #[test]
    fn trailing_bytes_are_an_error_after_the_whole_frames() {
        let mut bytes: Vec<u8> = [1.5_f32, -2.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        bytes.extend_from_slice(&[0, 0, 0]); // 3 bytes: not a sample
        let mut r = RawReader::new(bytes.as_slice(), layout(RawFormat::F32le, 1, 0)).unwrap();
        let mut buf = [0.0_f32; 8];
        assert_eq!(r.read_block(&mut buf).unwrap(), 2);
        assert_eq!(&buf[..2], &[1.5, -2.0]);
        let e = r.read_block(&mut buf).unwrap_err();
        assert!(
            matches!(
                e,
                RawError::PartialSample {
                    trailing_bytes: 3,
                    frames: 2,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("3 trailing bytes"), "{e}");
        // Whole samples of an unfinished frame: the frame's error, naming the channels.
        let bytes: Vec<u8> = [1_i32, 2, 3].iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut r = RawReader::new(bytes.as_slice(), layout(RawFormat::S32le, 2, 0)).unwrap();
        assert_eq!(r.read_block(&mut buf).unwrap(), 1);
        let e = r.read_block(&mut buf).unwrap_err();
        assert!(
            matches!(
                e,
                RawError::PartialFrame {
                    trailing_bytes: 4,
                    frame_bytes: 8,
                    ..
                }
            ),
            "{e:?}"
        );
        // Nothing but a partial sample: the error at once.
        let mut r = RawReader::new(&[9_u8][..], layout(RawFormat::S16le, 1, 0)).unwrap();
        assert!(matches!(
            r.read_block(&mut buf),
            Err(RawError::PartialSample {
                trailing_bytes: 1,
                frames: 0,
                ..
            })
        ));
    }

    #[test]
    fn scale_and_layout_are_checked() {
        let l = RawLayout {
            scale: Some(0.5),
            ..layout(RawFormat::S32le, 1, 0)
        };
        let bytes = 1000_i32.to_le_bytes();
        let mut r = RawReader::new(&bytes[..], l).unwrap();
        let mut buf = [0.0_f32; 1];
        assert_eq!(r.read_block(&mut buf).unwrap(), 1);
        assert_eq!(buf[0], 500.0);
        assert!(matches!(
            RawReader::new(&b""[..], layout(RawFormat::F32le, 2, 2)),
            Err(RawError::BadChannel { .. })
        ));
        assert!(matches!(
            RawReader::new(&b""[..], layout(RawFormat::F32le, 0, 0)),
            Err(RawError::BadChannel { .. })
        ));
        let nan = RawLayout {
            scale: Some(f64::NAN),
            ..layout(RawFormat::F32le, 1, 0)
        };
        assert!(matches!(
            RawReader::new(&b""[..], nan),
            Err(RawError::BadScale(_))
        ));
    }
}
