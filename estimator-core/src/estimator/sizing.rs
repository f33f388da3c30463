//! The table inversion of a median interval: the size, its status, its bounds and, for a
//! load range, the sizes at the range's ends (docs/model.md §7), in `f32` (`table::Real`).
//!
//! Apart from the generic estimator, and not generic itself, so it is compiled once, in this
//! crate, whatever capacities the estimator is built with: a firmware build can optimise it
//! for size while the generic hot path is optimised for speed (`firmware/Cargo.toml`). The
//! entry points are not inlined, so they keep that optimisation in a link-time-optimised
//! image.

use super::{
    Config, Status, CAPTURE_MARGIN_S, KEEP_SHAPE, LONG_CAPTURE, MIN_BAND_CYCLES, WEAK_ENTRY,
    WEAK_ENTRY_ARC,
};
use crate::table::{Axis, Clamp, FaultKind, LookupError, SizeCurve, Table};
use crate::template::Entry;

/// A size read from the table, with what the estimate reports beside it.
pub(super) struct Reading {
    /// The size, m.
    pub size_m: f32,
    /// `Ok`, or where the size was clamped to an end of the table.
    pub status: Status,
    /// The bounds ([`bounds`]), m.
    pub low_m: Option<f32>,
    pub high_m: Option<f32>,
    /// The sizes at the ends of [`Config::load_range_n`], m.
    pub range_m: Option<(f32, f32)>,
}

/// The table at the configured load and speed, for `kind`.
#[inline(never)]
pub(super) fn here<'t>(
    table: &'t Table<'_>,
    cfg: &Config,
    kind: FaultKind,
) -> Result<SizeCurve<'t, 't, f32>, LookupError> {
    table.at(kind, cfg.load_n, cfg.shaft_hz)
}

/// The size of median interval `t` (s) at `here`, with its bounds from the interval's
/// per-pulse `spread` (s) over `used` pulses and the configured load and speed tolerances,
/// timed in `band_hz` from a capture whose values are `cell_s` (s) apart where it is a long
/// one (0 for a full-rate capture).
#[inline(never)]
#[allow(clippy::too_many_arguments)] // the estimate's inputs, read once; a struct would be built for this call only
pub(super) fn size(
    table: &Table<'_>,
    cfg: &Config,
    kind: FaultKind,
    here: Result<SizeCurve<'_, '_, f32>, LookupError>,
    t: f32,
    spread: f32,
    used: usize,
    band_hz: Option<(f32, f32)>,
    cell_s: f32,
) -> Result<Reading, LookupError> {
    let here = here?;
    let s = here.size_m(t)?;
    let v = table.geometry().surface_speed_m_s(f64::from(cfg.shaft_hz)) as f32;
    let cycles = band_hz.map(|(low_hz, _)| band_cycles(low_hz, s.size_m, v, t));
    let resolved = cycles.is_none_or(|c| c >= MIN_BAND_CYCLES);
    let status = match s.clamped {
        Clamp::None if !resolved => Status::BandLimited,
        Clamp::None => Status::Ok,
        Clamp::Low => Status::BelowDetectionLimit,
        Clamp::High => Status::OutsideTable,
    };
    // A long capture times each event to within half a cell.
    let bias_s = band_hz.map_or(0.0, |b| super::timing_bias_s(b, !resolved)) + 0.5 * cell_s;
    // The entry is read early, the interval long, by more in a band whose lower edge
    // completes few cycles over the unloading: the shorter side of the bounds carries that.
    let early_s = match (band_hz, cycles) {
        (Some(b), Some(c)) => early_entry_bias_s(b, c).max(bias_s - 0.5 * cell_s) + 0.5 * cell_s,
        _ => bias_s,
    };
    let (low_m, high_m) = bounds(table, cfg, kind, t, spread, used, (early_s, bias_s));
    let range_m = cfg.load_range_n.and_then(|(q_lo, q_hi)| {
        let at = |q: f32| {
            let q = clamp_to(table.load_axis_n(), q);
            let s = table.at(kind, q, cfg.shaft_hz).and_then(|h| h.size_m(t));
            s.ok().map(|s| s.size_m)
        };
        at(q_lo).zip(at(q_hi))
    });
    Ok(Reading {
        size_m: s.size_m,
        status,
        low_m,
        high_m,
        range_m,
    })
}

