//! Error-controlled integration of the equations of motion with exact events.
//!
//! The right-hand side is smooth except at a few instants. The *kinematic* ones are known in
//! advance from the prescribed cage and shaft angles: an element enters the fault (Δ = −β),
//! reaches its centre (Δ = 0, where the pivot path has a kink and the back-edge impact starts),
//! the impact pulse ends (after `IMPACT_DURATION_S`), and it leaves (Δ = +β). They split the run
//! into segments, and steps land on every segment end exactly; inside a segment the kinematics
//! of a stage at a segment end are evaluated `NUDGE_S` inside it, so a jump of the excitation
//! (the step fault, the impact pulse) is always seen from the correct side.
//!
//! Inside a segment, Dormand–Prince 5(4) (`dopri.rs`) chooses its steps from the local error
//! estimate and `Tolerances`. The *dynamic* events — the faulted element losing and regaining
//! compression — are sign changes of its compression `δ_f(t) = e(t)·u(t) − c_r − H(Δ(t))`,
//! sampled at the end and at three interior points of every accepted step over the fault on
//! the dense output, and located by bisection to `Tolerances::event_s`. The dense output is
//! continuous across steps, so a sign change is seen once.
//!
//! A recorded trace is sampled at a fixed output step from the dense output (the acceleration
//! from the right-hand side at the interpolated state), for WAV files and spectra.

use std::f64::consts::PI;

use estimator_core::table::FaultKind;

use super::dopri::{self, Dense, State, Tolerances};
use super::dynamics::{Run, IMPACT_DURATION_S};
use super::scenario::{Events, ModelError, StepCount, Trace};

/// How far inside a segment the kinematics of a stage at its end are evaluated, s (the angles
/// move by < 1e-9 rad in that time).
const NUDGE_S: f64 = 1e-11;
/// First trial step from rest, s.
const FIRST_STEP_S: f64 = 1e-6;
/// A step this short means the error cannot be controlled, s.
const MIN_STEP_S: f64 = 1e-14;

/// Direction `(cos θ₀, sin θ₀)` of element 0 near a base time `t`: exact there (one `sin_cos`
/// per step), elsewhere in the step rotated by the Taylor series of the small angle ω·(t′ − t)
/// (|ω·h| < 1e-2 rad, so the series is exact to rounding).
#[derive(Debug, Clone, Copy)]
struct Dir0 {
    t: f64,
    c: f64,
    s: f64,
    w: f64,
}

impl Dir0 {
    fn new(run: &Run<'_>, t: f64) -> Self {
        let (s, c) = (run.theta0 + run.cage_rad_s * t).sin_cos();
        Self {
            t,
            c,
            s,
            w: run.cage_rad_s,
        }
    }

    #[inline]
    fn at(&self, t: f64) -> (f64, f64) {
        let a = self.w * (t - self.t);
        let a2 = a * a;
        let ca = 1.0 - a2 * (0.5 - a2 * (1.0 / 24.0 - a2 * (1.0 / 720.0)));
        let sa = a * (1.0 - a2 * (1.0 / 6.0 - a2 * (1.0 / 120.0 - a2 * (1.0 / 5040.0))));
        (self.c * ca - self.s * sa, self.s * ca + self.c * sa)
    }
}

/// What happens at a segment end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Mark {
    /// An element leaves the fault (closes its passage).
    Leave,
    /// An element crosses the fault centre.
    Centre,
    /// The back-edge impact pulse ends.
    ImpactEnd,
    /// An element enters the fault (opens its passage).
    Enter,
    /// The end of the run.
    End,
}

