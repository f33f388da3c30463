//! The committed data every module of the integration binary reads: the tables in
//! `tables/*.tbl` (embedded with `include_bytes!`, so a test cannot pick up a stale copy from
//! elsewhere) and the bearing definitions in `tables/*.toml`, by their paths from the
//! workspace root.

use std::path::PathBuf;

use estimator_core::estimator::BandSelect;
use estimator_core::table::Table;
use table_gen::bearing::Bearing;

/// `tables/NU1007.tbl`: the paper's cylindrical roller bearing, the table most tests use.
pub const NU1007_TBL: &[u8] = include_bytes!("../../tables/NU1007.tbl");
/// `tables/6205.tbl`: a deep-groove ball bearing (CWRU's drive end).
pub const B6205_TBL: &[u8] = include_bytes!("../../tables/6205.tbl");
/// `tables/MFPT.tbl`: the MFPT data set's bearing.
pub const MFPT_TBL: &[u8] = include_bytes!("../../tables/MFPT.tbl");
/// Every committed table for byte-level tests: NU1007, 6205, 6203 and MFPT.
pub const TABLES: [&[u8]; 4] = [
    NU1007_TBL,
    B6205_TBL,
    include_bytes!("../../tables/6203.tbl"),
    MFPT_TBL,
];

/// A fixed band for the test kit's 2.8 kHz ring (`estimator_core::testing::RING_HZ`) that
/// times the entry of the NU1007 table's faults at 1000 N up to 6 Hz: its lower edge
/// completes `estimator::MIN_BAND_CYCLES` cycles over the unloading time `L/v − T`
/// (0.87 ms at 4 Hz, 0.58 ms at 6 Hz).
pub const KIT_BAND: BandSelect = BandSelect::Fixed {
    low_hz: 3600.0,
    high_hz: 7500.0,
};

/// `rel` from the workspace root (the folder above this crate).
pub fn root(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
}

/// The NU1007 table, parsed.
pub fn nu1007_table() -> Table<'static> {
    Table::from_bytes(NU1007_TBL).unwrap()
}

/// The bearing definition `tables/<file>` (e.g. `NU1007.toml`), loaded.
pub fn bearing(file: &str) -> Bearing {
    Bearing::load(&root("tables").join(file)).unwrap()
}

/// `tables/NU1007.toml`: the definition [`NU1007_TBL`] was built from.
pub fn nu1007() -> Bearing {
    bearing("NU1007.toml")
}
