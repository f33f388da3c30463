//! MAT reader: CWRU- and MFPT-like files in both byte orders, compressed or not, struct
//! fields and dotted names, the data-set defaults, bad files.

use super::mat_writer::{cwru_like, mfpt_like, W};
use super::npy_reader::f64s_le;
use super::*;
use crate::recording::tests::sweeps::{corruption_sweep, truncation_sweep};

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
/// its dots into struct fields. Both it and a real struct field must resolve.
#[test]
fn mat_variable_names_with_dots_are_selectable() {
    let dir = tempfile::tempdir().unwrap();
    let w = W { big: false };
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
/// which no lookup could find (every listed signal must be selectable): it is `.gs`.
#[test]
fn mat_struct_with_an_empty_name_lists_selectable_fields() {
    let dir = tempfile::tempdir().unwrap();
    let w = W { big: false };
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
    let w = W { big: false };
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
