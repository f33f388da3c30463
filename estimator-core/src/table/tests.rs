#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

extern crate std;
use std::string::ToString;
use std::vec;
use std::vec::Vec;

use super::*;
use crate::testing::reseal;

fn nu1007() -> Geometry {
    Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap()
}

/// Synthetic model: e = L − offset(Q) (MODEL.md §3.2 scaling, 0.2618 mm at 1000 N), with a
/// small speed dependence so interpolation in speed is exercised; inner offsets 12 % smaller.
fn model_e(kind: FaultKind, load_n: f64, speed_hz: f64, size_m: f64) -> f64 {
    let k = if kind == FaultKind::Inner { 0.88 } else { 1.0 };
    let offset = k * 0.2618e-3 * libm::pow(load_n / 1000.0, 0.45);
    (size_m - offset) * (1.0 + 0.002 * speed_hz)
}

const LOADS: [f64; 6] = [10.0, 50.0, 200.0, 500.0, 1000.0, 2000.0];
const SPEEDS: [f64; 3] = [1.0, 4.0, 8.0];
const SIZES: [f64; 9] = [
    0.1e-3, 0.15e-3, 0.2e-3, 0.3e-3, 0.4e-3, 0.5e-3, 0.8e-3, 1.1e-3, 1.5e-3,
];

fn spec<'s>(kinds: &'s [FaultKind]) -> TableSpec<'s> {
    TableSpec {
        bearing_name: "NU1007",
        geometry: nu1007(),
        definition_hash: 0xDEAD_BEEF_0123_4567,
        model_version: 3,
        rig_load_n: Some(1000.0),
        kinds,
        load_axis_n: &LOADS,
        speed_axis_hz: &SPEEDS,
        size_axis_m: &SIZES,
    }
}

fn intervals(spec: &TableSpec<'_>) -> Vec<Option<f64>> {
    let mut out = Vec::new();
    for &k in spec.kinds {
        for &q in spec.load_axis_n {
            for &n in spec.speed_axis_hz {
                for &l in spec.size_axis_m {
                    let e = model_e(k, q, n, l);
                    let v = spec.geometry.surface_speed_m_s(n);
                    out.push((e > 0.0).then(|| e / v));
                }
            }
        }
    }
    out
}

fn build(spec: &TableSpec<'_>) -> Vec<u8> {
    let mut buf = vec![0u8; encoded_len(spec)];
    let n = encode(spec, &intervals(spec), &mut buf).unwrap();
    assert_eq!(n, buf.len(), "encoded_len is exact");
    buf
}

fn sample() -> Vec<u8> {
    build(&spec(&[FaultKind::Outer, FaultKind::Inner]))
}

/// xorshift64*, deterministic.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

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

fn tiny_spec() -> TableSpec<'static> {
    TableSpec {
        bearing_name: "T1",
        geometry: Geometry {
            elements: 16,
            element_diameter_m: 6.5e-3,
            pitch_diameter_m: 48.5e-3,
            contact_angle_rad: 0.0,
        },
        definition_hash: 0x0102,
        model_version: 1,
        rig_load_n: None,
        kinds: &[FaultKind::Outer],
        load_axis_n: &[500.0, 1000.0],
        speed_axis_hz: &[2.0, 4.0],
        size_axis_m: &[0.25e-3, 0.5e-3],
    }
}

/// Quantised values for the tiny table (8 nm steps): at 1000 N the 0.25 mm fault never
/// unloads.
const TINY_Q: [Option<u16>; 8] = [
    Some(7_000),
    Some(38_000),
    Some(7_000),
    Some(38_250),
    None,
    Some(29_750),
    None,
    Some(30_000),
];

fn tiny_intervals() -> [Option<f64>; 8] {
    let s = tiny_spec();
    let mut out = [None; 8];
    for (i, q) in TINY_Q.iter().enumerate() {
        let v = s.geometry.surface_speed_m_s(s.speed_axis_hz[(i / 2) % 2]);
        out[i] = q.map(|q| f64::from(q) * 8e-9 / v);
    }
    out
}

