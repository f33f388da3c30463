//! Tests of the recording readers: fixtures are generated in a temp dir; the shared real
//! recordings are used where present.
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
use crate::manifest::{recording_or_skip, recordings_dir_or_skip, Manifest};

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
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 33) as u8
        })
        .collect()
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

// ---------------------------------------------------------------- WAV

fn wav_int(dir: &Path, name: &str, bits: u16, channels: u16, frames: &[Vec<i32>]) -> PathBuf {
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

// ---------------------------------------------------------------- CSV

#[test]
fn csv_header_with_time_column_gives_fs() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("time_s,accel_g,other\n");
    let n: i32 = 10_000; // longer than the look-ahead
    for i in 0..n {
        text += &format!("{},{},{}\n", i as f64 / 2000.0, (i % 17) as f64 * 0.5, -i);
    }
    let p = write(dir.path(), "t.csv", text.as_bytes());
    let mut r = open(&p, &OpenOptions::default()).unwrap();
    assert!((r.fs_hz() - 2000.0).abs() < 1e-6, "{}", r.fs_hz());
    assert_eq!(r.recording().signal_name, "accel_g");
    assert_eq!(r.recording().signals, vec!["accel_g", "other"]);
    assert_eq!(r.len_hint(), None);
    let want: Vec<f64> = (0..n).map(|i| f64::from(i % 17) * 0.5).collect();
    approx(&read_blocks(&mut r), &want, 0.0);

    for sel in ["other", "OTHER", "2"] {
        let (rec, got) = try_read(&p, &opts(Some(sel), None)).unwrap();
        assert_eq!(rec.signal_name, "other");
        assert_eq!(got.len(), n as usize);
        assert_eq!(got[5], -5.0);
    }
    let e = open(&p, &opts(Some("nope"), None)).unwrap_err();
    match &e {
        RecordingError::MissingVariable { available, .. } => {
            assert_eq!(available, &["time_s", "accel_g", "other"]);
        }
        _ => panic!("{e}"),
    }
}

#[test]
fn csv_short_file_with_time_column_and_semicolons() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "s.csv",
        b"\xef\xbb\xbf# a comment\r\nt;\"x\"\r\n0;1.5\r\n\r\n0.001;-2\r\n0.002;3e-1\r\n",
    );
    let (rec, got) = try_read(&p, &OpenOptions::default()).unwrap();
    assert!((rec.fs_hz.unwrap() - 1000.0).abs() < 1e-6);
    assert_eq!(rec.samples, Some(3));
    assert_eq!(rec.signal_name, "x");
    approx(&got, &[1.5, -2.0, 0.3], 1e-7);
}

#[test]
fn csv_without_header_needs_fs() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "n.csv", b"1,10\n2,20\n3,30\n");
    assert!(matches!(
        open(&p, &OpenOptions::default()).unwrap_err(),
        RecordingError::MissingSampleRate
    ));
    let (rec, got) = try_read(&p, &opts(None, Some(100.0))).unwrap();
    assert_eq!(rec.signal_name, "0");
    approx(&got, &[1.0, 2.0, 3.0], 0.0);
    let (_, got) = try_read(&p, &opts(Some("1"), Some(100.0))).unwrap();
    approx(&got, &[10.0, 20.0, 30.0], 0.0);
    // A single column, whitespace or nothing as delimiter.
    let p = write(dir.path(), "one.csv", b"0.5\n  -0.25 \n");
    let (_, got) = try_read(&p, &opts(None, Some(1.0))).unwrap();
    approx(&got, &[0.5, -0.25], 0.0);
    // Header without a time column: fs must be given.
    let p = write(dir.path(), "h.csv", b"a,b\n1,2\n");
    assert!(matches!(
        open(&p, &OpenOptions::default()).unwrap_err(),
        RecordingError::MissingSampleRate
    ));
}

