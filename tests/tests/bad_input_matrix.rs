//! The bad-input matrix: one test per row, each asserting the exact status or error variant.
//!
//! Rows: damaged tables (truncated, bit-flipped, wrong magic / version, wrong bearing);
//! bad signals (NaN, infinity, all zero, clipped, DC offset, very short); sample rates too
//! low for the band; load and speed outside the table; a speed change mid-recording; and
//! malformed WAV / CSV / NPY / MAT files through the `firmware_sim` readers.

use std::path::PathBuf;

use estimator_core::estimator::{
    BandSelect, Config, ConfigError, Estimator, FaultSelect, InputProblem, Status,
};
use estimator_core::table::{FaultKind, LookupError, Table, TableError};
use estimator_core::testing::{DualImpulseTrain, Noise};
use firmware_sim::recording::{Format, OpenOptions, RecordingError};

const FS: f32 = 20_000.0;
const NU1007: &[u8] = include_bytes!("../../tables/NU1007.tbl");

fn table() -> Table<'static> {
    Table::from_bytes(NU1007).unwrap()
}

/// Dual impulses (the kit's default NU1007 ring, 2.8 kHz, τ = 0.2 ms) at the outer-race
/// rate for `speed_hz`, interval of an outer spall of `size_m` at `load_n` from the table,
/// plus white noise; `start_s` offsets the time base. The exit impact is the stronger of
/// the two, as in the model (MODEL.md §6) and on real rigs: the entry 0.8 of it.
fn outer_train(seconds: f64, speed_hz: f64, load_n: f64, size_m: f64, start_s: f64) -> Vec<f32> {
    let t = table();
    let interval = t
        .interval_s(FaultKind::Outer, load_n, speed_hz, size_m)
        .unwrap();
    let period = 1.0 / t.geometry().frequencies(speed_hz).bpfo_hz;
    let train = DualImpulseTrain {
        entry_amp: 0.8,
        exit_amp: 1.0,
        noise: Noise::Uniform(0.03),
        seed: 7,
        start_s,
        ..DualImpulseTrain::new(f64::from(FS), period, interval)
    };
    train
        .samples()
        .take((seconds * f64::from(FS)) as usize)
        .collect()
}

fn config(speed_hz: f32, load_n: f32) -> Config {
    let mut c = Config::new(FS, speed_hz, load_n);
    c.band = BandSelect::Fixed {
        low_hz: 2000.0,
        high_hz: 4000.0,
    };
    c.fault = FaultSelect::Outer;
    c
}

fn try_new(cfg: Config) -> Result<Estimator<'static>, ConfigError> {
    Estimator::new(cfg, table())
}

fn estimator(cfg: Config) -> Estimator<'static> {
    try_new(cfg).unwrap()
}

// ---------------------------------------------------------------------------------------
// Tables
// ---------------------------------------------------------------------------------------

#[test]
fn table_truncated() {
    assert_eq!(
        Table::from_bytes(&NU1007[..NU1007.len() - 1]).unwrap_err(),
        TableError::Truncated
    );
    assert_eq!(
        Table::from_bytes(&NU1007[..3]).unwrap_err(),
        TableError::Truncated
    );
    assert_eq!(
        Table::from_bytes(&NU1007[..8]).unwrap_err(),
        TableError::Truncated
    );
    assert_eq!(Table::from_bytes(&[]).unwrap_err(), TableError::Truncated);
}

#[test]
fn table_bit_flipped() {
    let mut b = NU1007.to_vec();
    b[NU1007.len() / 2] ^= 0x04;
    assert!(matches!(
        Table::from_bytes(&b),
        Err(TableError::CrcMismatch { .. })
    ));
}

#[test]
fn table_bad_magic() {
    let mut b = NU1007.to_vec();
    b[0] = b'X';
    assert_eq!(Table::from_bytes(&b).unwrap_err(), TableError::BadMagic);
}

#[test]
fn table_wrong_version() {
    let mut b = NU1007.to_vec();
    b[4..6].copy_from_slice(&2u16.to_le_bytes());
    assert_eq!(
        Table::from_bytes(&b).unwrap_err(),
        TableError::UnsupportedVersion { found: 2 }
    );
}

