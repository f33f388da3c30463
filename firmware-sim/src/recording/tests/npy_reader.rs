//! NPY reader: dtypes, 1-D and 2-D (C and Fortran order) arrays, columns, bad files.

use super::*;
use crate::recording::tests::sweeps::{corruption_sweep, truncation_sweep};

pub(super) fn npy_bytes(descr: &str, fortran: bool, shape: &[u64], data: &[u8]) -> Vec<u8> {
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

pub(super) fn f64s_le(v: &[f64]) -> Vec<u8> {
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

#[test]
fn npy_truncation_and_corruption() {
    let o = opts(Some("1"), Some(1.0));
    for fortran in [false, true] {
        let b = npy_bytes("<f4", fortran, &[5, 2], &[7_u8; 40]);
        truncation_sweep("a.npy", &b, &o);
        corruption_sweep("a.npy", &b, &o);
    }
}