#[test]
fn csv_non_numeric_cells_give_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "b.csv", b"t,x\n0,1\n0.1,2\n0.2,oops\n0.3,4\n");
    match open(&p, &OpenOptions::default()).unwrap_err() {
        RecordingError::NonNumeric { row, col, value } => {
            assert_eq!((row, col, value.as_str()), (4, 1, "oops"));
        }
        e => panic!("{e}"),
    }
    // Past the look-ahead, the error comes from read_block.
    let mut text = String::from("x,y\n");
    for i in 0..5000 {
        text += &format!("{i},0\n");
    }
    text += "1,,\n";
    text += "NaN,1\n";
    let p = write(dir.path(), "late.csv", text.as_bytes());
    let mut r = open(&p, &opts(None, Some(10.0))).unwrap();
    let e = r.read_to_end().unwrap_err();
    assert!(
        matches!(
            e,
            RecordingError::NonNumeric {
                row: 5003,
                col: 0,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("line 5003"), "{e}");
    // A row too short for the selected column.
    let p = write(dir.path(), "short.csv", b"a,b\n1,2\n3\n");
    let e = try_read(&p, &opts(Some("b"), Some(1.0))).unwrap_err();
    assert!(matches!(e, RecordingError::Malformed { .. }), "{e}");
    assert!(e.to_string().contains("line 3"), "{e}");
    // Time column that does not increase.
    let p = write(dir.path(), "dec.csv", b"t,x\n1,1\n0,2\n-1,3\n");
    let e = open(&p, &OpenOptions::default()).unwrap_err();
    assert!(matches!(e, RecordingError::Malformed { .. }), "{e}");
}

#[test]
fn csv_empty_and_garbage() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in [
        ("e.csv", &b""[..]),
        ("blank.csv", b"\n\n  \n# only a comment\n"),
        ("header.csv", b"t,x\n"),
    ] {
        let p = write(dir.path(), name, bytes);
        let e = open(&p, &opts(None, Some(1.0))).unwrap_err();
        assert!(matches!(e, RecordingError::Empty { .. }), "{name}: {e}");
    }
    for seed in 0..20 {
        let p = write(dir.path(), "g.csv", &garbage(seed, 2000));
        assert!(try_read(&p, &opts(None, Some(1.0))).is_err(), "seed {seed}");
    }
}

// ---------------------------------------------------------------- NPY

fn npy_bytes(descr: &str, fortran: bool, shape: &[u64], data: &[u8]) -> Vec<u8> {
    let shape_s = match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape_s}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

fn f64s_le(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

#[test]
fn npy_one_dimensional_types() {
    let dir = tempfile::tempdir().unwrap();
    let vals = [0.0, 1.5, -2.25, 1000.0, -32768.0];
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("<f8", f64s_le(&vals)),
        (">f8", vals.iter().flat_map(|x| x.to_be_bytes()).collect()),
        (
            "<f4",
            vals.iter()
                .flat_map(|&x| (x as f32).to_le_bytes())
                .collect(),
        ),
        (
            "<i2",
            [0_i16, 1, -2, 1000, -32768]
                .iter()
                .flat_map(|x| x.to_le_bytes())
                .collect(),
        ),
        (
            "<i4",
            [0_i32, 1, -2, 1000, -32768]
                .iter()
                .flat_map(|x| x.to_le_bytes())
                .collect(),
        ),
    ];
    for (descr, data) in cases {
        let p = write(dir.path(), "a.npy", &npy_bytes(descr, false, &[5], &data));
        assert!(matches!(
            open(&p, &OpenOptions::default()).unwrap_err(),
            RecordingError::MissingSampleRate
        ));
        let mut r = open(&p, &opts(None, Some(25600.0))).unwrap();
        assert_eq!(r.len_hint(), Some(5));
        assert_eq!(r.fs_hz(), 25600.0);
        let got = read_blocks(&mut r);
        let want: Vec<f64> = if descr.contains('i') {
            vec![0.0, 1.0, -2.0, 1000.0, -32768.0]
        } else {
            vals.to_vec()
        };
        approx(&got, &want, 0.0);
    }
}