/// Layout (docs/table-format.md): preamble, postcard header, payload, CRC.
#[rustfmt::skip]
const GOLDEN: [u8; 123] = [
    // magic "SPGT", version 1 (u16 LE), total length 123 (u32 LE)
    0x53, 0x50, 0x47, 0x54, 0x01, 0x00, 0x7b, 0x00, 0x00, 0x00,
    // bearing_name: varint len 2, "T1"
    0x02, 0x54, 0x31,
    // definition_hash 0x0102 varint: 0x82 0x02; model_version 1
    0x82, 0x02, 0x01,
    // geometry: elements 16 (varint), d = 6.5e-3, D_p = 48.5e-3, alpha = 0 (f64 LE)
    0x10,
    0x39, 0xb4, 0xc8, 0x76, 0xbe, 0x9f, 0x7a, 0x3f,
    0xa2, 0x45, 0xb6, 0xf3, 0xfd, 0xd4, 0xa8, 0x3f,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    // kinds mask 0b01 (outer); rig_load_n None; value_encoding 1; resolution 8e-9 m
    0x01, 0x00, 0x01,
    0x95, 0xd6, 0x26, 0xe8, 0x0b, 0x2e, 0x41, 0x3e,
    // load axis: 16 bytes, 500.0, 1000.0
    0x10,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x7f, 0x40,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x8f, 0x40,
    // speed axis: 16 bytes, 2.0, 4.0
    0x10,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x10, 0x40,
    // size axis: 16 bytes, 0.25e-3, 0.5e-3
    0x10,
    0xfc, 0xa9, 0xf1, 0xd2, 0x4d, 0x62, 0x30, 0x3f,
    0xfc, 0xa9, 0xf1, 0xd2, 0x4d, 0x62, 0x40, 0x3f,
    // payload, u16 LE: 7000 38000 7000 38250 FFFF 29750 FFFF 30000
    0x58, 0x1b, 0x70, 0x94, 0x58, 0x1b, 0x6a, 0x95,
    0xff, 0xff, 0x36, 0x74, 0xff, 0xff, 0x30, 0x75,
    // CRC-32/ISO-HDLC of the above (zlib.crc32 = 0x21c07136), LE
    0x36, 0x71, 0xc0, 0x21,
];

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
fn golden_lookups() {
    let t = Table::from_bytes(&GOLDEN).unwrap();
    let g = t.geometry();
    let k = FaultKind::Outer;
    // Grid point (500 N, 2 Hz, 0.5 mm): e = 38000 · 8 nm.
    let want = 38_000.0 * 8e-9 / g.surface_speed_m_s(2.0);
    assert!((t.interval_s(k, 500.0, 2.0, 0.5e-3).unwrap() - want).abs() < 1e-15);
    // Mid-speed at 500 N, 0.5 mm: e blends 38000 and 38250 equally.
    let want = 38_125.0 * 8e-9 / g.surface_speed_m_s(3.0);
    assert!((t.interval_s(k, 500.0, 3.0, 0.5e-3).unwrap() - want).abs() < 1e-12);
    // At 1000 N the 0.25 mm node never unloads: the limit (extrapolating 30000 → 0 with the
    // default slope 1, no second number) clamps to the 0.25 mm step below 0.5 mm.
    let lim = t.detection_limit_m(k, 1000.0, 4.0).unwrap();
    assert!((lim - 0.26e-3).abs() < 1e-12, "{lim}");
    assert!(matches!(
        t.interval_s(k, 1000.0, 4.0, 0.25e-3),
        Err(LookupError::BelowDetectionLimit { min_size_m }) if (min_size_m - lim).abs() < 1e-15
    ));
    // At 500 N every node unloads: the limit is the smallest size.
    assert_eq!(t.detection_limit_m(k, 500.0, 2.0), Ok(0.25e-3));
}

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

impl PartialEq for Table<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.bytes == other.bytes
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
fn forward_then_inverse_recovers_size() {
    let bytes = sample();
    let t = Table::from_bytes(&bytes).unwrap();
    let mut rng = Rng(0x5EED);
    let mut checked = 0;
    for _ in 0..20_000 {
        let kind = FaultKind::ALL[(rng.next() % 2) as usize];
        let q = rng.range(10.0, 2000.0);
        let n = rng.range(1.0, 8.0);
        let l = rng.range(0.1e-3, 1.5e-3);
        match t.interval_s(kind, q, n, l) {
            Ok(iv) => {
                assert!(iv >= 0.0);
                if iv == 0.0 {
                    continue;
                }
                let est = t.size_m(kind, q, n, iv).unwrap();
                assert_eq!(est.clamped, Clamp::None, "{kind} {q} {n} {l}");
                assert!((est.size_m - l).abs() <= t.resolution_m(), "{est:?} vs {l}");
                // And the table agrees with the model it was built from.
                let v = nu1007().surface_speed_m_s(n);
                let e_model = model_e(kind, q, n, l);
                assert!((iv * v - e_model).abs() < 10e-6, "{}", iv * v - e_model);
                checked += 1;
            }
            Err(LookupError::BelowDetectionLimit { min_size_m }) => {
                assert!(min_size_m > l);
                assert_eq!(t.detection_limit_m(kind, q, n), Ok(min_size_m));
            }
            Err(e) => panic!("{e}"),
        }
    }
    assert!(checked > 15_000);
}

