//! Tests of the table format: the shared fixtures here (a synthetic NU1007 model table and
//! the tiny table with its golden bytes), and one file per topic: encoding a table and its
//! golden bytes, parsing and rejecting corrupt bytes, and the lookups.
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

mod encoding;
mod lookups;
mod parsing;

fn nu1007() -> Geometry {
    Geometry::new(16, 6.5e-3, 48.5e-3, 0.0).unwrap()
}

/// Synthetic model: e = L − offset(Q) (docs/model.md §3.2 scaling, 0.2618 mm at 1000 N), with a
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

/// The test kit's 64-bit generator, with a uniform draw in `[lo, hi)`.
struct Rng(crate::testing::Lcg64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0.next_u64()
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.0.uniform()
    }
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

impl PartialEq for Table<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.bytes == other.bytes
    }
}
