//! [`Axis`]: a zero-copy view of one grid axis stored as little-endian `f64`s.

use core::fmt;

/// One grid axis of a [`Table`](super::Table): a strictly increasing list of `f64` values
/// read in place from the table bytes (little-endian, 8 bytes each). Units depend on the
/// axis: N for load, Hz for speed, m for size.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Axis<'a> {
    /// Length is a multiple of 8 (checked when the table is parsed).
    bytes: &'a [u8],
}

impl<'a> Axis<'a> {
    /// Wrap `bytes`; the caller guarantees `bytes.len() % 8 == 0`.
    pub(crate) const fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.bytes.len() / 8
    }

    /// `true` if the axis has no nodes (never the case for a validated table).
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// Node `i`, or `None` past the end.
    pub fn get(&self, i: usize) -> Option<f64> {
        let start = i.checked_mul(8)?;
        let chunk = self.bytes.get(start..start.checked_add(8)?)?;
        Some(le_f64(chunk))
    }

    /// Smallest node.
    pub fn first(&self) -> Option<f64> {
        self.get(0)
    }

    /// Largest node.
    pub fn last(&self) -> Option<f64> {
        self.len().checked_sub(1).and_then(|i| self.get(i))
    }

    /// All nodes, in increasing order.
    pub fn iter(&self) -> impl Iterator<Item = f64> + Clone + 'a {
        self.bytes.chunks_exact(8).map(le_f64)
    }

    /// Node `i`, or NaN past the end (internal: indices come from the axis itself).
    pub(crate) fn at(&self, i: usize) -> f64 {
        self.get(i).unwrap_or(f64::NAN)
    }
}

/// Decode up to 8 little-endian bytes as an `f64` (exactly 8 are always passed).
fn le_f64(chunk: &[u8]) -> f64 {
    let mut b = [0u8; 8];
    for (dst, src) in b.iter_mut().zip(chunk) {
        *dst = *src;
    }
    f64::from_le_bytes(b)
}

impl fmt::Debug for Axis<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}