/// The kinematic instants in `(0, duration)`, in time order, and the run's end.
fn breakpoints(run: &Run<'_>, duration_s: f64) -> Vec<(f64, Mark, usize)> {
    let mut out = Vec::new();
    if let Some(f) = run.fault {
        let beta = f.half_angle_rad;
        let rel = run.rel_rad_s;
        let sign = fault_sign(f.kind);
        let z = run.model.pitch.len();
        let mut levels = vec![
            (-beta, Mark::Enter),
            (0.0, Mark::Centre),
            (beta, Mark::Leave),
        ];
        if run.impact_force_n != 0.0 {
            let end = rel * IMPACT_DURATION_S;
            if end < beta {
                levels.push((end, Mark::ImpactEnd));
            }
        }
        let cycles = (duration_s * rel / (2.0 * PI)).ceil() as i64 + 1;
        for i in 0..z {
            let u0 = progress0(run, i, sign);
            for &(level, mark) in &levels {
                for m in 0..=cycles {
                    let t = (level + 2.0 * PI * m as f64 - u0) / rel;
                    if t > 0.0 && t < duration_s {
                        out.push((t, mark, i));
                    }
                }
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    out.push((duration_s, Mark::End, 0));
    out
}

/// +1 for an outer fault (elements pass it with growing Δ), −1 for an inner one.
fn fault_sign(kind: FaultKind) -> f64 {
    match kind {
        FaultKind::Outer => 1.0,
        FaultKind::Inner => -1.0,
    }
}

/// Signed progress of element `i` through the fault at t = 0, wrapped to (−π, π]: −β at the
/// front edge, +β at the back edge; it grows at `rel_rad_s`.
fn progress0(run: &Run<'_>, i: usize, sign: f64) -> f64 {
    super::spall_path::wrap_angle(sign * (run.delta0(0.0) + run.model.pitch.offset_rad(i)))
}

/// A passage in progress.
#[derive(Debug, Clone, Copy)]
struct Open {
    element: usize,
    events: Events,
    unloaded: bool,
    /// Time and compression of the last sample, s and m.
    last: (f64, f64),
}

/// What an adaptive run produced.
pub(super) struct AdaptiveOut {
    /// Complete passages in time order.
    pub passages: Vec<Events>,
    /// The passage still open at the end (or when the run stopped at a regain).
    pub open: Option<Events>,
    pub trace: Option<Trace>,
    pub steps: StepCount,
}

/// Integrate from `y0` at t = 0 to `duration_s`. `out_dt_s` is the step of the recorded trace
/// (if `record`). With `stop_at_regain` the run ends as soon as a passage's element regains
/// compression (the table sweep needs nothing after it).
pub(super) fn integrate(
    run: &Run<'_>,
    tol: &Tolerances,
    y0: State,
    duration_s: f64,
    out_dt_s: f64,
    record: bool,
    stop_at_regain: bool,
) -> Result<AdaptiveOut, ModelError> {
    let marks = breakpoints(run, duration_s);
    let clearance = run.model.contact().clearance_m;
    let mut steps = StepCount::default();
    let n_out = (duration_s / out_dt_s).round() as usize;
    let mut trace = record.then(|| Trace::with_capacity(out_dt_s, n_out + 1));
    let mut next_out = 0usize;
    let mut passages = Vec::new();
    let mut open: Option<Open> = None;
    let mut t = 0.0f64;
    let mut y = y0;
    let mut h = FIRST_STEP_S.min(tol.max_step_s);
    let mut seg_start = 0.0f64;
    let base = std::cell::Cell::new(Dir0::new(run, 0.0));
    // Compression of element `i` at time `s` on the dense output, m.
    let compression = |d: &Dense, i: usize, s: f64| {
        let (c0, s0) = base.get().at(s);
        let (co, so) = run.model.pitch.offset_dirs()[i];
        let (cs, sn) = (c0 * co - s0 * so, s0 * co + c0 * so);
        let approach = (d.at(0, s) - d.at(2, s)) * cs + (d.at(1, s) - d.at(3, s)) * sn;
        let mut delta = run.delta0(s) + run.model.pitch.offset_rad(i);
        if delta > PI {
            delta -= 2.0 * PI;
        }
        approach - clearance - run.fault.map_or(0.0, |f| f.displacement_m(delta))
    };
    'segments: for &(seg_end, mark, element) in &marks {
        if seg_end > t {
            let (lo, hi) = (seg_start + NUDGE_S, seg_end - NUDGE_S);
            let kin = |s: f64| {
                if lo < hi {
                    s.clamp(lo, hi)
                } else {
                    0.5 * (lo + hi)
                }
            };
            let mut f = |s: f64, y: &State| {
                steps.rhs_evals += 1;
                let tk = kin(s);
                let (c0, s0) = base.get().at(tk);
                run.rhs(tk, y, c0, s0)
            };
            base.set(Dir0::new(run, t));
            let mut k1 = f(t, &y);
            while t < seg_end {
                if base.get().t != t {
                    base.set(Dir0::new(run, t));
                }
                let left = seg_end - t;
                h = h.min(tol.max_step_s);
                let land = h * 1.01 >= left;
                if land {
                    h = left;
                } else if 2.0 * h > left {
                    h = 0.5 * left;
                }
                let tr = dopri::trial(&mut f, t, &y, &k1, h);
                let ratio = tol.error_ratio(&y, &tr.y1, &tr.err);
                if ratio.is_nan() || ratio > 1.0 {
                    steps.rejected += 1;
                    if !tr.y1.iter().all(|v| v.is_finite()) && h <= MIN_STEP_S {
                        return Err(ModelError::Diverged { t_s: t + h });
                    }
                    h = dopri::next_step(h, if ratio.is_finite() { ratio } else { 1e6 }, false);
                    if h < MIN_STEP_S {
                        return Err(ModelError::Diverged { t_s: t });
                    }
                    continue;
                }
                steps.accepted += 1;
                let t1 = if land { seg_end } else { t + h };
                let dense = Dense::new(t, t1 - t, &y, &tr);
                // Dynamic events of the element over the fault.
                let mut stop = false;
                if let Some(o) = open.as_mut() {
                    for q in 1..=4 {
                        let s = if q == 4 {
                            t1
                        } else {
                            t + (t1 - t) * q as f64 * 0.25
                        };
                        let g = compression(&dense, o.element, s);
                        let (s_prev, g_prev) = o.last;
                        let lose =
                            !o.unloaded && o.events.lose.is_none() && g_prev > 0.0 && g <= 0.0;
                        let regain =
                            o.unloaded && o.events.regain.is_none() && g_prev <= 0.0 && g > 0.0;
                        if lose || regain {
                            let at = locate(
                                |x| compression(&dense, o.element, x),
                                s_prev,
                                s,
                                g_prev > 0.0,
                                tol.event_s,
                            );
                            if lose {
                                o.events.lose = Some(at);
                                o.unloaded = true;
                            } else {
                                o.events.regain = Some(at);
                                o.unloaded = false;
                                stop = stop_at_regain;
                            }
                        }
                        o.last = (s, g);
                    }
                }
                if let Some(trc) = trace.as_mut() {
                    while next_out <= n_out {
                        let ts = next_out as f64 * out_dt_s;
                        if ts > t1 && !(land && mark == Mark::End) {
                            break;
                        }
                        let ys = dense.state(ts.min(t1));
                        let tk = kin(ts);
                        let (c0, s0) = base.get().at(tk);
                        let acc = run.rhs(tk, &ys, c0, s0);
                        // Element 0's additional displacement and compression.
                        let mut delta = run.delta0(ts);
                        if delta > PI {
                            delta -= 2.0 * PI;
                        }
                        let h0 = run.fault.map_or(0.0, |f| f.displacement_m(delta));
                        let (ca, sa) = base.get().at(ts);
                        let approach = (ys[0] - ys[2]) * ca + (ys[1] - ys[3]) * sa;
                        trc.t_s.push(ts);
                        trc.seat_accel_y_m_s2.push(acc[7]);
                        trc.seat_accel_x_m_s2.push(acc[6]);
                        trc.additional_displacement_m.push(h0);
                        trc.compression_m.push(approach - clearance - h0);
                        next_out += 1;
                    }
                }
                y = tr.y1;
                k1 = tr.k7;
                t = t1;
                h = dopri::next_step(h, ratio, true);
                if !y.iter().all(|v| v.is_finite()) {
                    return Err(ModelError::Diverged { t_s: t });
                }
                if stop {
                    break 'segments;
                }
            }
        }
        seg_start = seg_end;
        match mark {
            Mark::Enter if open.is_none() => {
                // The compression just before the edge, where H = 0 (an excitation that jumps
                // at the edge, the step baseline, then loses compression right after it).
                let probe = run.element_probe(element, t, &y);
                open = Some(Open {
                    element,
                    events: Events {
                        enter: Some(t),
                        ..Events::default()
                    },
                    unloaded: false,
                    last: (t, probe.approach_m - clearance),
                });
            }
            Mark::Leave => {
                if let Some(mut o) = open.take() {
                    if o.element == element {
                        // An element still unloaded at the back edge regains compression there
                        // if it is compressed just after it (H = 0; the step baseline).
                        if o.unloaded && o.events.regain.is_none() {
                            let probe = run.element_probe(element, t, &y);
                            if probe.approach_m - clearance > 0.0 {
                                o.events.regain = Some(t);
                            }
                        }
                        passages.push(Events {
                            leave: Some(t),
                            ..o.events
                        });
                    } else {
                        open = Some(o);
                    }
                }
            }
            _ => {}
        }
    }
    Ok(AdaptiveOut {
        passages,
        open: open.map(|o| o.events),
        trace,
        steps,
    })
}

/// Bisection for the sign change of `g` in `[a, b]` (`g(a) > 0` when `positive_at_a`) until
/// the bracket is at most `tol_s` wide; returns its midpoint, s.
fn locate(g: impl Fn(f64) -> f64, a: f64, b: f64, positive_at_a: bool, tol_s: f64) -> f64 {
    let (mut lo, mut hi) = (a, b);
    while hi - lo > tol_s {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (g(mid) > 0.0) == positive_at_a {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
