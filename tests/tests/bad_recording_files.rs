//! The bad-input matrix of recording files: malformed WAV / CSV / NPY / MAT files (and an
//! unknown extension, a missing file) through the `firmware_sim` readers, one row each, every
//! row asserting the exact error variant; plus a good file of each format as a control.

use std::path::{Path, PathBuf};

use firmware_sim::recording::{Format, OpenOptions, RecordingError};

/// A fresh file in a per-test temporary directory.
fn temp_file(test: &str, name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "spallgauge-bad-input-{}-{test}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn open_err(path: &Path, fs_hz: Option<f64>) -> RecordingError {
    let opts = OpenOptions {
        signal: None,
        fs_hz,
    };
    match firmware_sim::read_all(path, &opts) {
        Ok((rec, x)) => panic!("{} opened: {rec:?}, {} samples", path.display(), x.len()),
        Err(e) => e,
    }
}

/// The error a malformed recording file must give: its variant, and the format (or the
/// cell) where the variant names one.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    Truncated(Format),
    Malformed(Format),
    Empty(Format),
    Unsupported(Format),
    NonNumeric {
        row: u64,
        col: usize,
        value: &'static str,
    },
    MissingSampleRate,
    InvalidSampleRate,
    WrongType,
    MissingVariable,
    UnknownFormat,
    Io,
}

impl Expect {
    fn matches(self, e: &RecordingError) -> bool {
        use RecordingError as E;
        match (self, e) {
            (Expect::Truncated(f), E::Truncated { format, .. })
            | (Expect::Malformed(f), E::Malformed { format, .. })
            | (Expect::Empty(f), E::Empty { format, .. })
            | (Expect::Unsupported(f), E::Unsupported { format, .. }) => *format == f,
            (
                Expect::NonNumeric { row, col, value },
                E::NonNumeric {
                    row: r,
                    col: c,
                    value: v,
                },
            ) => (row, col, value) == (*r, *c, v.as_str()),
            (Expect::MissingSampleRate, E::MissingSampleRate)
            | (Expect::InvalidSampleRate, E::InvalidSampleRate(_))
            | (Expect::WrongType, E::WrongType { .. })
            | (Expect::MissingVariable, E::MissingVariable { .. })
            | (Expect::UnknownFormat, E::UnknownFormat { .. })
            | (Expect::Io, E::Io { .. }) => true,
            _ => false,
        }
    }
}

/// The one body of every malformed-file row: write `bytes` as `file` in the test's own
/// folder, open it with the sample rate `fs_hz` (`None`: from the file), and require the
/// error `expect`.
fn assert_bad_file(
    test: &str,
    file: &str,
    bytes: impl AsRef<[u8]>,
    fs_hz: Option<f64>,
    expect: Expect,
) {
    let p = temp_file(test, file, bytes.as_ref());
    let e = open_err(&p, fs_hz);
    assert!(expect.matches(&e), "{test}: {e:?}, expected {expect:?}");
}