#[test]
fn table_wrong_bearing() {
    let t = table();
    let hash = t.definition_hash();
    assert_eq!(t.check_bearing("NU1007", hash), Ok(()));
    assert_eq!(
        t.check_bearing("6205", hash),
        Err(TableError::BearingMismatch)
    );
    assert_eq!(
        t.check_bearing("NU1007", hash ^ 1),
        Err(TableError::BearingMismatch)
    );
    let other = Table::from_bytes(include_bytes!("../../tables/6205.tbl")).unwrap();
    assert_eq!(
        other.check_bearing("NU1007", hash),
        Err(TableError::BearingMismatch)
    );
}

// ---------------------------------------------------------------------------------------
// Signals
// ---------------------------------------------------------------------------------------

#[test]
fn baseline_outer_fault_is_measured() {
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&outer_train(1.0, 4.0, 1000.0, 0.8e-3, 0.0));
    let est = e.estimate();
    assert_eq!(est.status, Status::Ok, "{est:?}");
    let size = f64::from(est.size_m.unwrap());
    assert!((size - 0.8e-3).abs() < 0.05e-3, "{est:?}");
}

#[test]
fn signal_all_nan() {
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&vec![f32::NAN; 20_000]);
    let est = e.estimate();
    assert_eq!(est.status, Status::InputProblem(InputProblem::NonFinite));
    assert_eq!(est.counters.nonfinite_samples, 20_000);
    assert_eq!(est.size_m, None);
}

#[test]
fn signal_infinity() {
    let mut e = estimator(config(4.0, 1000.0));
    let mut x = outer_train(0.5, 4.0, 1000.0, 0.8e-3, 0.0);
    for v in x.iter_mut().step_by(50) {
        *v = f32::INFINITY; // 2 %: above the 1 % limit
    }
    e.process(&x);
    assert_eq!(
        e.estimate().status,
        Status::InputProblem(InputProblem::NonFinite)
    );
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&[f32::NEG_INFINITY; 100]);
    assert_eq!(
        e.estimate().status,
        Status::InputProblem(InputProblem::NonFinite)
    );
}

#[test]
fn signal_rare_nan_is_skipped() {
    // Below 1 % of non-finite samples the estimate still works.
    let mut e = estimator(config(4.0, 1000.0));
    let mut x = outer_train(1.0, 4.0, 1000.0, 0.8e-3, 0.0);
    for v in x.iter_mut().step_by(1000) {
        *v = f32::NAN;
    }
    e.process(&x);
    let est = e.estimate();
    assert_eq!(est.status, Status::Ok, "{est:?}");
    assert_eq!(est.counters.nonfinite_samples, 20);
}

#[test]
fn signal_all_zero() {
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&vec![0.0; 40_000]);
    let est = e.estimate();
    // A dead sensor is an input problem, not a healthy bearing.
    assert_eq!(
        est.status,
        Status::InputProblem(InputProblem::Silent),
        "{est:?}"
    );
    assert_eq!(est.counters.pulses, 0);
    assert_eq!(est.size_m, None);
    // Also with the fault kind decided from the spectrum.
    let mut cfg = config(4.0, 1000.0);
    cfg.fault = FaultSelect::Auto;
    let mut e = estimator(cfg);
    e.process(&vec![0.0; 40_000]);
    let est = e.estimate();
    assert_eq!(
        est.status,
        Status::InputProblem(InputProblem::Silent),
        "{est:?}"
    );
    assert_eq!(est.size_m, None);
    // Under the 0.5 s limit it is still measuring.
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&vec![0.0; 8_000]);
    assert_eq!(e.estimate().status, Status::Measuring);
}

#[test]
fn signal_clipped() {
    let mut cfg = config(4.0, 1000.0);
    cfg.clip_level = Some(1.0);
    let mut e = estimator(cfg);
    // Gain 100 into an ADC with a ±1 range: the noise floor alone saturates it often.
    let x: Vec<f32> = outer_train(1.0, 4.0, 1000.0, 0.8e-3, 0.0)
        .into_iter()
        .map(|v| (100.0 * v).clamp(-1.0, 1.0))
        .collect();
    e.process(&x);
    let est = e.estimate();
    assert_eq!(
        est.status,
        Status::InputProblem(InputProblem::Clipping),
        "{est:?}"
    );
    assert!(est.counters.clipped_samples > 200);
}

#[test]
fn signal_dc_offset() {
    // A large DC offset is removed by the band-pass: same size as without it.
    let mut e = estimator(config(4.0, 1000.0));
    let x: Vec<f32> = outer_train(1.2, 4.0, 1000.0, 0.8e-3, 0.0)
        .into_iter()
        .map(|v| v + 5.0)
        .collect();
    e.process(&x);
    let est = e.estimate();
    assert_eq!(est.status, Status::Ok, "{est:?}");
    let size = f64::from(est.size_m.unwrap());
    assert!((size - 0.8e-3).abs() < 0.05e-3, "{est:?}");
}

