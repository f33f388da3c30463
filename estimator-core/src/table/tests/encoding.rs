//! Encoding tables: the round trip through `Table::from_bytes`, byte-for-byte determinism,
//! the tiny table's golden bytes, the encoder's errors, and the fault kinds' names.

use super::*;

#[test]
fn round_trip_header_and_grid_points() {
    let bytes = sample();
    let t = Table::from_bytes(&bytes).unwrap();
    assert_eq!(t.bearing_name(), "NU1007");
    assert_eq!(t.geometry(), nu1007());
    assert_eq!(t.definition_hash(), 0xDEAD_BEEF_0123_4567);
    assert_eq!(t.model_version(), 3);
    assert_eq!(t.format_version(), FORMAT_VERSION);
    assert_eq!(t.len_bytes(), bytes.len());
    assert_eq!(
        t.crc32(),
        u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().unwrap())
    );
    assert_eq!(t.rig_load_n(), Some(1000.0));
    assert_eq!(t.kinds().collect::<Vec<_>>(), FaultKind::ALL);
    assert!(t.has_kind(FaultKind::Inner));
    assert_eq!(t.load_axis_n().iter().collect::<Vec<_>>(), LOADS);
    assert_eq!(t.speed_axis_hz().iter().collect::<Vec<_>>(), SPEEDS);
    assert_eq!(t.size_axis_m().iter().collect::<Vec<_>>(), SIZES);
    assert_eq!(t.size_axis_m().len(), 9);
    assert_eq!(t.size_axis_m().first(), Some(0.1e-3));
    assert_eq!(t.size_axis_m().last(), Some(1.5e-3));
    assert_eq!(t.size_axis_m().get(9), None);
    // Largest e is ≈ 1.5 mm · 1.016 → 32 nm steps.
    assert_eq!(t.resolution_m(), 32e-9);
    assert!(t.resolution_m() < 0.1e-6);
    t.check_bearing("NU1007", 0xDEAD_BEEF_0123_4567).unwrap();
    assert_eq!(
        t.check_bearing("NU1007", 1),
        Err(TableError::BearingMismatch)
    );
    assert_eq!(
        t.check_bearing("6205", 0xDEAD_BEEF_0123_4567),
        Err(TableError::BearingMismatch)
    );

    let s = spec(&[FaultKind::Outer, FaultKind::Inner]);
    let iv = intervals(&s);
    let mut i = 0;
    for k in FaultKind::ALL {
        for &q in &LOADS {
            for &n in &SPEEDS {
                let v = nu1007().surface_speed_m_s(n);
                for &l in &SIZES {
                    let got = t.interval_s(k, q, n, l);
                    match iv[i] {
                        Some(want) => {
                            let got = got.unwrap();
                            assert!((got - want).abs() * v <= 0.5 * t.resolution_m() + 1e-15);
                        }
                        None => assert!(matches!(
                            got,
                            Err(LookupError::BelowDetectionLimit { min_size_m }) if min_size_m > l
                        )),
                    }
                    i += 1;
                }
            }
        }
    }
    // Debug does not dump the payload.
    let dbg = std::format!("{t:?}");
    assert!(dbg.contains("NU1007") && dbg.len() < 1000);
}

#[test]
fn deterministic_and_kind_order_independent() {
    let a = sample();
    assert_eq!(a, sample());
    let b = build(&spec(&[FaultKind::Inner, FaultKind::Outer]));
    assert_eq!(a, b, "values are stored in canonical kind order");
    let only_inner = build(&spec(&[FaultKind::Inner]));
    let t = Table::from_bytes(&only_inner).unwrap();
    assert_eq!(t.kinds().collect::<Vec<_>>(), [FaultKind::Inner]);
    assert_eq!(
        t.interval_s(FaultKind::Outer, 500.0, 4.0, 0.5e-3),
        Err(LookupError::KindMissing(FaultKind::Outer))
    );
    let full = Table::from_bytes(&a).unwrap();
    assert_eq!(
        t.interval_s(FaultKind::Inner, 700.0, 3.0, 0.7e-3),
        full.interval_s(FaultKind::Inner, 700.0, 3.0, 0.7e-3)
    );
}

#[test]
fn golden_bytes() {
    let s = tiny_spec();
    let mut buf = [0u8; 256];
    let n = encode(&s, &tiny_intervals(), &mut buf).unwrap();
    assert_eq!(n, encoded_len(&s));
    assert_eq!(&buf[..n], &GOLDEN[..]);
    let t = Table::from_bytes(&GOLDEN).unwrap();
    assert_eq!(t.resolution_m(), 8e-9);
    assert_eq!(t.rig_load_n(), None);
    assert_eq!(t.bearing_name(), "T1");
}

