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

/// Flip every bit of `bytes` in turn; each flip must be rejected, and past the preamble
/// (magic, version, `total_len`: bytes 0..10) only the CRC can catch it.
fn check_all_flips(name: &str, bytes: &[u8]) -> usize {
    let mut b = bytes.to_vec();
    let mut flips = 0;
    for i in 0..b.len() {
        for bit in 0..8 {
            b[i] ^= 1 << bit;
            match Table::from_bytes(&b) {
                Ok(_) => panic!("{name}: flipping bit {bit} of byte {i} was accepted"),
                Err(TableError::CrcMismatch { .. }) => {}
                Err(e) => assert!(
                    i < 10,
                    "{name}: bit {bit} of byte {i}: {e:?}, expected a CRC mismatch"
                ),
            }
            b[i] ^= 1 << bit;
            flips += 1;
        }
    }
    assert_eq!(b, bytes);
    flips
}

#[test]
fn every_single_bit_flip_of_every_table_is_rejected() {
    let all = tables();
    // One thread per table: ~8 flips per byte, each re-checking the whole CRC.
    let flips: usize = std::thread::scope(|s| {
        let handles: Vec<_> = all
            .iter()
            .map(|(name, bytes)| s.spawn(move || check_all_flips(name, bytes)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).sum()
    });
    let bits: usize = all.iter().map(|(_, b)| 8 * b.len()).sum();
    assert_eq!(flips, bits);
}
