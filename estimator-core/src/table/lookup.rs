//! Interpolation: forward (size → interval), inverse (interval → size), detection limit.
//!
//! Rules (also in `docs/table-format.md` §6):
//!
//! 1. Load and speed are bracketed on their axes (no extrapolation; a single-node axis accepts
//!    only its node). The up-to-four surrounding grid columns with non-zero bilinear weight
//!    are the *corners*.
//! 2. A size node `k` is *valid* at the query point when every corner holds a number there;
//!    its `e_k` is then the bilinear blend of the corners. Because each column is
//!    "sentinels, then non-decreasing numbers", the valid nodes are `k* .. n` and their `e_k`
//!    are non-decreasing.
//! 3. Each corner's own detection limit is where its `e` extrapolates to 0 from its first two
//!    numbers (slope 1 if they tie or only one exists), clamped to the size step below its
//!    first number. The query's detection limit `L_min` is the bilinear blend of the corners'
//!    limits (only used when `k* > 0`).
//! 4. `e(L)` at the query point is the piecewise-linear curve through `(L_min, 0)` (if
//!    `k* > 0` and `L_min < L_k*`) and `(L_k, e_k)` for `k ≥ k*`. Sizes below the curve's first
//!    point do not unload (`BelowDetectionLimit`). Forward and inverse use the same curve, so
//!    they are exact inverses of each other.

use super::{Axis, FaultKind, LookupError, Table, SENTINEL};

/// Whether [`SizeEstimate::size_m`] was clamped to an end of the measurable range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Clamp {
    /// Inside the table: interpolated.
    None,
    /// The interval is shorter than that of the smallest measurable tabulated size: the size is
    /// at most `size_m` (clamped to the low end, not extrapolated).
    Low,
    /// The interval is longer than that of the largest tabulated size: the size is at least
    /// `size_m` (clamped to the high end, not extrapolated).
    High,
}

/// Result of the inverse lookup [`Table::size_m`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeEstimate {
    /// Estimated fault size (arc length on the faulted raceway), m.
    pub size_m: f64,
    /// Whether the estimate was clamped to an end of the table.
    pub clamped: Clamp,
}

/// Lower node, upper node, weight of the upper node.
#[derive(Clone, Copy)]
struct Bracket(usize, usize, f64);

fn bracket(axis: Axis<'_>, x: f64) -> Option<Bracket> {
    let (first, last) = (axis.first()?, axis.last()?);
    if !(x >= first && x <= last) {
        return None;
    }
    let n = axis.len();
    if n == 1 {
        return Some(Bracket(0, 0, 0.0));
    }
    let j = first_true(0, n - 1, 0, |j| x <= axis.at(j + 1)).unwrap_or(n - 2);
    let (a, b) = (axis.at(j), axis.at(j + 1));
    Some(Bracket(j, j + 1, ((x - a) / (b - a)).clamp(0.0, 1.0)))
}

/// The query point's curve `e(L)` (rule 4): points are the optional head, then nodes `k*..`.
struct Curve<'t, 'a> {
    table: &'t Table<'a>,
    kind: usize,
    /// (load index, speed index, weight), `n` of them used.
    corners: [(usize, usize, f64); 4],
    /// The corners' weights in `f32`, for [`Curve::e_node`].
    weights: [f32; 4],
    n: usize,
    kstar: usize,
    head: Option<f64>,
}

impl<'t, 'a> Curve<'t, 'a> {
    fn corners(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.corners.iter().take(self.n).copied()
    }

    fn raw(&self, c: (usize, usize, f64), z: usize) -> u16 {
        self.table.raw(self.kind, c.0, c.1, z)
    }

