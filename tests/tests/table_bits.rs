//! Every single-bit flip of every committed table (`tables/*.tbl`) is rejected by
//! `Table::from_bytes` (docs/table-format.md §6: CRC-32 catches every single-bit error in the
//! bytes it covers; a flipped CRC fails the comparison; a flipped `total_len` truncates, moves
//! the CRC or breaks the exact-length check).

use estimator_core::table::{Table, TableError};

use crate::fixtures::root;

fn tables() -> Vec<(String, Vec<u8>)> {
    let dir = root("tables");
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .expect("tables/ directory")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "tbl"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).expect("read table"))
        })
        .collect();
    out.sort();
    out
}

#[test]
fn committed_tables_parse() {
    let all = tables();
    assert!(
        all.len() >= 4,
        "expected the committed tables, found {}",
        all.len()
    );
    for (name, bytes) in &all {
        let t = Table::from_bytes(bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(t.len_bytes(), bytes.len(), "{name}");
    }
}

/// Flip every bit of `bytes` in turn; each flip must be rejected with the error of the field
/// it hits: the magic (bytes 0..4) `BadMagic`, the version (4..6) `UnsupportedVersion` with
/// the flipped value, `total_len` (6..10) a length error or a CRC read elsewhere, everything
/// after it only the CRC. Returns the number of CRC mismatches.
fn check_all_flips(name: &str, bytes: &[u8]) -> usize {
    let mut b = bytes.to_vec();
    let version = u16::from_le_bytes([bytes[4], bytes[5]]);
    let mut crc = 0;
    for i in 0..b.len() {
        for bit in 0..8 {
            b[i] ^= 1 << bit;
            let got = Table::from_bytes(&b);
            let at = || format!("{name}: bit {bit} of byte {i}: {got:?}");
            match i {
                0..4 => assert_eq!(got.err(), Some(TableError::BadMagic), "{}", at()),
                4..6 => assert_eq!(
                    got.err(),
                    Some(TableError::UnsupportedVersion {
                        found: version ^ (1 << (bit + 8 * (i - 4)))
                    }),
                    "{}",
                    at()
                ),
                6..10 => assert!(
                    matches!(
                        got,
                        Err(TableError::Truncated
                            | TableError::MalformedHeader
                            | TableError::CrcMismatch { .. })
                    ),
                    "{}",
                    at()
                ),
                _ => assert!(
                    matches!(got, Err(TableError::CrcMismatch { .. })),
                    "{}",
                    at()
                ),
            }
            crc += usize::from(matches!(got, Err(TableError::CrcMismatch { .. })));
            b[i] ^= 1 << bit;
        }
    }
    assert_eq!(b, bytes);
    crc
}

#[test]
fn every_single_bit_flip_of_every_table_is_rejected() {
    let all = tables();
    // One thread per table: ~8 flips per byte, each re-checking the whole CRC.
    let crc: Vec<usize> = std::thread::scope(|s| {
        let handles: Vec<_> = all
            .iter()
            .map(|(name, bytes)| s.spawn(move || check_all_flips(name, bytes)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    // Every bit past the preamble is the CRC's to catch, and a `total_len` flip that still
    // fits the bytes moves the CRC read: 8 per byte after byte 10, up to 32 more.
    for ((name, bytes), n) in all.iter().zip(crc) {
        let past = 8 * (bytes.len() - 10);
        assert!(
            (past..=past + 32).contains(&n),
            "{name}: {n} CRC mismatches, expected {past} to {}",
            past + 32
        );
    }
}