#[test]
fn npy_two_dimensional_column_selection() {
    let dir = tempfile::tempdir().unwrap();
    // 4 rows x 3 columns, value = 10*row + col.
    let c_order: Vec<f64> = (0..4)
        .flat_map(|r| (0..3).map(move |c| f64::from(10 * r + c)))
        .collect();
    let f_order: Vec<f64> = (0..3)
        .flat_map(|c| (0..4).map(move |r| f64::from(10 * r + c)))
        .collect();
    for (fortran, data) in [(false, c_order), (true, f_order)] {
        let p = write(
            dir.path(),
            "m.npy",
            &npy_bytes("<f8", fortran, &[4, 3], &f64s_le(&data)),
        );
        for col in 0..3 {
            let (rec, got) = try_read(&p, &opts(Some(&col.to_string()), Some(1.0))).unwrap();
            assert_eq!(rec.samples, Some(4));
            assert_eq!(rec.signals, vec!["0", "1", "2"]);
            let want: Vec<f64> = (0..4).map(|r| f64::from(10 * r + col)).collect();
            approx(&got, &want, 0.0);
        }
        assert!(matches!(
            open(&p, &opts(Some("3"), Some(1.0))).unwrap_err(),
            RecordingError::MissingVariable { .. }
        ));
    }
    // (1, n) and (n, 1) are vectors.
    for shape in [[1_u64, 3], [3, 1]] {
        let p = write(
            dir.path(),
            "v.npy",
            &npy_bytes("<f8", false, &shape, &f64s_le(&[1.0, 2.0, 3.0])),
        );
        let (_, got) = try_read(&p, &opts(None, Some(1.0))).unwrap();
        approx(&got, &[1.0, 2.0, 3.0], 0.0);
    }
}

#[test]
fn npy_wrong_types_and_shapes() {
    let dir = tempfile::tempdir().unwrap();
    let o = opts(None, Some(1.0));
    let p = write(
        dir.path(),
        "u8.npy",
        &npy_bytes("|u1", false, &[3], &[1, 2, 3]),
    );
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::WrongType { .. }
    ));
    let p = write(
        dir.path(),
        "c.npy",
        &npy_bytes("<c16", false, &[1], &[0; 16]),
    );
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::WrongType { .. }
    ));
    let p = write(
        dir.path(),
        "3d.npy",
        &npy_bytes("<f8", false, &[2, 2, 2], &f64s_le(&[0.0; 8])),
    );
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::WrongType { .. }
    ));
    let p = write(dir.path(), "0.npy", &npy_bytes("<f8", false, &[0], &[]));
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Empty { .. }
    ));
    let p = write(dir.path(), "0d.npy", &npy_bytes("<f8", false, &[], &[0; 8]));
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::WrongType { .. }
    ));
    // A forged shape whose product overflows, and one far larger than the file.
    let p = write(
        dir.path(),
        "big.npy",
        &npy_bytes("<f8", false, &[1 << 40, 1 << 40], &[0; 8]),
    );
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Malformed { .. }
    ));
    // Regression (fuzzing, npyz panicked computing strides): a zero dimension makes the
    // total product 0 while the other dimensions' product overflows.
    for fortran in [false, true] {
        let p = write(
            dir.path(),
            "zero-big.npy",
            &npy_bytes("<f8", fortran, &[0, 1 << 40, 1 << 40], &[]),
        );
        assert!(matches!(
            open(&p, &o).unwrap_err(),
            RecordingError::Malformed { .. }
        ));
    }
    let p = write(
        dir.path(),
        "huge.npy",
        &npy_bytes("<f8", false, &[1 << 50], &[0; 8]),
    );
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Truncated { .. }
    ));
    // Structured dtypes are refused before the literal parser sees them.
    let mut b = npy_bytes("<f8", false, &[1], &[0; 8]);
    let s = String::from_utf8_lossy(&b).replace("'<f8'", "[('a', '<f8')]");
    b = s.into_bytes();
    let p = write(dir.path(), "rec.npy", &b);
    assert!(open(&p, &o).is_err());
    let p = write(dir.path(), "z.npy", b"");
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Empty { .. }
    ));
    let mut b = npy_bytes("<f8", false, &[1], &[0; 8]);
    b[6] = 9;
    let p = write(dir.path(), "v9.npy", &b);
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Unsupported { .. }
    ));
}

// ---------------------------------------------------------------- MAT

/// A tiny Level-5 MAT-file writer for fixtures.
mod matw {
    use std::io::Write;

    pub struct W {
        pub big: bool,
    }

    impl W {
        pub fn u32(&self, v: u32) -> [u8; 4] {
            if self.big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        }