#[test]
fn signal_very_short() {
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&outer_train(0.001, 4.0, 1000.0, 0.8e-3, 0.0));
    let est = e.estimate();
    assert_eq!(est.status, Status::Measuring);
    assert_eq!(est.counters.samples, 20);
    assert_eq!(est.size_m, None);
    let e = estimator(config(4.0, 1000.0));
    assert_eq!(e.estimate().status, Status::Measuring);
}

// ---------------------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------------------

#[test]
fn sample_rate_too_low_for_the_band() {
    // Automatic band selection needs 0.45·fs above 2 kHz.
    let cfg = Config::new(4000.0, 4.0, 1000.0);
    assert_eq!(try_new(cfg).unwrap_err(), ConfigError::SampleRateTooLow);
    // A fixed band above Nyquist cannot be designed.
    let mut cfg = config(4.0, 1000.0);
    cfg.fs_hz = 6000.0;
    assert!(matches!(try_new(cfg), Err(ConfigError::BadBand(_))));
    // Non-positive or non-finite rates.
    for fs in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let mut cfg = config(4.0, 1000.0);
        cfg.fs_hz = fs;
        assert_eq!(
            try_new(cfg).unwrap_err(),
            ConfigError::BadSampleRate,
            "{fs}"
        );
    }
}

#[test]
fn sample_rate_too_low_for_the_fault_harmonics() {
    // Fixed band inside Nyquist, but far too slow a rate for the envelope spectrum.
    let mut cfg = Config::new(100.0, 4.0, 1000.0);
    cfg.band = BandSelect::Fixed {
        low_hz: 10.0,
        high_hz: 40.0,
    };
    assert_eq!(try_new(cfg).unwrap_err(), ConfigError::SampleRateTooLow);
}

#[test]
fn load_outside_table() {
    let t = table();
    let top = t.load_axis_n().last().unwrap() as f32;
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&outer_train(1.0, 4.0, 1000.0, 0.8e-3, 0.0));
    assert_eq!(e.estimate().status, Status::Ok);
    e.set_load_n(top * 1.5).unwrap();
    let est = e.estimate();
    assert_eq!(est.status, Status::OutsideTable, "{est:?}");
    assert_eq!(est.size_m, None);
    assert_eq!(e.set_load_n(-1.0), Err(ConfigError::BadLoad));
    assert_eq!(e.set_load_n(f32::NAN), Err(ConfigError::BadLoad));
    assert_eq!(e.config().load_n, top * 1.5);
}

#[test]
fn speed_outside_table() {
    let t = table();
    let (lo, hi) = (
        t.speed_axis_hz().first().unwrap(),
        t.speed_axis_hz().last().unwrap(),
    );
    for speed in [lo * 0.5, hi * 1.5] {
        let mut e = estimator(config(speed as f32, 1000.0));
        // The true interval is not in the table either, so use the nearest speed's.
        let inside = speed.clamp(lo, hi);
        let x = outer_train(2.0, inside, 1000.0, 0.8e-3, 0.0);
        e.process(&x);
        let est = e.estimate();
        // Said as soon as the kind is known, naming the axis and the value, whatever the
        // pulses show (it used to wait for 8 intervals, and read `unpaired` where the
        // captures could not pair at the wrong speed).
        assert_eq!(est.status, Status::OutsideTable, "{speed} Hz: {est:?}");
        assert!(
            matches!(est.lookup_error, Some(LookupError::SpeedOutOfRange { speed_hz, .. }) if speed_hz == speed),
            "{speed} Hz: {est:?}"
        );
        assert_eq!(est.size_m, None);
    }
    let mut e = estimator(config(4.0, 1000.0));
    for bad in [0.0, -4.0, f32::NAN, f32::INFINITY] {
        assert_eq!(e.set_speed_hz(bad), Err(ConfigError::BadSpeed));
    }
    assert_eq!(e.config().shaft_hz, 4.0);
}