    /// `e` at size node `z`, m: the corners' stored values blended with their weights.
    /// The blend is in `f32` (hardware on an M4F, where `f64` is software and this is the
    /// inner loop of every lookup): a sum of at most four stored values (`u16`) times
    /// weights in `[0, 1]` is within 0.01 of a stored unit of the exact blend, against the
    /// table's own rounding of half a unit (test `f32_blend_is_within_a_fiftieth_of_a_unit`).
    fn e_node(&self, z: usize) -> f64 {
        let mut sum = 0.0f32;
        for (c, &w) in self.corners().zip(&self.weights) {
            sum += w * f32::from(self.raw(c, z));
        }
        f64::from(sum) * self.table.resolution_m
    }

    /// Rule 3 for one corner whose first number is at `kc`.
    fn corner_limit(&self, c: (usize, usize, f64), kc: usize) -> f64 {
        let sizes = self.table.size_axis_m;
        let res = self.table.resolution_m;
        let (l1, e1) = (sizes.at(kc), f64::from(self.raw(c, kc)) * res);
        let slope = match sizes.get(kc + 1) {
            Some(l2) => {
                let s = (f64::from(self.raw(c, kc + 1)) * res - e1) / (l2 - l1);
                if s > 0.0 {
                    s
                } else {
                    1.0
                }
            }
            None => 1.0,
        };
        let below = match kc.checked_sub(1) {
            Some(k) => sizes.at(k),
            None => (2.0 * l1 - sizes.at(1)).max(0.0),
        };
        crate::num::clamp64(l1 - e1 / slope, below, l1)
    }

    fn new(
        table: &'t Table<'a>,
        kind: FaultKind,
        load_n: f64,
        speed_hz: f64,
    ) -> Result<Option<Self>, LookupError> {
        let ki = table
            .kind_index(kind)
            .ok_or(LookupError::KindMissing(kind))?;
        if !(load_n.is_finite() && speed_hz.is_finite()) {
            return Err(LookupError::NonFinite);
        }
        let (la, sa) = (table.load_axis_n, table.speed_axis_hz);
        let lb = bracket(la, load_n).ok_or(LookupError::LoadOutOfRange {
            load_n,
            min_n: la.first().unwrap_or(f64::NAN),
            max_n: la.last().unwrap_or(f64::NAN),
        })?;
        let sb = bracket(sa, speed_hz).ok_or(LookupError::SpeedOutOfRange {
            speed_hz,
            min_hz: sa.first().unwrap_or(f64::NAN),
            max_hz: sa.last().unwrap_or(f64::NAN),
        })?;
        let mut curve = Curve {
            table,
            kind: ki,
            corners: [(0, 0, 0.0); 4],
            weights: [0.0; 4],
            n: 0,
            kstar: 0,
            head: None,
        };
        for (li, wl) in [(lb.0, 1.0 - lb.2), (lb.1, lb.2)] {
            for (si, ws) in [(sb.0, 1.0 - sb.2), (sb.1, sb.2)] {
                let w = wl * ws;
                if w > 0.0 {
                    if let (Some(slot), Some(wf)) = (
                        curve.corners.get_mut(curve.n),
                        curve.weights.get_mut(curve.n),
                    ) {
                        *slot = (li, si, w);
                        *wf = w as f32;
                        curve.n += 1;
                    }
                }
            }
        }
        let nz = table.size_axis_m.len();
        let mut limit = 0.0;
        let corners = curve.corners;
        for c in corners.into_iter().take(curve.n) {
            let Some(kc) = (0..nz).find(|&z| curve.raw(c, z) != SENTINEL) else {
                return Ok(None);
            };
            curve.kstar = curve.kstar.max(kc);
            limit += c.2 * curve.corner_limit(c, kc);
        }
        let lk = table.size_axis_m.at(curve.kstar);
        if curve.kstar > 0 && limit < lk {
            curve.head = Some(limit.max(0.0));
        }
        Ok(Some(curve))
    }

    fn len(&self) -> usize {
        self.table.size_axis_m.len() - self.kstar + usize::from(self.head.is_some())
    }