/// The cycles a band whose lower edge is `low_hz` completes while the element rolls
/// compressed inside a spall of `size_m` (m) crossed at surface speed `v` (m/s) in interval
/// `t` (s), `f_low·(L/v − t)`: the band times the entry where it is at least
/// [`MIN_BAND_CYCLES`].
fn band_cycles(low_hz: f32, size_m: f32, v: f32, t: f32) -> f32 {
    low_hz * (size_m / v - t)
}

/// The capture's shape for a table, sample rate `fs` (Hz), shaft speed (Hz), detection
/// decimation `d` and capture length `pulse` ([`Estimator::update_max_gap`](super::Estimator)).
pub(super) struct CaptureShape {
    /// What the capture holds before its anchor, s.
    pub room_s: f32,
    /// The gap it needs to hold: the table's largest size crossed at the surface speed,
    /// +10 %, s.
    pub need_s: f32,
    /// The longest admissible gap, s.
    pub max_gap_s: f32,
    /// Samples before and after the anchor.
    pub pre: usize,
    pub post: usize,
    /// The template's length for the new shape, samples.
    pub template_len: usize,
    /// Whether the current shape `(pre, post)` is kept ([`KEEP_SHAPE`]).
    pub kept: bool,
}

/// The capture's cell (signal samples per captured value) and its shape, in cells: the full
/// rate (cell 1) where `pulse` samples hold the table's longest interval; else the smallest
/// cell up to [`LONG_CAPTURE`] whose captures of `pulse/2` cells hold it (a long capture,
/// [`crate::long_capture`]; half, because the ring of `pulse` cells also holds the wait for
/// the impact, up to the longest gap after the trigger, before the capture completes: the
/// full-rate ring is `2·pulse` long for the same reason; the anchor is known to within a
/// cell). `cell_now` is the cell in use: only its shape can be kept, and it is kept while it
/// holds the interval and is at most a quarter larger than the smallest (and a long capture
/// returns to the full rate only with [`FULL_RATE_SPARE`] to spare), so that a speed read
/// with jitter near a threshold does not switch the cell, and restart the template, at
/// every reading.
#[inline(never)]
#[allow(clippy::too_many_arguments)] // capture_shape's inputs and the cell in use
pub(super) fn capture_cell_and_shape(
    table: &Table<'_>,
    fs: f32,
    shaft_hz: f32,
    d: u32,
    pulse: usize,
    current: (usize, usize),
    has_template: bool,
    cell_now: u32,
) -> (u32, CaptureShape) {
    let at = |cell: u32| {
        let (fs_c, d_c, pulse_c) = if cell <= 1 {
            (fs, d, pulse)
        } else {
            (fs / cell as f32, 1, pulse / 2)
        };
        let keep = has_template && cell == cell_now;
        capture_shape(table, fs_c, shaft_hz, d_c, pulse_c, current, keep)
    };
    let mut cell = 1;
    loop {
        let shape = at(cell);
        // From a long capture, the full rate only with room to spare.
        let spare = if cell == 1 && cell_now > 1 {
            FULL_RATE_SPARE
        } else {
            1.0
        };
        if shape.need_s > spare * shape.room_s && cell < LONG_CAPTURE {
            cell += 1;
        } else if cell > 1 && cell_now > cell && cell_now <= cell + cell / 4 {
            // The cell in use holds it too (it is larger) and is not much larger: kept.
            cell = cell_now;
        } else {
            return (cell, shape);
        }
    }
}

/// A long capture returns to the full rate once the full-rate capture holds the table's
/// longest interval with this much to spare (its room × this ≥ the need).
pub(super) const FULL_RATE_SPARE: f32 = 0.9;