#[test]
fn speed_changes_mid_recording() {
    // 1 s at 4 Hz, then the shaft speeds up to 6 Hz and the caller says so.
    let size = 0.8e-3;
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&outer_train(1.0, 4.0, 1000.0, size, 0.0));
    let before = e.estimate();
    assert_eq!(before.status, Status::Ok, "{before:?}");
    e.set_speed_hz(6.0).unwrap();
    e.process(&outer_train(1.0, 6.0, 1000.0, size, 1.0));
    let after = e.estimate();
    // The history is kept speed-normalised, so the estimate stays right (within 50 µm) with
    // status Ok, rather than merely saying that it is unsure.
    assert_eq!(after.status, Status::Ok, "{after:?}");
    let s = f64::from(after.size_m.unwrap());
    assert!((s - size).abs() < 0.05e-3, "{after:?}");
    // The median interval is reported at the new speed.
    let t6 = table()
        .interval_s(FaultKind::Outer, 1000.0, 6.0, size)
        .unwrap();
    let t = f64::from(after.interval_s.unwrap());
    assert!((t / t6 - 1.0).abs() < 0.1, "{t} vs {t6}");
}

#[test]
fn speed_change_not_told_is_wrong_size_not_a_crash() {
    // The shaft speeds up but the estimator is not told: no panic, a finite estimate.
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&outer_train(1.0, 4.0, 1000.0, 0.8e-3, 0.0));
    e.process(&outer_train(1.0, 8.0, 1000.0, 0.8e-3, 1.0));
    let est = e.estimate();
    for v in [est.size_m, est.interval_s, est.size_low_m, est.size_high_m]
        .into_iter()
        .flatten()
    {
        assert!(v.is_finite(), "{est:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Recording files
// ---------------------------------------------------------------------------------------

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

fn open_err(path: &PathBuf, fs_hz: Option<f64>) -> RecordingError {
    let opts = OpenOptions {
        signal: None,
        fs_hz,
    };
    match firmware_sim::read_all(path, &opts) {
        Ok((rec, x)) => panic!("{} opened: {rec:?}, {} samples", path.display(), x.len()),
        Err(e) => e,
    }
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

#[test]
fn wav_good_control() {
    let p = temp_file("wav_good", "ok.wav", &wav_bytes(&[0, 0, 0, 64, 0, 192], 6));
    let (rec, x) = firmware_sim::read_all(&p, &OpenOptions::default()).unwrap();
    assert_eq!(rec.fs_hz, Some(12_000.0));
    assert_eq!(x, vec![0.0, 0.5, -0.5]);
}

#[test]
fn wav_data_chunk_longer_than_file() {
    let p = temp_file("wav_long", "long.wav", &wav_bytes(&[0, 0, 0, 64], 4000));
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Truncated {
            format: Format::Wav,
            ..
        }
    ));
}

#[test]
fn wav_not_riff() {
    let p = temp_file(
        "wav_garbage",
        "garbage.wav",
        b"this is not a wave file at all",
    );
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Malformed {
            format: Format::Wav,
            ..
        }
    ));
}

#[test]
fn wav_zero_length() {
    let p = temp_file("wav_empty", "empty.wav", b"");
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Empty {
            format: Format::Wav,
            ..
        }
    ));
}

#[test]
fn wav_no_samples() {
    let p = temp_file("wav_nodata", "nodata.wav", &wav_bytes(&[], 0));
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Empty {
            format: Format::Wav,
            ..
        }
    ));
}

#[test]
fn csv_non_numeric_cell() {
    let p = temp_file(
        "csv_nonnum",
        "x.csv",
        b"t,x\n0.0,1.0\n0.001,oops\n0.002,3\n",
    );
    match open_err(&p, None) {
        RecordingError::NonNumeric { row, col, value } => {
            assert_eq!((row, col, value.as_str()), (3, 1, "oops"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn csv_header_only() {
    let p = temp_file("csv_header", "h.csv", b"time,accel\n# nothing\n\n");
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Empty {
            format: Format::Csv,
            ..
        }
    ));
}

#[test]
fn csv_empty_file() {
    let p = temp_file("csv_empty", "e.csv", b"");
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Empty {
            format: Format::Csv,
            ..
        }
    ));
}

#[test]
fn csv_not_utf8() {
    let p = temp_file("csv_utf8", "u.csv", b"1.0\n\xff\xfe\n");
    assert!(matches!(
        open_err(&p, Some(1000.0)),
        RecordingError::Malformed {
            format: Format::Csv,
            ..
        }
    ));
}

#[test]
fn csv_time_column_not_increasing() {
    let p = temp_file("csv_time", "t.csv", b"t,x\n0,1\n0,2\n0,3\n");
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Malformed {
            format: Format::Csv,
            ..
        }
    ));
}