#[test]
fn detection_limit_tracks_the_model_offset() {
    let bytes = sample();
    let t = Table::from_bytes(&bytes).unwrap();
    for kind in FaultKind::ALL {
        let mut prev = 0.0;
        for i in 0..=200 {
            let q = 10.0 + 1990.0 * f64::from(i) / 200.0;
            let lim = t.detection_limit_m(kind, q, 4.0).unwrap();
            let k = if kind == FaultKind::Inner { 0.88 } else { 1.0 };
            let offset = k * 0.2618e-3 * libm::pow(q / 1000.0, 0.45);
            // The limit is exact at grid loads and linear in between; the model offset is
            // concave in load, so allow the chord error (< 10 µm here).
            assert!(
                (lim - offset.max(0.1e-3)).abs() < 10e-6,
                "{kind} {q}: {lim} vs {offset}"
            );
            assert!(lim >= prev - 1e-12, "monotone in load");
            prev = lim;
            // Just above the limit the element unloads with a small positive interval; just
            // below, it does not.
            if lim > 0.1e-3 + 1e-6 {
                let above = t.interval_s(kind, q, 4.0, lim + 1e-6).unwrap();
                let e_above = above * nu1007().surface_speed_m_s(4.0);
                assert!(
                    (0.0..3e-6).contains(&e_above),
                    "{kind} {q}: {lim} {e_above}"
                );
                assert!(matches!(
                    t.interval_s(kind, q, 4.0, lim - 1e-6),
                    Err(LookupError::BelowDetectionLimit { .. })
                ));
            }
        }
    }
}

#[test]
fn clamps_and_lookup_errors() {
    let bytes = sample();
    let t = Table::from_bytes(&bytes).unwrap();
    let k = FaultKind::Outer;
    let v = nu1007().surface_speed_m_s(4.0);
    // Far longer than any tabulated interval → High.
    let est = t.size_m(k, 1000.0, 4.0, 1.0).unwrap();
    assert_eq!(
        est,
        SizeEstimate {
            size_m: 1.5e-3,
            clamped: Clamp::High
        }
    );
    // At 10 N the offset is ≈ 33 µm < 0.1 mm: every node unloads; a tiny interval is Low.
    let est = t.size_m(k, 10.0, 4.0, 1e-6 / v).unwrap();
    assert_eq!(
        est,
        SizeEstimate {
            size_m: 0.1e-3,
            clamped: Clamp::Low
        }
    );
    // At 1000 N, the smallest interval maps to just above the detection limit, unclamped.
    let est = t.size_m(k, 1000.0, 4.0, 1e-9).unwrap();
    assert_eq!(est.clamped, Clamp::None);
    let lim = t.detection_limit_m(k, 1000.0, 4.0).unwrap();
    assert!((est.size_m - lim).abs() < 1e-8);

    assert_eq!(
        t.size_m(k, 1000.0, 4.0, 0.0),
        Err(LookupError::NonPositiveInterval)
    );
    assert_eq!(
        t.size_m(k, 1000.0, 4.0, -1e-3),
        Err(LookupError::NonPositiveInterval)
    );
    assert_eq!(
        t.size_m(k, 1000.0, 4.0, f64::NAN),
        Err(LookupError::NonFinite)
    );
    assert_eq!(
        t.interval_s(k, f64::INFINITY, 4.0, 1e-3),
        Err(LookupError::NonFinite)
    );
    assert_eq!(
        t.detection_limit_m(k, 1000.0, f64::NAN),
        Err(LookupError::NonFinite)
    );
    assert_eq!(
        t.interval_s(k, 2000.1, 4.0, 1e-3),
        Err(LookupError::LoadOutOfRange {
            load_n: 2000.1,
            min_n: 10.0,
            max_n: 2000.0
        })
    );
    assert_eq!(
        t.size_m(k, 1000.0, 0.5, 1e-3),
        Err(LookupError::SpeedOutOfRange {
            speed_hz: 0.5,
            min_hz: 1.0,
            max_hz: 8.0
        })
    );
    assert_eq!(
        t.interval_s(k, 1000.0, 4.0, 1.6e-3),
        Err(LookupError::SizeOutOfRange {
            size_m: 1.6e-3,
            min_m: 0.1e-3,
            max_m: 1.5e-3
        })
    );
    // Edges of the axes are in range.
    assert!(t.interval_s(k, 2000.0, 8.0, 1.5e-3).is_ok());
    assert!(t.interval_s(FaultKind::Inner, 10.0, 1.0, 0.1e-3).is_ok());
}