#[test]
fn encode_errors() {
    let kinds = [FaultKind::Outer];
    let s = spec(&kinds);
    let good = intervals(&s);
    let mut buf = vec![0u8; encoded_len(&s)];
    assert_eq!(
        encode(&s, &good[1..], &mut buf),
        Err(EncodeError::IntervalCount {
            expected: good.len(),
            found: good.len() - 1
        })
    );
    let mut bad = good.clone();
    bad[100] = Some(f64::NAN);
    assert_eq!(
        encode(&s, &bad, &mut buf),
        Err(EncodeError::BadInterval { index: 100 })
    );
    bad[100] = Some(-1e-3);
    assert_eq!(
        encode(&s, &bad, &mut buf),
        Err(EncodeError::BadInterval { index: 100 })
    );
    let mut bad = good.clone();
    bad[8] = None; // largest size at (10 N, 1 Hz) no longer unloads
    assert_eq!(
        encode(&s, &bad, &mut buf),
        Err(EncodeError::NotMonotoneInSize { index: 8 })
    );
    let mut bad = good.clone();
    bad[8] = Some(1e-6);
    assert_eq!(
        encode(&s, &bad, &mut buf),
        Err(EncodeError::NotMonotoneInSize { index: 8 })
    );
    let mut bad = good.clone();
    bad[8] = Some(1e12);
    assert_eq!(
        encode(&s, &bad, &mut buf),
        Err(EncodeError::ValueTooLarge { index: 8 })
    );
    let needed = buf.len();
    assert_eq!(
        encode(&s, &good, &mut buf[..needed - 1]),
        Err(EncodeError::BufferTooSmall {
            needed,
            available: needed - 1
        })
    );
    let dup = [FaultKind::Outer, FaultKind::Outer];
    assert_eq!(
        encode(&spec(&dup), &intervals(&spec(&dup)), &mut [0u8; 4096]),
        Err(EncodeError::Spec(TableError::BadKinds))
    );
    assert_eq!(
        encode(&spec(&[]), &[], &mut buf),
        Err(EncodeError::Spec(TableError::BadKinds))
    );
    let s2 = TableSpec {
        speed_axis_hz: &[4.0, 2.0],
        ..s
    };
    assert_eq!(
        encode(&s2, &good, &mut buf),
        Err(EncodeError::Spec(TableError::NonMonotoneAxis {
            axis: AxisName::Speed
        }))
    );
    let s2 = TableSpec {
        size_axis_m: &[1e-3],
        ..s
    };
    assert_eq!(
        encode(&s2, &good, &mut buf),
        Err(EncodeError::Spec(TableError::TooFewNodes {
            axis: AxisName::Size,
            found: 1,
            min: 2
        }))
    );
    let s2 = TableSpec {
        load_axis_n: &[],
        ..s
    };
    assert_eq!(
        encode(&s2, &good, &mut buf),
        Err(EncodeError::Spec(TableError::EmptyAxis {
            axis: AxisName::Load
        }))
    );
    let s2 = TableSpec {
        rig_load_n: Some(-1.0),
        ..s
    };
    assert_eq!(
        encode(&s2, &good, &mut buf),
        Err(EncodeError::Spec(TableError::BadRigLoad))
    );
    let s2 = TableSpec {
        load_axis_n: &[-1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        ..s
    };
    assert_eq!(
        encode(&s2, &good, &mut buf),
        Err(EncodeError::Spec(TableError::BadAxisValue {
            axis: AxisName::Load,
            index: 0
        }))
    );
}

#[test]
fn fault_kind_names() {
    assert_eq!(std::format!("{}", FaultKind::Outer), "outer");
    assert_eq!(FaultKind::Inner.to_string(), "inner");
    assert_eq!("inner".parse::<FaultKind>(), Ok(FaultKind::Inner));
    assert!("Outer".parse::<FaultKind>().is_err());
    assert_eq!(FaultKind::ALL, [FaultKind::Outer, FaultKind::Inner]);
    let json = postcard::to_allocvec(&FaultKind::Inner).unwrap();
    assert_eq!(json, [1]);
    // Every error has a message.
    assert!(!TableError::BadValue { index: 3 }.to_string().is_empty());
    assert!(!LookupError::NonFinite.to_string().is_empty());
    assert!(!EncodeError::TooLarge.to_string().is_empty());
}