/// The malformed-file rows: `name: file, bytes, sample rate => expected error;`, one
/// `#[test]` each (named by the row, so a failure names it), all run by [`assert_bad_file`].
macro_rules! bad_files {
    ($($(#[$doc:meta])* $name:ident: $file:literal, $bytes:expr, $fs:expr => $expect:expr;)*) => {$(
        $(#[$doc])*
        #[test]
        fn $name() {
            assert_bad_file(stringify!($name), $file, $bytes, $fs, $expect);
        }
    )*};
}

fn wav_bytes(data: &[u8], declared_data_len: u32) -> Vec<u8> {
    let fmt = [
        1u16.to_le_bytes().as_slice(), // PCM
        &1u16.to_le_bytes(),           // mono
        &12_000u32.to_le_bytes(),      // rate
        &24_000u32.to_le_bytes(),      // byte rate
        &2u16.to_le_bytes(),           // block align
        &16u16.to_le_bytes(),          // bits
    ]
    .concat();
    let mut body = b"WAVEfmt ".to_vec();
    body.extend_from_slice(&(fmt.len() as u32).to_le_bytes());
    body.extend_from_slice(&fmt);
    body.extend_from_slice(b"data");
    body.extend_from_slice(&declared_data_len.to_le_bytes());
    body.extend_from_slice(data);
    let mut out = b"RIFF".to_vec();
    out.extend_from_slice(&(body.len() as u32).to_le_bytes());
    out.extend_from_slice(&body);
    out
}

/// A version 1.0 NPY file: magic, version, header length, then the header dict padded with
/// spaces and ended by a newline so that the data starts on a 64-byte boundary.
fn npy_bytes(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let width = (10 + dict.len() + 1).next_multiple_of(64) - 11;
    let header = format!("{dict:<width$}\n");
    [
        b"\x93NUMPY\x01\x00".as_slice(),
        &(header.len() as u16).to_le_bytes(),
        header.as_bytes(),
        data,
    ]
    .concat()
}

/// An NPY file whose header states a length (60 000 bytes) far beyond the file.
fn npy_with_long_header() -> Vec<u8> {
    let mut b = npy_bytes("<f4", "(1,)", &[0u8; 4]);
    b[8..10].copy_from_slice(&60_000u16.to_le_bytes());
    b
}

fn mat_header(endian: &[u8; 2]) -> Vec<u8> {
    let mut h = b"MATLAB 5.0 MAT-file, bad-input matrix".to_vec();
    h.resize(116, b' ');
    h.extend_from_slice(&[0u8; 8]);
    h.extend_from_slice(&0x0100u16.to_le_bytes());
    h.extend_from_slice(endian);
    h
}

/// A MAT v5 header and one `miMATRIX` element declaring 1 MB, of which 16 bytes follow.
fn mat_with_long_element() -> Vec<u8> {
    let mut b = mat_header(b"IM");
    b.extend_from_slice(&14u32.to_le_bytes()); // miMATRIX
    b.extend_from_slice(&1_000_000u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 16]);
    b
}

/// The header of a MAT v7.3 file (HDF5 inside), which the reader does not support.
fn mat_v73_header() -> Vec<u8> {
    let mut b = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5".to_vec();
    b.resize(116, b' ');
    b.extend_from_slice(&[0u8; 8]);
    b.extend_from_slice(&0x0200u16.to_le_bytes());
    b.extend_from_slice(b"IM");
    b
}

#[test]
fn wav_good_control() {
    let p = temp_file("wav_good", "ok.wav", &wav_bytes(&[0, 0, 0, 64, 0, 192], 6));
    let (rec, x) = firmware_sim::read_all(&p, &OpenOptions::default()).unwrap();
    assert_eq!(rec.fs_hz, Some(12_000.0));
    assert_eq!(x, vec![0.0, 0.5, -0.5]);
}

#[test]
fn npy_good_control() {
    let data: Vec<u8> = [1.0f32, 2.0, 3.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let p = temp_file("npy_good", "ok.npy", &npy_bytes("<f4", "(3,)", &data));
    let (_, x) = firmware_sim::read_all(
        &p,
        &OpenOptions {
            signal: None,
            fs_hz: Some(1000.0),
        },
    )
    .unwrap();
    assert_eq!(x, vec![1.0, 2.0, 3.0]);
    assert!(matches!(
        open_err(&p, None),
        RecordingError::MissingSampleRate
    ));
}

bad_files! {
    wav_data_chunk_longer_than_file:
        "long.wav", wav_bytes(&[0, 0, 0, 64], 4000), None => Expect::Truncated(Format::Wav);
    wav_not_riff:
        "garbage.wav", b"this is not a wave file at all", None => Expect::Malformed(Format::Wav);
    wav_zero_length: "empty.wav", b"", None => Expect::Empty(Format::Wav);
    wav_no_samples: "nodata.wav", wav_bytes(&[], 0), None => Expect::Empty(Format::Wav);
    /// Line 3 (1-based), column 1 (0-based).
    csv_non_numeric_cell:
        "x.csv", b"t,x\n0.0,1.0\n0.001,oops\n0.002,3\n", None
        => Expect::NonNumeric { row: 3, col: 1, value: "oops" };
    csv_header_only: "h.csv", b"time,accel\n# nothing\n\n", None => Expect::Empty(Format::Csv);
    csv_empty_file: "e.csv", b"", None => Expect::Empty(Format::Csv);
    csv_not_utf8: "u.csv", b"1.0\n\xff\xfe\n", Some(1000.0) => Expect::Malformed(Format::Csv);
    csv_time_column_not_increasing:
        "t.csv", b"t,x\n0,1\n0,2\n0,3\n", None => Expect::Malformed(Format::Csv);
    npy_bad_magic:
        "m.npy", b"\x93NUMPZ\x01\x00\x10\x00{}", Some(1000.0) => Expect::Malformed(Format::Npy);
    npy_shape_larger_than_data:
        "s.npy", npy_bytes("<f8", "(1000000,)", &[0u8; 16]), Some(1000.0)
        => Expect::Truncated(Format::Npy);
    npy_header_longer_than_file:
        "h.npy", npy_with_long_header(), Some(1000.0) => Expect::Truncated(Format::Npy);
    npy_unsupported_dtype:
        "c.npy", npy_bytes("<c16", "(1,)", &[0u8; 16]), Some(1000.0) => Expect::WrongType;
    npy_shape_overflow:
        "o.npy", npy_bytes("<f4", "(4294967296, 4294967296)", &[]), Some(1000.0)
        => Expect::Malformed(Format::Npy);
    mat_too_short_for_header: "s.mat", [b'M'; 50], None => Expect::Truncated(Format::Mat);
    mat_no_endian_indicator: "e.mat", mat_header(b"XX"), None => Expect::Malformed(Format::Mat);
    mat_element_longer_than_file:
        "l.mat", mat_with_long_element(), None => Expect::Truncated(Format::Mat);
    mat_v73_hdf5: "v.mat", mat_v73_header(), None => Expect::Unsupported(Format::Mat);
    mat_no_variables: "n.mat", mat_header(b"IM"), None => Expect::MissingVariable;
    unknown_extension: "x.flac", b"fLaC", None => Expect::UnknownFormat;
}

/// Without a rate in the file or the options, and with a rate that is not a number.
#[test]
fn csv_without_rate() {
    let test = "csv_without_rate";
    assert_bad_file(test, "r.csv", b"1\n2\n3\n", None, Expect::MissingSampleRate);
    assert_bad_file(
        test,
        "r.csv",
        b"1\n2\n3\n",
        Some(f64::NAN),
        Expect::InvalidSampleRate,
    );
}

#[test]
fn missing_file() {
    let p = std::env::temp_dir().join("spallgauge-no-such-dir/none.wav");
    let e = open_err(&p, None);
    assert!(Expect::Io.matches(&e), "{e:?}");
}

#[test]
fn mat_in_memory_parse_rejects_garbage() {
    use firmware_sim::recording::mat;
    assert!(matches!(mat::parse(&[]), Err(RecordingError::Empty { .. })));
    let mut b = mat_header(b"IM");
    b.extend_from_slice(&15u32.to_le_bytes()); // miCOMPRESSED
    b.extend_from_slice(&8u32.to_le_bytes());
    b.extend_from_slice(b"notzlib!");
    assert!(matches!(
        mat::parse(&b),
        Err(RecordingError::Malformed {
            format: Format::Mat,
            ..
        }) | Err(RecordingError::Truncated {
            format: Format::Mat,
            ..
        })
    ));
}

/// Regression (fuzz target `recordings`, timeout): a struct array with no fields and forged
/// dimensions 1x1677721600 would make `mat::parse` build 1.6e9 empty element lists (minutes,
/// tens of GB); it is refused as unsupported.
#[test]
fn mat_fieldless_struct_with_huge_dims_does_not_hang() {
    use firmware_sim::recording::mat;
    fn el(ty: u32, data: &[u8]) -> Vec<u8> {
        let mut v = ty.to_le_bytes().to_vec();
        v.extend_from_slice(&(data.len() as u32).to_le_bytes());
        v.extend_from_slice(data);
        v.resize(v.len().div_ceil(8) * 8, 0);
        v
    }
    let mut body = el(6, &[2, 0, 0, 0, 0, 0, 0, 0]); // array flags: mxSTRUCT_CLASS
    body.extend(el(5, &[1, 0, 0, 0, 0, 0, 0, 0x64])); // dims 1 x 0x64000000
    body.extend(el(1, b"bearing"));
    body.extend(el(5, &32i32.to_le_bytes())); // field name length 32
    body.extend(el(1, &[])); // no field names
    let mut b = mat_header(b"IM");
    b.extend(el(14, &body)); // miMATRIX
    let start = std::time::Instant::now();
    let r = mat::parse(&b);
    assert!(
        matches!(
            r,
            Err(RecordingError::Unsupported {
                format: Format::Mat,
                ..
            })
        ),
        "{r:?}"
    );
    assert!(start.elapsed().as_secs() < 2);
    let p = temp_file("mat_fieldless", "f.mat", &b);
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Unsupported {
            format: Format::Mat,
            ..
        }
    ));
    // A small field-less struct is still read (as a struct without signals).
    let mut small = el(6, &[2, 0, 0, 0, 0, 0, 0, 0]);
    small.extend(el(5, &[1, 0, 0, 0, 3, 0, 0, 0]));
    small.extend(el(1, b"s"));
    small.extend(el(5, &32i32.to_le_bytes()));
    small.extend(el(1, &[]));
    let mut b = mat_header(b"IM");
    b.extend(el(14, &small));
    let vars = mat::parse(&b).unwrap();
    assert_eq!(vars.len(), 1);
    assert_eq!(vars[0].dims, vec![1, 3]);
}