    /// Point `i` of the curve: (size m, e m).
    fn point(&self, i: usize) -> (f64, f64) {
        let k = match (self.head, i) {
            (Some(l), 0) => return (l, 0.0),
            (Some(_), i) => self.kstar + i - 1,
            (None, i) => self.kstar + i,
        };
        (self.table.size_axis_m.at(k), self.e_node(k))
    }

    /// The size of point `i`, m (without blending its `e`).
    fn size_at(&self, i: usize) -> f64 {
        match (self.head, i) {
            (Some(l), 0) => l,
            (Some(_), i) => self.table.size_axis_m.at(self.kstar + i - 1),
            (None, i) => self.table.size_axis_m.at(self.kstar + i),
        }
    }

    /// Detection limit as the table can measure it: max(first point, smallest size), m.
    fn limit(&self) -> f64 {
        self.size_at(0).max(self.table.size_axis_m.at(0))
    }

    /// `e` at size `x` (x ≥ first point and within the size axis).
    fn e_at(&self, x: f64) -> Option<f64> {
        let n = self.len();
        if n == 1 {
            return Some(self.point(0).1);
        }
        let i = first_true(0, n - 1, 0, |i| x <= self.size_at(i + 1))?;
        let ((la, ea), (lb, eb)) = (self.point(i), self.point(i + 1));
        Some(ea + (eb - ea) * ((x - la) / (lb - la)))
    }

    /// The midpoint of `{L : e(L) = e}` for `first.e ≤ e ≤ last.e` (plateaus from
    /// quantisation ties give their centre).
    fn invert(&self, e: f64) -> f64 {
        let n = self.len();
        let cross = |i: usize, tie_high: bool| {
            let ((la, ea), (lb, eb)) = (self.point(i), self.point(i + 1));
            if eb > ea {
                la + (lb - la) * ((e - ea) / (eb - ea))
            } else if tie_high {
                lb
            } else {
                la
            }
        };
        let m = n.saturating_sub(1);
        let first_at_least = first_true(0, m, 0, |i| self.point(i + 1).1 >= e);
        let lo = first_at_least.map_or(self.size_at(0), |i| cross(i, false));
        // The last `i` with `e_i ≤ e`: one before the first with `e_i > e`. Up to the first
        // point at least `e` every point is at most `e` (`e_0 ≤ e` is the caller's), so the
        // search starts there, where plateaus from quantisation ties are short.
        let from = first_at_least.map_or(0, |i| i + 1);
        let hi = match first_true(from, m, 2, |i| self.point(i).1 > e) {
            Some(0) => None,
            Some(j) => Some(j - 1),
            None => m.checked_sub(1),
        }
        .map_or(self.size_at(0), |i| cross(i, true));
        0.5 * (lo + hi)
    }
}

/// The first `i` in `from..n` for which `pred(i)` holds, for a `pred` that is false and then
/// true over the range (axes, the curve's sizes and its `e` are non-decreasing): what
/// `(from..n).find(pred)` gives. It looks at the first `probe` indices in turn, then bisects
/// the rest: `⌈log₂ n⌉` evaluations, or one or two for a search that starts next to its
/// answer. Each evaluation of `e` blends up to four grid columns.
fn first_true(from: usize, n: usize, probe: usize, pred: impl Fn(usize) -> bool) -> Option<usize> {
    let mut lo = from;
    while lo < n && lo < from + probe {
        if pred(lo) {
            return Some(lo);
        }
        lo += 1;
    }
    let mut hi = n;
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    (lo < n).then_some(lo)
}

const NO_SIZE: LookupError = LookupError::BelowDetectionLimit {
    min_size_m: f64::INFINITY,
};

/// The table at one load and speed, for one fault kind: the curve `e(L)` of rule 4, which
/// every lookup at that load and speed reads ([`Table::at`]). Building it brackets the load
/// and speed and finds the corners' detection limits; each lookup on it then costs two
/// bisections over the size axis. So a caller that needs several sizes or intervals at one
/// load and speed builds it once.
pub struct SizeCurve<'t, 'a> {
    table: &'t Table<'a>,
    speed_hz: f64,
    /// `None` if no tabulated size unloads here.
    curve: Option<Curve<'t, 'a>>,
}

