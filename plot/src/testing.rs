//! Helpers for the figure tests of the crates that draw with the kit (feature `testing`): a
//! fresh output folder and a check that a file is a PNG with something in it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The eight bytes every PNG file starts with.
pub const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// A fresh, empty directory under the system temp dir (or under `$SPALLGAUGE_PLOT_DIR`, kept,
/// to look at the figures).
pub fn out_dir(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    if let Some(d) = std::env::var_os("SPALLGAUGE_PLOT_DIR") {
        let d = PathBuf::from(d);
        std::fs::create_dir_all(&d).unwrap();
        return d;
    }
    let d = std::env::temp_dir().join(format!(
        "spallgauge-plot-{name}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Panics unless `p` is a PNG file of more than 1000 bytes.
pub fn assert_png(p: &Path) {
    let bytes = std::fs::read(p).unwrap();
    assert!(
        bytes.len() > 1000,
        "{} is only {} bytes",
        p.display(),
        bytes.len()
    );
    assert_eq!(bytes[..8], PNG_SIGNATURE);
}

/// A PNG path in a folder that does not exist, so that writing it fails in the backend.
pub fn unwritable_png() -> PathBuf {
    std::env::temp_dir()
        .join("spallgauge-no-such-dir-xyz")
        .join("a")
        .join("x.png")
}