/// The capture's shape: it reaches the longest admissible gap (the largest tabulated size
/// crossed at the surface speed, `T ≤ L/v`, +10 %, limited to what the capture holds) plus
/// a margin ([`CAPTURE_MARGIN_S`] and the decimation) before its anchor, the impact, and
/// that margin after it. The current shape `current` is kept while the gap it holds is within
/// [`KEEP_SHAPE`] of the needed one (`has_template`: there is a template to keep).
#[inline(never)]
fn capture_shape(
    table: &Table<'_>,
    fs: f32,
    shaft_hz: f32,
    d: u32,
    pulse: usize,
    current: (usize, usize),
    has_template: bool,
) -> CaptureShape {
    let v = table.geometry().surface_speed_m_s(f64::from(shaft_hz));
    let l = table.size_axis_m().last().unwrap_or(0.0);
    let margin = crate::num::clamp(libm::ceilf(CAPTURE_MARGIN_S * fs), 1.0, pulse as f32) as usize;
    let d = d.max(1) as usize;
    let post = (margin + d).min(pulse / 4);
    let room = pulse.saturating_sub(post + margin + 2 * d + 2).max(8);
    let room_s = room as f32 / fs;
    let t = (1.1 * l / v) as f32;
    let mut max_gap_s = if t.is_finite() && t > 0.0 {
        t.min(room_s)
    } else {
        room_s
    };
    let need = max_gap_s * fs;
    let gap = crate::num::clamp(libm::ceilf(need), 1.0, room as f32) as usize;
    let pre = (gap + margin + d + 1).min(pulse.saturating_sub(1 + post));
    // The gap the current shape holds before the impact.
    let held = current.0.saturating_sub(margin + d + 1) as f32;
    let kept = post == current.1
        && has_template
        && (pre == current.0 || (held >= KEEP_SHAPE.0 * need && held <= KEEP_SHAPE.1 * need));
    if kept {
        // The template is in samples before the impact: it stays valid across a speed
        // change that leaves the capture's shape alone (the gap moves by the speed change,
        // within the per-pulse window).
        max_gap_s = max_gap_s.min(held / fs);
    }
    CaptureShape {
        room_s,
        need_s: if t.is_finite() && t > 0.0 { t } else { 0.0 },
        max_gap_s,
        pre,
        post,
        template_len: pre.saturating_sub(d + 1).max(1),
        kept,
    }
}

/// True if the entry is weak ([`WEAK_ENTRY`]) and the interval `t` (s), read as an arc
/// length at the surface speed of `shaft_hz`, is shorter than [`WEAK_ENTRY_ARC`] of the
/// table's detection limit `here`: a pit too small to unload the element also shows an
/// event where the element starts to drop in and one at its exit, at about that spacing.
#[inline(never)]
pub(super) fn weak_entry_below_limit(
    table: &Table<'_>,
    entry: Entry,
    here: &Result<SizeCurve<'_, '_, f32>, LookupError>,
    shaft_hz: f32,
    t: f32,
) -> bool {
    let (Entry::Found { prominence, .. }, Ok(h)) = (entry, here) else {
        return false;
    };
    let v = table.geometry().surface_speed_m_s(f64::from(shaft_hz)) as f32;
    prominence < WEAK_ENTRY && v * t < WEAK_ENTRY_ARC * h.detection_limit_m()
}

