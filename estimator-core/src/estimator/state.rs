//! The estimator's private pieces of state that are not a stage of their own: the input
//! checks' buckets, a running mean, the memory the speed search and the captures share, and
//! a capture waiting for its last sample.

use super::{SpeedSearch, DEFAULT_HIST, HEALTH_WINDOW_S};

/// Non-finite and clipped samples counted in one input-check bucket ([`HEALTH_WINDOW_S`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Health {
    pub(super) nonfinite: u32,
    pub(super) clipped: u32,
}

impl Health {
    pub(super) const ZERO: Self = Self {
        nonfinite: 0,
        clipped: 0,
    };
}

/// Samples per input-check bucket at `fs_hz` ([`HEALTH_WINDOW_S`]), at least 1.
pub(super) fn health_span(fs_hz: f32) -> u32 {
    (HEALTH_WINDOW_S * fs_hz).clamp(1.0, 1e9) as u32
}

/// A mean over the first [`RunningMean::SPAN`] values, then an exponential mean over about
/// the last `SPAN` (it forgets a value with weight `1 − 1/SPAN` per new one): about as many
/// as the default interval history holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RunningMean {
    pub(super) mean: f32,
    count: u32,
}

impl RunningMean {
    const SPAN: u32 = DEFAULT_HIST as u32;
    pub(super) const EMPTY: Self = Self {
        mean: 0.0,
        count: 0,
    };

    /// Add `x` (a non-finite one is ignored).
    pub(super) fn push(&mut self, x: f32) {
        if x.is_finite() {
            self.count = self.count.saturating_add(1);
            self.mean += (x - self.mean) / self.count.min(Self::SPAN) as f32;
        }
    }
}

/// Memory the estimator uses in turn: while the speed is searched ([`Config::speed_span`],
/// after the band is chosen) no pulse is captured; then the capture's envelope.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub(super) enum Work<const PULSE: usize> {
    Speed(SpeedSearch),
    Capture([f32; PULSE]),
}

impl<const PULSE: usize> Work<PULSE> {
    /// Become an all-zero capture buffer, in place where it is one already.
    pub(super) fn clear_capture(&mut self) {
        match self {
            Work::Capture(c) => c.fill(0.0),
            Work::Speed(_) => self.end_speed_search(),
        }
    }

    /// The end of a speed search: the memory becomes the capture buffer. Apart (and never
    /// inlined): the new variant is built on the stack (≈ 2 KB at `PULSE` 512), a frame only
    /// an estimator that searched pays, once.
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub(super) fn end_speed_search(&mut self) {
        *self = Work::Capture([0.0; PULSE]);
    }
}

/// A triggered capture: while `end` is `None` it watches the envelope until `watch_end`
/// for its anchor (the impact: the largest value after the trigger); then `end` is its last
/// full-rate sample index. `len` is its length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Pending {
    pub(super) watch_end: u64,
    pub(super) anchor: u64,
    pub(super) anchor_value: f32,
    pub(super) valley: f32,
    pub(super) end: Option<u64>,
    pub(super) len: usize,
}