        pub fn element(&self, ty: u32, data: &[u8]) -> Vec<u8> {
            let mut out = Vec::new();
            out.extend_from_slice(&self.u32(ty));
            out.extend_from_slice(&self.u32(data.len() as u32));
            out.extend_from_slice(data);
            while out.len() % 8 != 0 {
                out.push(0);
            }
            out
        }

        pub fn small(&self, ty: u32, data: &[u8]) -> Vec<u8> {
            assert!(data.len() <= 4);
            let mut out = self.u32(((data.len() as u32) << 16) | ty).to_vec();
            out.extend_from_slice(data);
            out.resize(8, 0);
            out
        }

        pub fn matrix(&self, class: u8, dims: &[i32], name: &str, body: &[u8]) -> Vec<u8> {
            let mut inner = self.element(6, &[self.u32(u32::from(class)), self.u32(0)].concat());
            let dims_b: Vec<u8> = dims.iter().flat_map(|&d| self.u32(d as u32)).collect();
            inner.extend(self.element(5, &dims_b));
            if !name.is_empty() && name.len() <= 4 {
                inner.extend(self.small(1, name.as_bytes()));
            } else {
                inner.extend(self.element(1, name.as_bytes()));
            }
            inner.extend_from_slice(body);
            self.element(14, &inner)
        }

        pub fn doubles(&self, name: &str, v: &[f64]) -> Vec<u8> {
            let data: Vec<u8> = v
                .iter()
                .flat_map(|x| {
                    if self.big {
                        x.to_be_bytes()
                    } else {
                        x.to_le_bytes()
                    }
                })
                .collect();
            self.matrix(6, &[v.len() as i32, 1], name, &self.element(9, &data))
        }

        /// A double scalar stored as miUINT16 (as MATLAB does for small integers).
        pub fn double_u16(&self, name: &str, v: u16) -> Vec<u8> {
            let b = if self.big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            };
            self.matrix(6, &[1, 1], name, &self.small(4, &b))
        }

        /// A double scalar stored as miUINT8.
        pub fn double_u8(&self, name: &str, v: u8) -> Vec<u8> {
            self.matrix(6, &[1, 1], name, &self.small(2, &[v]))
        }

        pub fn chars(&self, name: &str, s: &str) -> Vec<u8> {
            self.matrix(4, &[1, s.len() as i32], name, &self.small(16, s.as_bytes()))
        }

        pub fn structure(&self, name: &str, fields: &[(&str, Vec<u8>)]) -> Vec<u8> {
            let fnl = 8_usize;
            let mut body = self.small(5, &self.u32(fnl as u32));
            let mut names = Vec::new();
            for (f, _) in fields {
                let mut n = f.as_bytes().to_vec();
                n.resize(fnl, 0);
                names.extend(n);
            }
            body.extend(self.element(1, &names));
            for (_, m) in fields {
                body.extend_from_slice(m);
            }
            self.matrix(2, &[1, 1], name, &body)
        }

        pub fn file(&self, vars: &[Vec<u8>], compress: bool) -> Vec<u8> {
            let mut text = b"MATLAB 5.0 MAT-file, Platform: test, Created on: today".to_vec();
            text.resize(116, b' ');
            text.extend_from_slice(&[0; 8]);
            if self.big {
                text.extend_from_slice(&[0x01, 0x00]);
                text.extend_from_slice(b"MI");
            } else {
                text.extend_from_slice(&[0x00, 0x01]);
                text.extend_from_slice(b"IM");
            }
            for v in vars {
                if compress {
                    let mut z =
                        flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
                    z.write_all(v).unwrap();
                    let z = z.finish().unwrap();
                    text.extend_from_slice(&self.u32(15));
                    text.extend_from_slice(&self.u32(z.len() as u32));
                    text.extend_from_slice(&z);
                } else {
                    text.extend_from_slice(v);
                }
            }
            text
        }
    }
}

fn cwru_like(big: bool, compress: bool) -> Vec<u8> {
    let w = matw::W { big };
    let de: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.01 - 0.2).collect();
    let fe: Vec<f64> = (0..50).map(|i| -f64::from(i)).collect();
    w.file(
        &[
            w.doubles("X099_DE_time", &de),
            w.doubles("X099_FE_time", &fe),
            w.double_u16("X099RPM", 1796),
        ],
        compress,
    )
}