/// Size bounds: the extreme sizes over the corners of `interval − u_early … interval +
/// u_late`, `load ± tol`, `speed ± tol` (load and speed clamped to the table), with
/// `u = 2·1.2533·σ/√n + timing_tolerance_s + bias` (≈ 95 % interval of the median of `n`
/// intervals of per-pulse spread `σ`, plus the systematic timing uncertainties: the
/// configured one and the band's, `bias_s = (early, late)`: an entry read early makes the
/// interval long, so the shorter side carries [`early_entry_bias_s`]). A corner whose
/// interval is below the detection limit contributes the detection limit.
fn bounds(
    table: &Table<'_>,
    c: &Config,
    kind: FaultKind,
    t: f32,
    spread: f32,
    used: usize,
    (early_s, late_s): (f32, f32),
) -> (Option<f32>, Option<f32>) {
    let n = used.max(1) as f32;
    let u = 2.0 * 1.2533 * spread / crate::num::sqrtf(n) + c.timing_tolerance_s;
    let (q, f) = (c.load_n, c.shaft_hz);
    let (tq, tf) = (c.load_tolerance, c.speed_tolerance);
    // The load's corners: the given range, or the load ± its tolerance.
    let (q_lo, q_hi) = c.load_range_n.unwrap_or((q * (1.0 - tq), q * (1.0 + tq)));
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    let mut take = |at: &Result<SizeCurve<'_, '_, f32>, LookupError>, tt: f32, shorter: bool| {
        let Ok(at) = at else {
            return;
        };
        let size = match at.size_m(tt) {
            Ok(s) => Some(s.size_m),
            Err(_) if shorter => Some(at.detection_limit_m()),
            Err(_) => None,
        };
        if let Some(s) = size.filter(|s| s.is_finite()) {
            lo = lo.min(s);
            hi = hi.max(s);
        }
    };
    // Loads: both ends of the range and, for a range, the table's load nodes inside it
    // (at the light end of a wide range the element may not unload at all: that load
    // then says nothing, the lightest one that does bounds the size).
    let nodes = table
        .load_axis_n()
        .iter()
        .map(|x| x as f32)
        .filter(|&x| c.load_range_n.is_some() && x > q_lo && x < q_hi);
    let ends = [q_lo, q_hi];
    for qq in ends.into_iter().chain(nodes) {
        let qq = clamp_to(table.load_axis_n(), qq);
        for df in [-1.0, 1.0] {
            let ff = clamp_to(table.speed_axis_hz(), f * (1.0 + df * tf));
            let at = table.at(kind, qq, ff);
            take(&at, t - u - early_s, true);
            take(&at, t + u + late_s, false);
        }
    }
    let fin = |x: f32| x.is_finite().then_some(x);
    (fin(lo), fin(hi))
}

/// `x` clamped to the range of `axis` (its ends rounded to `f32`, as the lookup reads them).
fn clamp_to(axis: Axis<'_>, x: f32) -> f32 {
    let end = |e: Option<f64>| e.map_or(x, |e| e as f32);
    let (lo, hi) = (end(axis.first()), end(axis.last()));
    crate::num::clamp(x, lo.min(hi), hi.max(lo))
}

/// The shortest dual-impulse interval a band `(low, high)` (Hz) resolves at `fs_hz`, s
/// ([`RESOLUTION_PER_INVERSE_BAND`](super::RESOLUTION_PER_INVERSE_BAND) inverse widths, at least [`MIN_RESOLVED_SAMPLES`](super::MIN_RESOLVED_SAMPLES);
/// [`Status::BelowResolution`]).
pub fn resolution_s(fs_hz: f32, (low_hz, high_hz): (f32, f32)) -> f32 {
    (super::RESOLUTION_PER_INVERSE_BAND / (high_hz - low_hz))
        .max(super::MIN_RESOLVED_SAMPLES / fs_hz)
}

/// The systematic timing uncertainty of the entry in a band `(low, high)` (Hz), s: it
/// widens the size bounds. [`BIAS_PER_INVERSE_BAND`](super::BIAS_PER_INVERSE_BAND) inverse widths where the band times the
/// entry, two where it does not (`band_limited`, [`Status::BandLimited`]; model recordings:
/// up to 1.7 there).
pub fn timing_bias_s((low_hz, high_hz): (f32, f32), band_limited: bool) -> f32 {
    let per = if band_limited {
        2.0
    } else {
        super::BIAS_PER_INVERSE_BAND
    };
    per / (high_hz - low_hz)
}

/// How early the entry may be read in a band `(low, high)` (Hz) that completes `cycles`
/// periods of its lower edge over the unloading (`f_low·(L/v − T)`), s: the lower side of the
/// size bounds. [`EARLY_ENTRY_PER_INVERSE_BAND`](super::EARLY_ENTRY_PER_INVERSE_BAND)
/// inverse widths below [`EARLY_ENTRY_CYCLES`](super::EARLY_ENTRY_CYCLES) cycles, where a
/// ball's smooth unloading still pulls the entry's envelope early (or its entering into the
/// spall, half the unloading before the loss, is what pairs), else
/// [`BIAS_PER_INVERSE_BAND`](super::BIAS_PER_INVERSE_BAND) as on the later side.
pub fn early_entry_bias_s((low_hz, high_hz): (f32, f32), cycles: f32) -> f32 {
    let per = if cycles < super::EARLY_ENTRY_CYCLES {
        super::EARLY_ENTRY_PER_INVERSE_BAND
    } else {
        super::BIAS_PER_INVERSE_BAND
    };
    per / (high_hz - low_hz)
}