#[test]
fn single_node_axes_and_no_unloading() {
    let s = TableSpec {
        load_axis_n: &[1000.0],
        speed_axis_hz: &[4.0],
        size_axis_m: &[0.2e-3, 0.3e-3],
        kinds: &[FaultKind::Outer],
        ..spec(&[])
    };
    // Neither size unloads at 1000 N (offset 0.26 mm > 0.2 mm, but 0.3 does): build one where
    // none does by hand.
    let mut buf = vec![0u8; encoded_len(&s)];
    let n = encode(&s, &[None, None], &mut buf).unwrap();
    let t = Table::from_bytes(&buf[..n]).unwrap();
    let k = FaultKind::Outer;
    assert_eq!(t.detection_limit_m(k, 1000.0, 4.0), Ok(f64::INFINITY));
    let none = Err(LookupError::BelowDetectionLimit {
        min_size_m: f64::INFINITY,
    });
    assert_eq!(t.interval_s(k, 1000.0, 4.0, 0.3e-3), none);
    assert_eq!(
        t.size_m(k, 1000.0, 4.0, 1e-4),
        none.map(|_: f64| unreachable_estimate())
    );
    assert!(matches!(
        t.interval_s(k, 1000.5, 4.0, 0.3e-3),
        Err(LookupError::LoadOutOfRange { .. })
    ));

    let buf = build(&s);
    let t = Table::from_bytes(&buf).unwrap();
    let v = nu1007().surface_speed_m_s(4.0);
    let iv = t.interval_s(k, 1000.0, 4.0, 0.28e-3).unwrap();
    assert!((iv * v - model_e(k, 1000.0, 4.0, 0.28e-3)).abs() < 1e-6);
    let est = t.size_m(k, 1000.0, 4.0, iv).unwrap();
    assert!((est.size_m - 0.28e-3).abs() < 1e-9);
    assert!(matches!(
        t.size_m(k, 1000.0, 3.9, iv),
        Err(LookupError::SpeedOutOfRange { .. })
    ));
}

fn unreachable_estimate() -> SizeEstimate {
    SizeEstimate {
        size_m: f64::NAN,
        clamped: Clamp::None,
    }
}

#[test]
fn inverse_handles_quantisation_ties() {
    // Two sizes with the same stored e: the inverse returns the middle of the plateau.
    let s = TableSpec {
        size_axis_m: &[0.4e-3, 0.5e-3, 0.6e-3],
        ..tiny_spec()
    };
    let v2 = s.geometry.surface_speed_m_s(2.0);
    let v4 = s.geometry.surface_speed_m_s(4.0);
    let e = |q: f64| q * 8e-9;
    let mut iv = Vec::new();
    for _load in 0..2 {
        for v in [v2, v4] {
            for q in [20_000.0, 20_000.0, 30_000.0] {
                iv.push(Some(e(q) / v));
            }
        }
    }
    let mut buf = vec![0u8; encoded_len(&s)];
    encode(&s, &iv, &mut buf).unwrap();
    let t = Table::from_bytes(&buf).unwrap();
    let est = t
        .size_m(
            FaultKind::Outer,
            700.0,
            3.0,
            e(20_000.0) / s.geometry.surface_speed_m_s(3.0),
        )
        .unwrap();
    assert_eq!(est.clamped, Clamp::None);
    assert!((est.size_m - 0.45e-3).abs() < 1e-12, "{est:?}");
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
fn no_panics_on_garbage() {
    let mut rng = Rng(42);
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
        let _ = Table::from_bytes(&b);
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
        if let Ok(t) = Table::from_bytes(&m) {
            for kind in FaultKind::ALL {
                let _ = t.interval_s(
                    kind,
                    rng.range(0.0, 3000.0),
                    rng.range(0.0, 10.0),
                    rng.range(0.0, 2e-3),
                );
                let _ = t.size_m(
                    kind,
                    rng.range(0.0, 3000.0),
                    rng.range(0.0, 10.0),
                    rng.range(-1e-4, 3e-3),
                );
                let _ = t.detection_limit_m(kind, rng.range(0.0, 3000.0), rng.range(0.0, 10.0));
            }
        }
    }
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