fn mfpt_like(big: bool, compress: bool) -> Vec<u8> {
    let w = matw::W { big };
    let gs: Vec<f64> = (0..40).map(|i| f64::from(i).sin()).collect();
    let s = w.structure(
        "bearing",
        &[
            ("rate", w.double_u8("", 25)),
            ("load", w.chars("", "150")),
            ("gs", w.doubles("", &gs)),
            ("sr", w.double_u16("", 48828)),
        ],
    );
    w.file(&[s, w.doubles("BPFO", &[81.125])], compress)
}

#[test]
fn mat_cwru_like_variables() {
    let dir = tempfile::tempdir().unwrap();
    for (big, compress) in [(false, false), (true, false), (false, true), (true, true)] {
        let p = write(dir.path(), "c.mat", &cwru_like(big, compress));
        assert!(matches!(
            open(&p, &OpenOptions::default()).unwrap_err(),
            RecordingError::MissingSampleRate
        ));
        let mut r = open(&p, &opts(None, Some(12000.0))).unwrap();
        let rec = r.recording().clone();
        assert_eq!(rec.signal_name, "X099_DE_time");
        assert_eq!(rec.samples, Some(50));
        assert_eq!(rec.signals, vec!["X099_DE_time", "X099_FE_time"]);
        assert!((rec.shaft_hz.unwrap() - 1796.0 / 60.0).abs() < 1e-12);
        assert_eq!(rec.radial_load_n, None);
        let want: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.01 - 0.2).collect();
        approx(&read_blocks(&mut r), &want, 1e-7);

        let (rec, got) = try_read(&p, &opts(Some("X099_FE_time"), Some(1.0))).unwrap();
        assert_eq!(rec.signal_name, "X099_FE_time");
        assert_eq!(got[49], -49.0);

        match open(&p, &opts(Some("X100_DE_time"), Some(1.0))).unwrap_err() {
            RecordingError::MissingVariable { available, .. } => {
                assert_eq!(available, vec!["X099_DE_time", "X099_FE_time"]);
            }
            e => panic!("{e}"),
        }
        let e = open(&p, &opts(Some("X099RPM"), Some(1.0))).unwrap_err();
        assert!(matches!(e, RecordingError::WrongType { .. }), "{e}");
        assert!(e.to_string().contains("double 1x1"), "{e}");
    }
}

#[test]
fn mat_struct_fields_mfpt_like() {
    let dir = tempfile::tempdir().unwrap();
    for (big, compress) in [(false, true), (true, false)] {
        let p = write(dir.path(), "m.mat", &mfpt_like(big, compress));
        let mut r = open(&p, &OpenOptions::default()).unwrap();
        let rec = r.recording().clone();
        assert_eq!(rec.signal_name, "bearing.gs");
        assert_eq!(rec.fs_hz, Some(48828.0));
        assert_eq!(rec.file_fs_hz, Some(48828.0));
        assert_eq!(rec.shaft_hz, Some(25.0));
        assert!((rec.radial_load_n.unwrap() - 150.0 * 4.448222).abs() < 1e-9);
        assert_eq!(rec.signals, vec!["bearing.gs"]);
        let want: Vec<f64> = (0..40).map(|i| f64::from(i).sin()).collect();
        approx(&read_blocks(&mut r), &want, 1e-7);

        let e = open(&p, &opts(Some("bearing"), None)).unwrap_err();
        assert!(matches!(e, RecordingError::WrongType { .. }), "{e}");
        let e = open(&p, &opts(Some("bearing.load"), None)).unwrap_err();
        assert!(matches!(e, RecordingError::WrongType { .. }), "{e}");
        let e = open(&p, &opts(Some("bearing.nope"), None)).unwrap_err();
        assert!(matches!(e, RecordingError::MissingVariable { .. }), "{e}");
    }
    let vars = mat::parse(&mfpt_like(false, true)).unwrap();
    assert_eq!(vars.len(), 2);
    assert_eq!(vars[0].describe(), "struct 1x1");
    assert_eq!(
        vars[0].field("load").unwrap().data,
        mat::MatData::Char("150".into())
    );
    assert_eq!(vars[1].scalar(), Some(81.125));
}

