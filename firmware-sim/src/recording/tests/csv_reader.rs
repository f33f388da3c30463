//! CSV reader: headers, time columns, separators, non-numeric cells, bad files.

use super::*;
use crate::recording::tests::sweeps::corruption_sweep;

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
fn csv_not_utf8_keeps_the_decoders_error_as_its_source() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "u.csv", b"1.0\n\xff\xfe\n");
    let e = try_read(&p, &opts(None, Some(1000.0))).unwrap_err();
    assert!(matches!(e, RecordingError::Malformed { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "malformed CSV file: line 2 is not valid UTF-8 text"
    );
    let cause = std::error::Error::source(&e).expect("the UTF-8 error");
    assert!(cause.is::<std::str::Utf8Error>(), "{cause}");
}