#[test]
fn csv_without_rate() {
    let p = temp_file("csv_rate", "r.csv", b"1\n2\n3\n");
    assert!(matches!(
        open_err(&p, None),
        RecordingError::MissingSampleRate
    ));
    assert!(matches!(
        open_err(&p, Some(f64::NAN)),
        RecordingError::InvalidSampleRate(_)
    ));
}

fn npy_bytes(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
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

#[test]
fn npy_bad_magic() {
    let p = temp_file("npy_magic", "m.npy", b"\x93NUMPZ\x01\x00\x10\x00{}");
    assert!(matches!(
        open_err(&p, Some(1000.0)),
        RecordingError::Malformed {
            format: Format::Npy,
            ..
        }
    ));
}

#[test]
fn npy_shape_larger_than_data() {
    let p = temp_file(
        "npy_short",
        "s.npy",
        &npy_bytes("<f8", "(1000000,)", &[0u8; 16]),
    );
    assert!(matches!(
        open_err(&p, Some(1000.0)),
        RecordingError::Truncated {
            format: Format::Npy,
            ..
        }
    ));
}

#[test]
fn npy_header_longer_than_file() {
    let mut b = npy_bytes("<f4", "(1,)", &[0u8; 4]);
    b[8..10].copy_from_slice(&60_000u16.to_le_bytes());
    let p = temp_file("npy_header", "h.npy", &b);
    assert!(matches!(
        open_err(&p, Some(1000.0)),
        RecordingError::Truncated {
            format: Format::Npy,
            ..
        }
    ));
}

#[test]
fn npy_unsupported_dtype() {
    let p = temp_file("npy_dtype", "c.npy", &npy_bytes("<c16", "(1,)", &[0u8; 16]));
    assert!(matches!(
        open_err(&p, Some(1000.0)),
        RecordingError::WrongType { .. }
    ));
}

#[test]
fn npy_shape_overflow() {
    let p = temp_file(
        "npy_overflow",
        "o.npy",
        &npy_bytes("<f4", "(4294967296, 4294967296)", &[]),
    );
    assert!(matches!(
        open_err(&p, Some(1000.0)),
        RecordingError::Malformed {
            format: Format::Npy,
            ..
        }
    ));
}

fn mat_header(endian: &[u8; 2]) -> Vec<u8> {
    let mut h = b"MATLAB 5.0 MAT-file, bad-input matrix".to_vec();
    h.resize(116, b' ');
    h.extend_from_slice(&[0u8; 8]);
    h.extend_from_slice(&0x0100u16.to_le_bytes());
    h.extend_from_slice(endian);
    h
}

#[test]
fn mat_too_short_for_header() {
    let p = temp_file("mat_short", "s.mat", &[b'M'; 50]);
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Truncated {
            format: Format::Mat,
            ..
        }
    ));
}

#[test]
fn mat_no_endian_indicator() {
    let p = temp_file("mat_endian", "e.mat", &mat_header(b"XX"));
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Malformed {
            format: Format::Mat,
            ..
        }
    ));
}

#[test]
fn mat_element_longer_than_file() {
    let mut b = mat_header(b"IM");
    b.extend_from_slice(&14u32.to_le_bytes()); // miMATRIX
    b.extend_from_slice(&1_000_000u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 16]);
    let p = temp_file("mat_long", "l.mat", &b);
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Truncated {
            format: Format::Mat,
            ..
        }
    ));
}

#[test]
fn mat_v73_hdf5() {
    let mut b = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5".to_vec();
    b.resize(116, b' ');
    b.extend_from_slice(&[0u8; 8]);
    b.extend_from_slice(&0x0200u16.to_le_bytes());
    b.extend_from_slice(b"IM");
    let p = temp_file("mat_v73", "v.mat", &b);
    assert!(matches!(
        open_err(&p, None),
        RecordingError::Unsupported {
            format: Format::Mat,
            ..
        }
    ));
}