/// Regression (noticed while fuzzing the readers): a variable whose name contains a dot
/// was listed by its name but could not be selected, because the lookup split every name at
/// its dots into struct fields. Both it and a real struct field now resolve.
#[test]
fn mat_variable_names_with_dots_are_selectable() {
    let dir = tempfile::tempdir().unwrap();
    let w = matw::W { big: false };
    let dotted: Vec<f64> = (0..30).map(f64::from).collect();
    let field: Vec<f64> = (0..30).map(|i| -f64::from(i)).collect();
    let bytes = w.file(
        &[
            w.doubles("a.b", &dotted),
            w.structure("a", &[("c", w.doubles("", &field))]),
        ],
        false,
    );
    let p = write(dir.path(), "dots.mat", &bytes);
    let mut r = open(&p, &opts(Some("a.b"), Some(1000.0))).unwrap();
    assert_eq!(r.recording().signals, vec!["a.b", "a.c"]);
    approx(&read_blocks(&mut r), &dotted, 1e-9);
    let mut r = open(&p, &opts(Some("a.c"), Some(1000.0))).unwrap();
    approx(&read_blocks(&mut r), &field, 1e-9);
    let e = open(&p, &opts(Some("a.d"), Some(1000.0))).unwrap_err();
    assert!(matches!(e, RecordingError::MissingVariable { .. }), "{e}");
}

/// Regression (fuzzing): a struct whose own name is empty listed its field `gs` as `gs`,
/// which no lookup could find (every listed signal must be selectable). It is `.gs` now.
#[test]
fn mat_struct_with_an_empty_name_lists_selectable_fields() {
    let dir = tempfile::tempdir().unwrap();
    let w = matw::W { big: false };
    let gs: Vec<f64> = (0..30).map(|i| f64::from(i).cos()).collect();
    let bytes = w.file(&[w.structure("", &[("gs", w.doubles("", &gs))])], false);
    let vars = mat::parse(&bytes).unwrap();
    let names = mat::signal_names(&vars);
    assert_eq!(names, vec![".gs"]);
    for n in &names {
        assert!(mat::lookup(&vars, n).is_some(), "{n}");
    }
    let p = write(dir.path(), "empty.mat", &bytes);
    let mut r = open(&p, &opts(Some(".gs"), Some(1000.0))).unwrap();
    approx(&read_blocks(&mut r), &gs, 1e-7);
}

#[test]
fn mat_rejects_other_files() {
    let dir = tempfile::tempdir().unwrap();
    let o = opts(None, Some(1.0));
    let p = write(dir.path(), "z.mat", b"");
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Empty { .. }
    ));
    let p = write(dir.path(), "short.mat", b"MATLAB 5.0 MAT-file");
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Truncated { .. }
    ));
    // v7.3 (HDF5).
    let mut b = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5 schema 1.00 .".to_vec();
    b.resize(1024, 0);
    let p = write(dir.path(), "h5.mat", &b);
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Unsupported { .. }
    ));
    // MAT v4 / garbage: no endian indicator.
    let p = write(dir.path(), "g.mat", &garbage(7, 4096));
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Malformed { .. }
    ));
    // A header and nothing else: no variables.
    let w = matw::W { big: false };
    let p = write(dir.path(), "none.mat", &w.file(&[], false));
    match open(&p, &o).unwrap_err() {
        RecordingError::MissingVariable { available, .. } => assert!(available.is_empty()),
        e => panic!("{e}"),
    }
    // A valid header followed by garbage.
    let mut b = w.file(&[], false);
    b.extend(garbage(3, 4000));
    let p = write(dir.path(), "hg.mat", &b);
    assert!(open(&p, &o).is_err());
    // Complex data is refused as a signal.
    let inner = [
        w.element(9, &f64s_le(&[1.0, 2.0])),
        w.element(9, &f64s_le(&[0.0, 1.0])),
    ]
    .concat();
    let mut m = w.matrix(6, &[2, 1], "z", &inner);
    // Set the complex flag in the array flags (byte 2 of the flags word, LE).
    m[8 + 8 + 1] = 0x08;
    let p = write(dir.path(), "cx.mat", &w.file(&[m], false));
    let e = open(&p, &opts(Some("z"), Some(1.0))).unwrap_err();
    assert!(e.to_string().contains("complex"), "{e}");
    // Element count that does not match the dimensions.
    let m = w.matrix(6, &[3, 1], "y", &w.element(9, &f64s_le(&[1.0, 2.0])));
    let p = write(dir.path(), "n.mat", &w.file(&[m], false));
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Malformed { .. }
    ));
    // A forged huge size in the first tag.
    let mut b = cwru_like(false, false);
    b[132..136].copy_from_slice(&u32::MAX.to_le_bytes());
    let p = write(dir.path(), "f.mat", &b);
    assert!(matches!(
        open(&p, &o).unwrap_err(),
        RecordingError::Truncated { .. }
    ));
    // A struct claiming 2^31 x 2^31 elements.
    let s = w.matrix(
        2,
        &[i32::MAX, i32::MAX],
        "s",
        &[w.small(5, &w.u32(8)), w.element(1, b"a\0\0\0\0\0\0\0")].concat(),
    );
    let p = write(dir.path(), "s.mat", &w.file(&[s], true));
    assert!(open(&p, &o).is_err());
}

