//! Parsing untrusted bytes: every bit flip and truncation rejected, each header error
//! named, and no panic on garbage or on resealed corrupt tables.

use super::*;
use crate::testing::reseal;

#[test]
fn every_single_bit_flip_is_rejected() {
    for table in [GOLDEN.to_vec(), sample()] {
        let mut b = table.clone();
        for i in 0..b.len() {
            for bit in 0..8 {
                b[i] ^= 1 << bit;
                assert!(
                    Table::from_bytes(&b).is_err(),
                    "flip byte {i} bit {bit} accepted"
                );
                b[i] ^= 1 << bit;
            }
        }
        assert!(Table::from_bytes(&b).is_ok());
    }
}

#[test]
fn every_truncation_is_rejected_and_trailing_bytes_ignored() {
    for table in [GOLDEN.to_vec(), sample()] {
        for n in 0..table.len() {
            assert!(
                Table::from_bytes(&table[..n]).is_err(),
                "length {n} accepted"
            );
        }
        assert_eq!(Table::from_bytes(&table[..10]), Err(TableError::Truncated));
        let mut padded = table.clone();
        padded.extend_from_slice(&[0xFF; 37]);
        let t = Table::from_bytes(&padded).unwrap();
        assert_eq!(t.len_bytes(), table.len());
        assert_eq!(t.as_bytes(), &table[..]);
    }
}

#[test]
fn specific_header_errors() {
    let mut b = GOLDEN.to_vec();
    b[0] = b'X';
    assert_eq!(Table::from_bytes(&b), Err(TableError::BadMagic));
    assert_eq!(Table::from_bytes(b"SP"), Err(TableError::Truncated));

    let mut b = GOLDEN.to_vec();
    b[4] = 2;
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b),
        Err(TableError::UnsupportedVersion { found: 2 })
    );

    let mut b = GOLDEN.to_vec();
    let n = b.len();
    b[n - 1] ^= 0x80;
    assert!(matches!(
        Table::from_bytes(&b),
        Err(TableError::CrcMismatch { .. })
    ));

    // Speed axis [2, 4] → [4, 4] (offset: 10 + 3 + 3 + 25 + 3 + 8 + 17 + 1 = 70).
    let mut b = GOLDEN.to_vec();
    assert_eq!(b[70..78], 2.0f64.to_le_bytes());
    b[70..78].copy_from_slice(&4.0f64.to_le_bytes());
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b),
        Err(TableError::NonMonotoneAxis {
            axis: AxisName::Speed
        })
    );
    b[70..78].copy_from_slice(&f64::NAN.to_le_bytes());
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b),
        Err(TableError::BadAxisValue {
            axis: AxisName::Speed,
            index: 0
        })
    );

    // Value encoding byte (offset 43), kinds mask (41).
    let mut b = GOLDEN.to_vec();
    b[43] = 7;
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b),
        Err(TableError::UnsupportedEncoding { found: 7 })
    );
    let mut b = GOLDEN.to_vec();
    b[41] = 0b11;
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b),
        Err(TableError::PayloadLength {
            expected: 32,
            found: 16
        })
    );
    b[41] = 0b100;
    reseal(&mut b);
    assert_eq!(Table::from_bytes(&b), Err(TableError::BadKinds));

    // Geometry: element count 2 (offset 16).
    let mut b = GOLDEN.to_vec();
    b[16] = 2;
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b),
        Err(TableError::BadGeometry(
            crate::kinematics::GeometryError::TooFewElements
        ))
    );

    // Payload: a sentinel after a number along size (value 1 ← FFFF), and a decrease.
    let mut b = GOLDEN.to_vec();
    b[105..107].copy_from_slice(&[0xFF, 0xFF]);
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b),
        Err(TableError::BadValue { index: 1 })
    );
    b[105..107].copy_from_slice(&6_999u16.to_le_bytes());
    reseal(&mut b);
    assert_eq!(
        Table::from_bytes(&b),
        Err(TableError::BadValue { index: 1 })
    );

    // Stated length too small to hold a CRC.
    let mut b = GOLDEN.to_vec();
    b[6] = 3;
    assert_eq!(Table::from_bytes(&b), Err(TableError::MalformedHeader));
    // Stated length larger than the bytes.
    b[6] = 200;
    assert_eq!(Table::from_bytes(&b), Err(TableError::Truncated));
}

#[test]
fn no_panics_on_garbage() {
    let mut rng = Rng(crate::testing::Lcg64(42));
    let sample = sample();
    for round in 0..3000 {
        let len = (rng.next() % 300) as usize;
        let mut b: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        if round % 2 == 0 && len >= 14 {
            // Plausible preamble and a valid CRC, so the header parser sees the garbage.
            b[..6].copy_from_slice(b"SPGT\x01\x00");
            b[6..10].copy_from_slice(&(len as u32).to_le_bytes());
            reseal(&mut b);
        }
        let got = Table::from_bytes(&b);
        if round % 2 == 0 && len >= 14 {
            // Past the preamble and the CRC: only the header and payload checks can refuse it.
            assert!(
                !matches!(
                    got,
                    Err(TableError::BadMagic
                        | TableError::UnsupportedVersion { .. }
                        | TableError::CrcMismatch { .. }
                        | TableError::Truncated)
                ),
                "round {round}: {got:?}"
            );
        } else if len < 4 {
            assert_eq!(got.err(), Some(TableError::Truncated), "round {round}");
        } else if b[..4] != *b"SPGT" {
            assert_eq!(got.err(), Some(TableError::BadMagic), "round {round}");
        }
        // Mutate a real table in a few bytes, reseal: must parse or be rejected cleanly, and
        // any table that parses must answer lookups without panicking.
        let mut m = sample.clone();
        for _ in 0..1 + rng.next() % 4 {
            let i = (rng.next() as usize) % (m.len() - 4);
            if i >= 10 {
                m[i] = rng.next() as u8;
            }
        }
        reseal(&mut m);
        // The preamble is never edited (i >= 10) and the CRC is repaired: only the header
        // and payload checks can refuse it.
        let got = Table::from_bytes(&m);
        assert!(
            !matches!(
                got,
                Err(TableError::BadMagic
                    | TableError::UnsupportedVersion { .. }
                    | TableError::CrcMismatch { .. })
            ),
            "round {round}: {got:?}"
        );
        if let Ok(t) = got {
            for kind in FaultKind::ALL {
                // Answers are finite and non-negative, or typed errors.
                if let Ok(iv) = t.interval_s(
                    kind,
                    rng.range(0.0, 3000.0),
                    rng.range(0.0, 10.0),
                    rng.range(0.0, 2e-3),
                ) {
                    assert!(iv.is_finite() && iv >= 0.0, "round {round}: interval {iv}");
                }
                if let Ok(e) = t.size_m(
                    kind,
                    rng.range(0.0, 3000.0),
                    rng.range(0.0, 10.0),
                    rng.range(-1e-4, 3e-3),
                ) {
                    assert!(
                        e.size_m.is_finite() && e.size_m >= 0.0,
                        "round {round}: size {}",
                        e.size_m
                    );
                }
                if let Ok(l) =
                    t.detection_limit_m(kind, rng.range(0.0, 3000.0), rng.range(0.0, 10.0))
                {
                    assert!(l.is_finite() && l >= 0.0, "round {round}: limit {l}");
                }
            }
        }
    }
}
