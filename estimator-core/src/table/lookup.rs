//! Interpolation: forward (size → interval), inverse (interval → size), detection limit.
//!
//! Rules (also in `docs/table-format.md` §8):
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

use super::{Axis, FaultKind, LookupError, Real, Table, SENTINEL};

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

/// Result of the inverse lookup [`Table::size_m`] (in `f64`) or [`SizeCurve::size_m`] (in
/// the curve's precision `R`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeEstimate<R = f64> {
    /// Estimated fault size (arc length on the faulted raceway), m.
    pub size_m: R,
    /// Whether the estimate was clamped to an end of the table.
    pub clamped: Clamp,
}

/// Node `i` of `axis`, rounded to `R`.
#[inline]
fn node<R: Real>(axis: Axis<'_>, i: usize) -> R {
    R::from_f64(axis.at(i))
}

/// `x` limited to `[lo, hi]` (a NaN stays NaN), as `f64::clamp` where that does not panic
/// (`crate::num::clamp`).
#[inline]
fn clamp<R: Real>(x: R, lo: R, hi: R) -> R {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// Lower node, upper node, weight of the upper node.
#[derive(Clone, Copy)]
struct Bracket<R>(usize, usize, R);

fn bracket<R: Real>(axis: Axis<'_>, x: R) -> Option<Bracket<R>> {
    let (first, last) = (R::from_f64(axis.first()?), R::from_f64(axis.last()?));
    if !(x >= first && x <= last) {
        return None;
    }
    let n = axis.len();
    if n == 1 {
        return Some(Bracket(0, 0, R::ZERO));
    }
    let j = first_true(0, n - 1, 0, |j| x <= node(axis, j + 1)).unwrap_or(n - 2);
    let (a, b): (R, R) = (node(axis, j), node(axis, j + 1));
    let w = if b > a {
        clamp((x - a) / (b - a), R::ZERO, R::ONE)
    } else {
        R::ZERO
    };
    Some(Bracket(j, j + 1, w))
}

/// The query point's curve `e(L)` (rule 4): points are the optional head, then nodes `k*..`.
struct Curve<'t, 'a, R> {
    table: &'t Table<'a>,
    /// (payload index of the column's size node 0, weight), `n` of them used.
    corners: [(usize, R); 4],
    /// The corners' weights in `f32`, for [`Curve::e_node`].
    weights: [f32; 4],
    n: usize,
    kstar: usize,
    head: Option<R>,
    /// The table's resolution, m.
    res: R,
}

impl<'t, 'a, R: Real> Curve<'t, 'a, R> {
    fn corners(&self) -> impl Iterator<Item = (usize, R)> + '_ {
        self.corners.iter().take(self.n).copied()
    }

    /// Corner `c`'s stored value at size node `z`.
    #[inline]
    fn raw(&self, c: (usize, R), z: usize) -> u16 {
        self.table.stored(c.0 + z)
    }

    /// Size node `k`, m.
    fn size(&self, k: usize) -> R {
        node(self.table.size_axis_m, k)
    }

    /// Corner `c`'s `e` at size node `z`, m.
    fn e_corner(&self, c: (usize, R), z: usize) -> R {
        R::from_f32(f32::from(self.raw(c, z))) * self.res
    }

    /// `e` at size node `z`, m: the corners' stored values blended with their weights.
    /// The blend is in `f32` (hardware on an M4F, where `f64` is software and this is the
    /// inner loop of every lookup): a sum of at most four stored values (`u16`) times
    /// weights in `[0, 1]` is within 0.01 of a stored unit of the exact blend, against the
    /// table's own rounding of half a unit (test `f32_blend_is_within_a_fiftieth_of_a_unit`).
    fn e_node(&self, z: usize) -> R {
        let mut sum = 0.0f32;
        for (c, &w) in self.corners().zip(&self.weights) {
            sum += w * f32::from(self.raw(c, z));
        }
        R::from_f32(sum) * self.res
    }

    /// Rule 3 for one corner whose first number is at `kc`.
    fn corner_limit(&self, c: (usize, R), kc: usize) -> R {
        let (l1, e1) = (self.size(kc), self.e_corner(c, kc));
        let slope = match self.table.size_axis_m.get(kc + 1).map(R::from_f64) {
            Some(l2) if l2 > l1 => {
                let s = (self.e_corner(c, kc + 1) - e1) / (l2 - l1);
                if s > R::ZERO {
                    s
                } else {
                    R::ONE
                }
            }
            _ => R::ONE,
        };
        let below = match kc.checked_sub(1) {
            Some(k) => self.size(k),
            None => (R::TWO * l1 - self.size(1)).max(R::ZERO),
        };
        clamp(l1 - e1 / slope, below, l1)
    }

    fn new(
        table: &'t Table<'a>,
        kind: FaultKind,
        load_n: R,
        speed_hz: R,
    ) -> Result<Option<Self>, LookupError> {
        let ki = table
            .kind_index(kind)
            .ok_or(LookupError::KindMissing(kind))?;
        if !(load_n.is_finite() && speed_hz.is_finite()) {
            return Err(LookupError::NonFinite);
        }
        let (la, sa) = (table.load_axis_n, table.speed_axis_hz);
        let lb = bracket(la, load_n).ok_or(LookupError::LoadOutOfRange {
            load_n: load_n.to_f64(),
            min_n: la.first().unwrap_or(f64::NAN),
            max_n: la.last().unwrap_or(f64::NAN),
        })?;
        let sb = bracket(sa, speed_hz).ok_or(LookupError::SpeedOutOfRange {
            speed_hz: speed_hz.to_f64(),
            min_hz: sa.first().unwrap_or(f64::NAN),
            max_hz: sa.last().unwrap_or(f64::NAN),
        })?;
        let mut curve = Curve {
            table,
            corners: [(0, R::ZERO); 4],
            weights: [0.0; 4],
            n: 0,
            kstar: 0,
            head: None,
            res: R::from_f64(table.resolution_m),
        };
        for (li, wl) in [(lb.0, R::ONE - lb.2), (lb.1, lb.2)] {
            for (si, ws) in [(sb.0, R::ONE - sb.2), (sb.1, sb.2)] {
                let w = wl * ws;
                if w > R::ZERO {
                    if let (Some(slot), Some(wf)) = (
                        curve.corners.get_mut(curve.n),
                        curve.weights.get_mut(curve.n),
                    ) {
                        *slot = (table.column(ki, li, si), w);
                        *wf = w.to_f32();
                        curve.n += 1;
                    }
                }
            }
        }
        let nz = table.size_axis_m.len();
        let mut limit = R::ZERO;
        let corners = curve.corners;
        for c in corners.into_iter().take(curve.n) {
            let Some(kc) = (0..nz).find(|&z| curve.raw(c, z) != SENTINEL) else {
                return Ok(None);
            };
            curve.kstar = curve.kstar.max(kc);
            limit = limit + c.1 * curve.corner_limit(c, kc);
        }
        let lk = curve.size(curve.kstar);
        if curve.kstar > 0 && limit < lk {
            curve.head = Some(limit.max(R::ZERO));
        }
        Ok(Some(curve))
    }

    fn len(&self) -> usize {
        self.table.size_axis_m.len() - self.kstar + usize::from(self.head.is_some())
    }

    /// The size node of point `i` (`None` for the head).
    fn node_of(&self, i: usize) -> Option<usize> {
        match (self.head, i) {
            (Some(_), 0) => None,
            (Some(_), i) => Some(self.kstar + i - 1),
            (None, i) => Some(self.kstar + i),
        }
    }

    /// Point `i` of the curve: (size m, e m).
    fn point(&self, i: usize) -> (R, R) {
        match (self.node_of(i), self.head) {
            (Some(k), _) => (self.size(k), self.e_node(k)),
            (None, head) => (head.unwrap_or(R::ZERO), R::ZERO),
        }
    }

    /// `e` of point `i`, m (without reading its size).
    fn e_point(&self, i: usize) -> R {
        self.node_of(i).map_or(R::ZERO, |k| self.e_node(k))
    }

    /// The size of point `i`, m (without blending its `e`).
    fn size_at(&self, i: usize) -> R {
        match (self.node_of(i), self.head) {
            (Some(k), _) => self.size(k),
            (None, head) => head.unwrap_or(R::ZERO),
        }
    }

    /// Detection limit as the table can measure it: max(first point, smallest size), m.
    fn limit(&self) -> R {
        self.size_at(0).max(self.size(0))
    }

    /// `e` at size `x` (x ≥ first point and within the size axis).
    fn e_at(&self, x: R) -> Option<R> {
        let n = self.len();
        if n == 1 {
            return Some(self.point(0).1);
        }
        let i = first_true(0, n - 1, 0, |i| x <= self.size_at(i + 1))?;
        let ((la, ea), (lb, eb)) = (self.point(i), self.point(i + 1));
        let w = if lb > la {
            (x - la) / (lb - la)
        } else {
            R::ZERO
        };
        Some(ea + (eb - ea) * w)
    }

    /// The midpoint of `{L : e(L) = e}` for `first.e ≤ e ≤ last.e` (plateaus from
    /// quantisation ties give their centre).
    fn invert(&self, e: R) -> R {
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
        let first_at_least = first_true(0, m, 0, |i| self.e_point(i + 1) >= e);
        let lo = first_at_least.map_or(self.size_at(0), |i| cross(i, false));
        // The last `i` with `e_i ≤ e`: one before the first with `e_i > e`. Up to the first
        // point at least `e` every point is at most `e` (`e_0 ≤ e` is the caller's), so the
        // search starts there, where plateaus from quantisation ties are short.
        let from = first_at_least.map_or(0, |i| i + 1);
        let hi = match first_true(from, m, 2, |i| self.e_point(i) > e) {
            Some(0) => None,
            Some(j) => Some(j - 1),
            None => m.checked_sub(1),
        }
        .map_or(self.size_at(0), |i| cross(i, true));
        R::HALF * (lo + hi)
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
///
/// `R` is the precision it computes in ([`Real`]): `f64` for [`Table::size_m`] and the other
/// one-shot lookups, `f32` for the estimator.
pub struct SizeCurve<'t, 'a, R = f64> {
    table: &'t Table<'a>,
    /// The raceway surface speed at this shaft speed, m/s.
    surface_m_s: R,
    /// `None` if no tabulated size unloads here.
    curve: Option<Curve<'t, 'a, R>>,
}

impl<R: Real> SizeCurve<'_, '_, R> {
    /// Forward lookup at this load and speed: see [`Table::interval_s`].
    pub fn interval_s(&self, size_m: R) -> Result<R, LookupError> {
        if !size_m.is_finite() {
            return Err(LookupError::NonFinite);
        }
        let sizes = self.table.size_axis_m;
        let (min_m, max_m): (R, R) = (node(sizes, 0), node(sizes, sizes.len() - 1));
        if !(size_m >= min_m && size_m <= max_m) {
            return Err(LookupError::SizeOutOfRange {
                size_m: size_m.to_f64(),
                min_m: sizes.at(0),
                max_m: sizes.at(sizes.len() - 1),
            });
        }
        let curve = self.curve.as_ref().ok_or(NO_SIZE)?;
        let below = LookupError::BelowDetectionLimit {
            min_size_m: curve.limit().to_f64(),
        };
        if size_m < curve.size_at(0) {
            return Err(below);
        }
        let e = curve.e_at(size_m).ok_or(below)?;
        Ok(e / self.surface_m_s)
    }

    /// Inverse lookup at this load and speed: see [`Table::size_m`].
    pub fn size_m(&self, interval_s: R) -> Result<SizeEstimate<R>, LookupError> {
        if !interval_s.is_finite() {
            return Err(LookupError::NonFinite);
        }
        if interval_s <= R::ZERO {
            return Err(LookupError::NonPositiveInterval);
        }
        let curve = self.curve.as_ref().ok_or(NO_SIZE)?;
        let e = interval_s * self.surface_m_s;
        let sizes = self.table.size_axis_m;
        let (first, last) = (curve.e_point(0), curve.point(curve.len() - 1));
        let (low, high) = (
            SizeEstimate {
                size_m: curve.limit(),
                clamped: Clamp::Low,
            },
            SizeEstimate {
                size_m: node(sizes, sizes.len() - 1),
                clamped: Clamp::High,
            },
        );
        Ok(if e < first {
            low
        } else if e > last.1 {
            high
        } else {
            let size_m = curve.invert(e);
            if size_m < curve.size(0) {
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
    pub fn detection_limit_m(&self) -> R {
        self.curve.as_ref().map_or(R::INFINITY, |c| c.limit())
    }
}

impl Table<'_> {
    /// The table at radial load `load_n` (N) and shaft speed `speed_hz` (Hz) for `kind`,
    /// for several lookups there, computed in the precision of the arguments (`f32` or
    /// `f64`, [`Real`]). Errors: `KindMissing`, `NonFinite`, `*OutOfRange` (no
    /// extrapolation).
    pub fn at<R: Real>(
        &self,
        kind: FaultKind,
        load_n: R,
        speed_hz: R,
    ) -> Result<SizeCurve<'_, '_, R>, LookupError> {
        let curve = Curve::new(self, kind, load_n, speed_hz)?;
        Ok(SizeCurve {
            table: self,
            surface_m_s: R::from_f64(self.geometry.surface_speed_m_s(speed_hz.to_f64())),
            curve,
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

    /// The five shipped tables.
    fn shipped() -> [Table<'static>; 5] {
        [
            include_bytes!("../../../tables/NU1007.tbl").as_slice(),
            include_bytes!("../../../tables/6205.tbl"),
            include_bytes!("../../../tables/6203.tbl"),
            include_bytes!("../../../tables/MFPT.tbl"),
            include_bytes!("../../../tables/HIT-SM.tbl"),
        ]
        .map(|b| Table::from_bytes(b).unwrap())
    }

    /// The estimator's `f32` lookup against the host's `f64` one, at 400 random loads and
    /// speeds per kind of every shipped table and 8 sizes at each (inside the measurable
    /// range, and beyond both ends): the same clamp, and the detection limit, the interval
    /// (as `e = T·v`) and the size within a twentieth of the table's resolution of `e` (the
    /// worst is 0.016).
    #[test]
    fn f32_lookup_is_the_f64_lookup_to_a_twentieth_of_the_resolution() {
        let mut rng = Lcg(11);
        let (mut worst, mut compared) = (0.0f64, 0usize);
        for table in shipped() {
            let res = table.resolution_m();
            let (la, sa, sizes) = (
                table.load_axis_n(),
                table.speed_axis_hz(),
                table.size_axis_m(),
            );
            let inside = |a: Axis<'_>, u: f64| {
                let (lo, hi) = (a.first().unwrap() as f32, a.last().unwrap() as f32);
                lo + (hi - lo) * u as f32
            };
            for kind in table.kinds() {
                for _ in 0..400 {
                    let (q, n) = (
                        inside(la, rng.uniform() + 0.5),
                        inside(sa, rng.uniform() + 0.5),
                    );
                    let wide = table.at(kind, f64::from(q), f64::from(n)).unwrap();
                    let narrow = table.at(kind, q, n).unwrap();
                    let v = table.geometry().surface_speed_m_s(f64::from(n));
                    let limit = wide.detection_limit_m();
                    let limit32 = f64::from(narrow.detection_limit_m());
                    if !limit.is_finite() {
                        assert_eq!(limit32, limit);
                        continue;
                    }
                    worst = worst.max((limit32 - limit).abs() / res);
                    let (lo, hi) = (limit, sizes.last().unwrap());
                    for u in [-0.1, 0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2] {
                        let size = (lo + (hi - lo) * (u + 0.05 * rng.uniform())) as f32;
                        let inside_table = f64::from(size) >= lo && f64::from(size) <= hi;
                        let t64 = wide.interval_s(f64::from(size));
                        let t32 = narrow.interval_s(size);
                        if inside_table {
                            let (a, b) = (t64.unwrap(), f64::from(t32.unwrap()));
                            worst = worst.max((a - b).abs() * v / res);
                        }
                        // Invert the interval in both.
                        let Ok(t) = t64.map(|t| t as f32) else {
                            continue;
                        };
                        let (a, b) = (
                            wide.size_m(f64::from(t)).unwrap(),
                            narrow.size_m(t).unwrap(),
                        );
                        assert_eq!(a.clamped, b.clamped, "{q} N {n} Hz {size} m");
                        worst = worst.max((a.size_m - f64::from(b.size_m)).abs() / res);
                        compared += 1;
                    }
                }
            }
        }
        assert!(compared > 10_000, "{compared} comparisons");
        assert!(worst <= 0.05, "worst {worst} resolutions over {compared}");
    }

    /// `e_node`'s `f32` blend against the same blend in `f64`, at every size node of
    /// 2000 random loads and speeds of every shipped table: within 1/50 of a stored unit
    /// (the table itself rounds to half a unit).
    #[test]
    fn f32_blend_is_within_a_fiftieth_of_a_unit() {
        let mut rng = Lcg(3);
        let mut worst = 0.0f64;
        for table in shipped() {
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
                            .map(|c| c.1 * f64::from(curve.raw(c, z)))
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