// ------------------------------------------------- truncation and corruption sweeps

/// Every truncation of a valid file gives an error or (cut inside trailing padding only)
/// exactly the original samples; never a panic or different data.
fn truncation_sweep(name: &str, bytes: &[u8], o: &OpenOptions) {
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
fn corruption_sweep(name: &str, bytes: &[u8], o: &OpenOptions) {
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

#[test]
fn npy_truncation_and_corruption() {
    let o = opts(Some("1"), Some(1.0));
    for fortran in [false, true] {
        let b = npy_bytes("<f4", fortran, &[5, 2], &[7_u8; 40]);
        truncation_sweep("a.npy", &b, &o);
        corruption_sweep("a.npy", &b, &o);
    }
}

#[test]
fn mat_truncation_and_corruption() {
    for (big, compress) in [(false, false), (true, true), (false, true)] {
        let b = cwru_like(big, compress);
        truncation_sweep("c.mat", &b, &opts(None, Some(1.0)));
        corruption_sweep("c.mat", &b, &opts(None, Some(1.0)));
        let b = mfpt_like(big, compress);
        truncation_sweep("m.mat", &b, &OpenOptions::default());
        corruption_sweep("m.mat", &b, &OpenOptions::default());
    }
}

#[test]
fn csv_truncation_and_corruption_do_not_panic() {
    let dir = tempfile::tempdir().unwrap();
    let b = b"t,x,y\n0,1,2\n0.5,\"3\",4\n1.0,5,6\n".to_vec();
    for len in 0..b.len() {
        let _ = try_read(
            &write(dir.path(), "c.csv", &b[..len]),
            &OpenOptions::default(),
        );
    }
    corruption_sweep("c.csv", &b, &OpenOptions::default());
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

// ---------------------------------------------------------------- real recordings

fn shared(test: &str, rel: &str) -> Option<PathBuf> {
    recording_or_skip(test, rel)
}

#[test]
fn real_cwru_file() {
    let Some(p) = shared("real_cwru_file", "cwru/12k_Drive_End_OR021@6_0_234.mat") else {
        return;
    };
    let e = open(&p, &OpenOptions::default()).unwrap_err();
    assert!(matches!(e, RecordingError::MissingSampleRate), "{e}");
    let mut r = open(&p, &opts(None, Some(12000.0))).unwrap();
    let rec = r.recording().clone();
    assert_eq!(rec.signal_name, "X234_DE_time");
    assert_eq!(rec.samples, Some(122_426));
    assert_eq!(
        rec.signals,
        vec!["X234_DE_time", "X234_FE_time", "X234_BA_time"]
    );
    assert!((rec.shaft_hz.unwrap() - 1796.0 / 60.0).abs() < 1e-9);
    assert_eq!(rec.file_fs_hz, None);
    let got = read_blocks(&mut r);
    assert_eq!(got.len(), 122_426);
    approx(
        &got[..3],
        &[
            0.104_364_570_858_283_42,
            0.017_461_776_447_105_788,
            0.116_547_205_588_822_35,
        ],
        1e-7,
    );
    approx(&got[122_425..], &[-0.586_390_818_363_273_4], 1e-7);
}

#[test]
fn real_mfpt_file() {
    let Some(p) = shared("real_mfpt_file", "mfpt/OuterRaceFault_vload_1.mat") else {
        return;
    };
    let mut r = open(&p, &OpenOptions::default()).unwrap();
    let rec = r.recording().clone();
    assert_eq!(rec.signal_name, "bearing.gs");
    assert_eq!(rec.samples, Some(146_484));
    assert_eq!(rec.fs_hz, Some(48828.0));
    assert_eq!(rec.shaft_hz, Some(25.0));
    assert!((rec.radial_load_n.unwrap() - 25.0 * 4.448222).abs() < 1e-9);
    assert_eq!(rec.signals, vec!["bearing.gs"]);
    let got = read_blocks(&mut r);
    assert_eq!(got.len(), 146_484);
    approx(&got[..3], &[-0.069_896_86, 1.184_481, 1.568_139], 1e-6);
    approx(&got[146_483..], &[0.053_296_36], 1e-7);
    let vars = mat::parse(&std::fs::read(&p).unwrap()).unwrap();
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["bearing", "FTF", "BPFO", "BPFI", "BSF"]);
}

#[test]
fn every_manifest_row_reads_as_described() {
    let Some(dir) = recordings_dir_or_skip("every_manifest_row_reads_as_described") else {
        return;
    };
    let m = Manifest::read(dir.join("manifest.csv")).unwrap();
    assert_eq!(m.rows.len(), 45);
    let mut speeds = [0_usize; 3]; // CWRU rpm variable, MFPT bearing.rate, HIT-SM none
    for row in &m.rows {
        let path = m.file(row);
        let mut r = open(&path, &row.open_options()).unwrap();
        let rec = r.recording().clone();
        let what = row.path.display();
        assert_eq!(rec.samples, Some(row.samples), "{what}");
        assert_eq!(rec.fs_hz, Some(row.fs_hz), "{what}");
        // The file's stored speed, where it stores one, agrees with the manifest's shaft_rpm:
        // CWRU in its `X###RPM` variable, MFPT in `bearing.rate`; HIT-SM files store none
        // (the speed is in the file name and the manifest only).
        let agrees = |shaft: f64| {
            assert!(
                (shaft * 60.0 - row.shaft_rpm).abs() < 0.5,
                "{what}: file says {shaft} Hz, manifest {} rpm",
                row.shaft_rpm
            );
        };
        match row.dataset.as_str() {
            "CWRU" => {
                let var = row.rpm_variable.as_deref().unwrap();
                let vars = mat::parse(&std::fs::read(&path).unwrap()).unwrap();
                assert!(vars.iter().any(|v| v.name == var), "{what}: no {var}");
                agrees(rec.shaft_hz.unwrap_or_else(|| panic!("{what}: no {var}")));
                speeds[0] += 1;
            }
            "MFPT" => {
                assert_eq!(row.signal_variable, "bearing.gs", "{what}");
                agrees(
                    rec.shaft_hz
                        .unwrap_or_else(|| panic!("{what}: no bearing.rate")),
                );
                speeds[1] += 1;
            }
            "HIT-SM" => {
                assert_eq!(row.rpm_variable, None, "{what}");
                assert_eq!(rec.shaft_hz, None, "{what}: HIT-SM files store no speed");
                assert_eq!(rec.radial_load_n, None, "{what}");
                speeds[2] += 1;
            }
            other => panic!("{what}: unexpected dataset {other:?}"),
        }
        if let (Some(a), Some(b)) = (rec.radial_load_n, row.radial_load_n) {
            assert!((a - b).abs() < 1.0, "{what}: load {a} N vs {b} N");
        }
        if let Some(fs) = rec.file_fs_hz {
            assert_eq!(fs, row.fs_hz, "{what}");
        }
        // The default choice is the manifest's signal.
        let d = open(&path, &opts(None, Some(row.fs_hz))).unwrap();
        assert_eq!(d.recording().signal_name, row.signal_variable, "{what}");
        let samples = r.read_to_end().unwrap();
        assert_eq!(samples.len() as u64, row.samples, "{what}");
        assert!(samples.iter().all(|v| v.is_finite()), "{what}");
    }
    assert_eq!(speeds, [14, 10, 21]);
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