#[test]
fn mat_no_variables() {
    let p = temp_file("mat_novars", "n.mat", &mat_header(b"IM"));
    assert!(matches!(
        open_err(&p, None),
        RecordingError::MissingVariable { .. }
    ));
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

#[test]
fn unknown_extension() {
    let p = temp_file("ext", "x.flac", b"fLaC");
    assert!(matches!(
        open_err(&p, None),
        RecordingError::UnknownFormat { .. }
    ));
}

#[test]
fn missing_file() {
    let p = std::env::temp_dir().join("spallgauge-no-such-dir/none.wav");
    assert!(matches!(open_err(&p, None), RecordingError::Io { .. }));
}

/// Regression (fuzz target `recordings`, timeout): a struct array with no fields and forged
/// dimensions 1x1677721600 made `mat::parse` build 1.6e9 empty element lists (minutes, tens
/// of GB). It is now refused as unsupported.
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

// ---------------------------------------------------------------------------------------
// Bugs found by fuzzing, fixed; each test reproduces the input that found it.
// ---------------------------------------------------------------------------------------

/// Regression (fuzz target `estimator`): `set_speed_hz` accepted any positive finite speed, and
/// at a subnormal one the median interval `g / f_shaft` overflowed to `Some(inf)`. Speeds are
/// now bounded to the table format's domain (1 mHz to 10 kHz) and the estimate is untouched.
#[test]
fn regression_subnormal_shaft_speed_is_rejected() {
    let mut e = estimator(config(4.0, 1000.0));
    e.process(&outer_train(1.0, 4.0, 1000.0, 0.8e-3, 0.0));
    let before = e.estimate();
    assert_eq!(e.set_speed_hz(3.57e-43), Err(ConfigError::BadSpeed));
    assert_eq!(e.set_speed_hz(2e4), Err(ConfigError::BadSpeed));
    let after = e.estimate();
    assert_eq!(format!("{before:?}"), format!("{after:?}"));
    for v in [after.interval_s, after.interval_spread_s]
        .into_iter()
        .flatten()
    {
        assert!(v.is_finite(), "{after:?}");
    }
}

/// CRC-32/ISO-HDLC (zlib), the table format's checksum, to re-seal edited tables.
fn crc32(bytes: &[u8]) -> u32 {
    crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC).checksum(bytes)
}

/// Regression (fuzz target `table_from_bytes`): validation used to accept any finite positive
/// speed node and resolution, so `e = q · resolution` and `T = e / v(n)` overflowed: a
/// resolution of 8.2e301 m with a speed node of 1.24e-23 Hz made `interval_s` return
/// `Ok(inf)`. The reader now bounds both to physical ranges.
#[test]
fn regression_table_with_absurd_resolution_or_speed_is_rejected() {
    const MFPT: &[u8] = include_bytes!("../../tables/MFPT.tbl");
    let mut b = MFPT.to_vec();
    let t = Table::from_bytes(MFPT).unwrap();
    let first = t.speed_axis_hz().first().unwrap().to_le_bytes();
    let at = b.windows(8).position(|w| w == first).unwrap();
    b[at..at + 8].copy_from_slice(&1.24e-23f64.to_le_bytes());
    let res = t.resolution_m().to_le_bytes();
    let at = b.windows(8).position(|w| w == res).unwrap();
    b[at..at + 8].copy_from_slice(&8.2e301f64.to_le_bytes());
    let n = b.len();
    let c = crc32(&b[..n - 4]);
    b[n - 4..].copy_from_slice(&c.to_le_bytes());
    assert_eq!(
        Table::from_bytes(&b).unwrap_err(),
        TableError::BadResolution
    );
    // The speed node alone is rejected too.
    let mut b = MFPT.to_vec();
    let at = b.windows(8).position(|w| w == first).unwrap();
    b[at..at + 8].copy_from_slice(&1.24e-23f64.to_le_bytes());
    let n = b.len();
    let c = crc32(&b[..n - 4]);
    b[n - 4..].copy_from_slice(&c.to_le_bytes());
    assert!(matches!(
        Table::from_bytes(&b).unwrap_err(),
        TableError::BadAxisValue { .. }
    ));
}

/// Regression (fuzzing): with a capture shorter than the envelope decimation allows for,
/// the template's length was computed as `pre − d − 1` and underflowed (a panic with debug
/// assertions, a wrapped length in release). A tiny capture with a narrow band and a large
/// decimation now builds, runs and reports without a size.
#[test]
fn regression_small_capture_with_large_decimation_does_not_underflow() {
    let mut cfg = config(4.0, 1000.0);
    cfg.band = BandSelect::Fixed {
        low_hz: 2000.0,
        high_hz: 2100.0,
    };
    cfg.max_decimation = 100;
    let mut e: Estimator<'_, 64, 4, 16> = Estimator::new(cfg, table()).unwrap();
    assert!(e.envelope_decimation() > 32, "{}", e.envelope_decimation());
    e.process(&outer_train(1.0, 4.0, 1000.0, 0.8e-3, 0.0));
    let est = e.estimate();
    assert_eq!(est.size_m, None, "{est:?}");
    let mut avg = [0.0f32; 16];
    assert!(e.template(&mut avg).len() <= 16);
}