impl SizeCurve<'_, '_> {
    /// Forward lookup at this load and speed: see [`Table::interval_s`].
    pub fn interval_s(&self, size_m: f64) -> Result<f64, LookupError> {
        if !size_m.is_finite() {
            return Err(LookupError::NonFinite);
        }
        let sizes = self.table.size_axis_m;
        let (min_m, max_m) = (sizes.at(0), sizes.at(sizes.len() - 1));
        if !(size_m >= min_m && size_m <= max_m) {
            return Err(LookupError::SizeOutOfRange {
                size_m,
                min_m,
                max_m,
            });
        }
        let curve = self.curve.as_ref().ok_or(NO_SIZE)?;
        let below = LookupError::BelowDetectionLimit {
            min_size_m: curve.limit(),
        };
        if size_m < curve.size_at(0) {
            return Err(below);
        }
        let e = curve.e_at(size_m).ok_or(below)?;
        Ok(e / self.table.geometry.surface_speed_m_s(self.speed_hz))
    }

    /// Inverse lookup at this load and speed: see [`Table::size_m`].
    pub fn size_m(&self, interval_s: f64) -> Result<SizeEstimate, LookupError> {
        if !interval_s.is_finite() {
            return Err(LookupError::NonFinite);
        }
        if interval_s <= 0.0 {
            return Err(LookupError::NonPositiveInterval);
        }
        let curve = self.curve.as_ref().ok_or(NO_SIZE)?;
        let e = interval_s * self.table.geometry.surface_speed_m_s(self.speed_hz);
        let sizes = self.table.size_axis_m;
        let (first, last) = (curve.point(0), curve.point(curve.len() - 1));
        let (low, high) = (
            SizeEstimate {
                size_m: curve.limit(),
                clamped: Clamp::Low,
            },
            SizeEstimate {
                size_m: sizes.at(sizes.len() - 1),
                clamped: Clamp::High,
            },
        );
        Ok(if e < first.1 {
            low
        } else if e > last.1 {
            high
        } else {
            let size_m = curve.invert(e);
            if size_m < sizes.at(0) {
                low
            } else {
                SizeEstimate {
                    size_m: size_m.min(last.0),
                    clamped: Clamp::None,
                }
            }
        })
    }

    /// Smallest measurable fault size at this load and speed, m: see
    /// [`Table::detection_limit_m`].
    pub fn detection_limit_m(&self) -> f64 {
        self.curve.as_ref().map_or(f64::INFINITY, |c| c.limit())
    }
}

