//! WAV reader: integer widths and their scaling, float samples, channels, bad files.

use super::*;
use crate::recording::tests::sweeps::{corruption_sweep, truncation_sweep};

pub(super) fn wav_int(
    dir: &Path,
    name: &str,
    bits: u16,
    channels: u16,
    frames: &[Vec<i32>],
) -> PathBuf {
    let p = dir.join(name);
    let spec = hound::WavSpec {
        channels,
        sample_rate: 8000,
        bits_per_sample: bits,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(&p, spec).unwrap();
    for f in frames {
        for &s in f {
            match bits {
                8 => w.write_sample(s as i8).unwrap(),
                16 => w.write_sample(s as i16).unwrap(),
                _ => w.write_sample(s).unwrap(),
            }
        }
    }
    w.finalize().unwrap();
    p
}

#[test]
fn wav_int16_stereo_channels_and_scaling() {
    let dir = tempfile::tempdir().unwrap();
    let frames: Vec<Vec<i32>> = (0..20).map(|i| vec![i * 1000 - 10000, -i]).collect();
    let p = wav_int(dir.path(), "s.wav", 16, 2, &frames);

    let mut r = open(&p, &OpenOptions::default()).unwrap();
    assert_eq!(r.fs_hz(), 8000.0);
    assert_eq!(r.recording().file_fs_hz, Some(8000.0));
    assert_eq!(r.len_hint(), Some(20));
    assert_eq!(r.recording().signal_name, "0");
    assert_eq!(r.recording().signals, vec!["0", "1"]);
    let want: Vec<f64> = frames.iter().map(|f| f64::from(f[0]) / 32768.0).collect();
    approx(&read_blocks(&mut r), &want, 1e-7);
    assert_eq!(r.samples_read(), 20);

    let mut r = open(&p, &opts(Some("1"), Some(4000.0))).unwrap();
    assert_eq!(r.fs_hz(), 4000.0, "option overrides the header");
    assert_eq!(r.recording().file_fs_hz, Some(8000.0));
    let want: Vec<f64> = frames.iter().map(|f| f64::from(f[1]) / 32768.0).collect();
    approx(&r.read_to_end().unwrap(), &want, 1e-7);

    match open(&p, &opts(Some("2"), None)).unwrap_err() {
        RecordingError::MissingVariable { name, available } => {
            assert_eq!(name, "2");
            assert_eq!(available, vec!["0", "1"]);
        }
        e => panic!("{e}"),
    }
}

#[test]
fn wav_other_integer_widths_scale_to_full_scale() {
    let dir = tempfile::tempdir().unwrap();
    for (bits, full) in [(8_u16, 128.0), (24, 8_388_608.0), (32, 2_147_483_648.0)] {
        let max = (full as i64 - 1) as i32;
        let vals = [0, 1, -1, max, -max - 1, max / 3];
        let frames: Vec<Vec<i32>> = vals.iter().map(|&v| vec![v]).collect();
        let p = wav_int(dir.path(), &format!("i{bits}.wav"), bits, 1, &frames);
        let (rec, got) = try_read(&p, &OpenOptions::default()).unwrap();
        assert_eq!(rec.samples, Some(6));
        let want: Vec<f64> = vals.iter().map(|&v| f64::from(v) / full).collect();
        approx(&got, &want, 1e-7);
        assert_eq!(got[4], -1.0, "{bits}-bit negative full scale");
    }
}

#[test]
fn wav_float32() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("f.wav");
    let spec = hound::WavSpec {
        channels: 3,
        sample_rate: 51200,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let mut w = hound::WavWriter::create(&p, spec).unwrap();
    for i in 0..100 {
        for c in 0..3 {
            w.write_sample(i as f32 * 0.01 + c as f32).unwrap();
        }
    }
    w.finalize().unwrap();
    let (rec, got) = try_read(&p, &opts(Some("2"), None)).unwrap();
    assert_eq!(rec.fs_hz, Some(51200.0));
    let want: Vec<f64> = (0..100).map(|i| f64::from(i as f32 * 0.01 + 2.0)).collect();
    approx(&got, &want, 0.0);
}

#[test]
fn wav_empty_and_malformed() {
    let dir = tempfile::tempdir().unwrap();
    let p = wav_int(dir.path(), "e.wav", 16, 1, &[]);
    assert!(matches!(
        open(&p, &OpenOptions::default()).unwrap_err(),
        RecordingError::Empty { .. }
    ));
    // A forged data chunk length is caught at open, before any sizing from it.
    let frames: Vec<Vec<i32>> = (0..10).map(|i| vec![i]).collect();
    let mut b = std::fs::read(wav_int(dir.path(), "ok.wav", 16, 1, &frames)).unwrap();
    assert_eq!(&b[36..40], b"data");
    b[40..44].copy_from_slice(&0x7fff_fff0_u32.to_le_bytes());
    let p = write(dir.path(), "forged.wav", &b);
    let e = open(&p, &OpenOptions::default()).unwrap_err();
    assert!(matches!(e, RecordingError::Truncated { .. }), "{e}");
    let p = write(dir.path(), "z.wav", b"");
    assert!(matches!(
        open(&p, &OpenOptions::default()).unwrap_err(),
        RecordingError::Empty { .. }
    ));
    let p = write(dir.path(), "g.wav", &garbage(1, 3000));
    assert!(matches!(
        open(&p, &OpenOptions::default()).unwrap_err(),
        RecordingError::Malformed { .. } | RecordingError::Truncated { .. }
    ));
}

#[test]
fn wav_truncation_and_corruption() {
    let dir = tempfile::tempdir().unwrap();
    let frames: Vec<Vec<i32>> = (0..12).map(|i| vec![i * 100, -i * 100]).collect();
    for bits in [16, 24] {
        let p = wav_int(dir.path(), "w.wav", bits, 2, &frames);
        let bytes = std::fs::read(&p).unwrap();
        truncation_sweep("w.wav", &bytes, &OpenOptions::default());
        corruption_sweep("w.wav", &bytes, &OpenOptions::default());
    }
}