impl Table<'_> {
    /// The table at radial load `load_n` (N) and shaft speed `speed_hz` (Hz) for `kind`,
    /// for several lookups there. Errors: `KindMissing`, `NonFinite`, `*OutOfRange` (no
    /// extrapolation).
    pub fn at(
        &self,
        kind: FaultKind,
        load_n: f64,
        speed_hz: f64,
    ) -> Result<SizeCurve<'_, '_>, LookupError> {
        Ok(SizeCurve {
            table: self,
            speed_hz,
            curve: Curve::new(self, kind, load_n, speed_hz)?,
        })
    }

    /// Forward lookup: the dual-impulse interval (lose → regain compression), s, of a
    /// `kind` fault of `size_m` (m) at radial load `load_n` (N) and shaft speed `speed_hz`
    /// (Hz): multilinear in load and speed, piecewise-linear in size, on `e`, then
    /// `T = e / v(speed)`. Errors: `KindMissing`, `NonFinite`, `*OutOfRange` (no
    /// extrapolation), `BelowDetectionLimit` if the element does not unload there.
    pub fn interval_s(
        &self,
        kind: FaultKind,
        load_n: f64,
        speed_hz: f64,
        size_m: f64,
    ) -> Result<f64, LookupError> {
        if !size_m.is_finite() {
            return Err(LookupError::NonFinite);
        }
        self.at(kind, load_n, speed_hz)?.interval_s(size_m)
    }

    /// Inverse lookup: fault size from a measured interval `interval_s` (s) at `load_n` (N),
    /// `speed_hz` (Hz). Interpolates `e` in load and speed at every size node, then inverts
    /// the non-decreasing curve `e(L)` at `e = T · v(speed)` (ties: centre of the plateau).
    /// Beyond the curve's ends the size is clamped and flagged ([`Clamp`]), never
    /// extrapolated. `BelowDetectionLimit { min_size_m: ∞ }` if no tabulated size unloads.
    pub fn size_m(
        &self,
        kind: FaultKind,
        load_n: f64,
        speed_hz: f64,
        interval_s: f64,
    ) -> Result<SizeEstimate, LookupError> {
        if !interval_s.is_finite() {
            return Err(LookupError::NonFinite);
        }
        self.at(kind, load_n, speed_hz)?.size_m(interval_s)
    }

    /// Smallest measurable fault size, m, at `load_n` (N) and `speed_hz` (Hz): where the
    /// interpolated `e` reaches 0 between the last size node that does not unload and the
    /// first that does (rule 3), or the smallest tabulated size if every node unloads;
    /// `f64::INFINITY` if none does.
    pub fn detection_limit_m(
        &self,
        kind: FaultKind,
        load_n: f64,
        speed_hz: f64,
    ) -> Result<f64, LookupError> {
        Ok(self.at(kind, load_n, speed_hz)?.detection_limit_m())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::testing::Lcg;

    /// `first_true` finds what a linear search finds, for every start, probe and step.
    #[test]
    fn first_true_is_the_linear_search() {
        for n in 0..40 {
            for step in 0..=n {
                let pred = |i: usize| i >= step;
                for from in 0..=n.min(step) {
                    for probe in [0, 1, 2, 5] {
                        let want = (from..n).find(|&i| pred(i));
                        assert_eq!(first_true(from, n, probe, pred), want, "{n} {step} {from}");
                    }
                }
            }
        }
    }

    /// `e_node`'s `f32` blend against the same blend in `f64`, at every size node of
    /// 2000 random loads and speeds of every shipped table: within 1/50 of a stored unit
    /// (the table itself rounds to half a unit).
    #[test]
    fn f32_blend_is_within_a_fiftieth_of_a_unit() {
        let tables: [&[u8]; 5] = [
            include_bytes!("../../../tables/NU1007.tbl"),
            include_bytes!("../../../tables/6205.tbl"),
            include_bytes!("../../../tables/6203.tbl"),
            include_bytes!("../../../tables/MFPT.tbl"),
            include_bytes!("../../../tables/HIT-SM.tbl"),
        ];
        let mut rng = Lcg(3);
        let mut worst = 0.0f64;
        for bytes in tables {
            let table = Table::from_bytes(bytes).unwrap();
            let (la, sa) = (table.load_axis_n(), table.speed_axis_hz());
            let span = |a: Axis<'_>, u: f64| {
                let (lo, hi) = (a.first().unwrap(), a.last().unwrap());
                lo + (hi - lo) * (u + 0.5)
            };
            for kind in table.kinds() {
                for _ in 0..400 {
                    let (q, n) = (span(la, rng.uniform()), span(sa, rng.uniform()));
                    let Some(curve) = Curve::new(&table, kind, q, n).unwrap() else {
                        continue;
                    };
                    for z in 0..table.size_axis_m().len() {
                        let exact: f64 = curve
                            .corners()
                            .map(|c| c.2 * f64::from(curve.raw(c, z)))
                            .sum();
                        let got = curve.e_node(z) / table.resolution_m;
                        worst = worst.max((got - exact).abs());
                    }
                }
            }
        }
        assert!(worst < 0.02, "worst {worst} stored units");
    }
}
