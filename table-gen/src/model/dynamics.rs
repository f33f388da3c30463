//! The 4-DOF equations of motion of rotor and seat (docs/model.md §5) and their integration: by
//! default error-controlled Dormand–Prince 5(4) with exact events (`adaptive.rs`), or the
//! paper's fixed-step RK4 (§6) with sub-step location of the four events of a passage over the
//! fault (§3.1), kept as the reference. What a run takes and gives (scenario, events, trace,
//! errors) is in `scenario.rs`.

use std::f64::consts::PI;

use estimator_core::table::FaultKind;

use super::adaptive;
use super::contact::{Contact, Pitch};
use super::equilibrium;
use super::scenario::{Events, Integrator, ModelError, Outcome, Scenario, StepCount, Trace};
use super::spall_path::{wrap_angle, FaultPath};
use crate::bearing::Bearing;

/// Standard gravity, m/s².
const G_M_S2: f64 = 9.80665;
/// Duration of the back-edge impact force pulse, s (docs/model.md §4.1).
pub const IMPACT_DURATION_S: f64 = 2e-5;
/// Lead-in and tail of `Model::passage_events` with the adaptive integrator, s: the run starts
/// from static equilibrium this long before the element enters the fault.
pub const PASSAGE_LEAD_S: f64 = 2e-5;

/// The bearing-and-rig model, ready to simulate scenarios.
#[derive(Debug, Clone)]
pub struct Model {
    bearing: Bearing,
    contact: Contact,
    pub(super) pitch: Pitch,
}

use super::dopri::State;

/// Everything the right-hand side needs for one run (fixed for the run).
pub(super) struct Run<'m> {
    pub(super) model: &'m Model,
    pub(super) fault: Option<FaultPath>,
    pub(super) impact_force_n: f64,
    pub(super) theta0: f64,
    fault_phase0: f64,
    pub(super) cage_rad_s: f64,
    shaft_rad_s: f64,
    pub(super) rel_rad_s: f64,
    load: [f64; 2],
}

impl Model {
    /// Build the model for a validated bearing.
    pub fn new(bearing: &Bearing) -> Self {
        Self {
            contact: Contact {
                stiffness: bearing.stiffness,
                exponent: bearing.exponent,
                clearance_m: bearing.clearance_m,
            },
            pitch: Pitch::new(&bearing.geometry),
            bearing: bearing.clone(),
        }
    }

    /// The bearing this model was built from.
    pub fn bearing(&self) -> &Bearing {
        &self.bearing
    }

    /// The contact law.
    pub fn contact(&self) -> &Contact {
        &self.contact
    }

    fn check(&self, sc: &Scenario) -> Result<(), ModelError> {
        let bad = |m: String| Err(ModelError::BadScenario(m));
        if !(sc.load_n.is_finite() && sc.load_n > 0.0) {
            return bad(format!(
                "load must be a positive number of newtons, got {}",
                sc.load_n
            ));
        }
        if !(sc.speed_hz.is_finite() && sc.speed_hz > 0.0) {
            return bad(format!(
                "shaft speed must be positive, got {} Hz",
                sc.speed_hz
            ));
        }
        if !(sc.dt_s.is_finite() && sc.dt_s > 0.0 && sc.dt_s <= 1e-4) {
            return bad(format!("step must be in (0, 1e-4] s, got {}", sc.dt_s));
        }
        if let Some(f) = sc.fault {
            let g = &self.bearing.geometry;
            let pitch_arc = 2.0 * PI * g.inner_race_radius_m() / f64::from(g.elements);
            if !(f.size_m.is_finite() && f.size_m > 0.0) {
                return bad(format!("fault size must be positive, got {} m", f.size_m));
            }
            if f.size_m >= pitch_arc.min(g.element_diameter_m) {
                return bad(format!(
                    "fault size {:.3} mm is not a local fault for this bearing (must be below {:.3} mm)",
                    f.size_m * 1e3,
                    pitch_arc.min(g.element_diameter_m) * 1e3
                ));
            }
        }
        Ok(())
    }

    /// Relative angular speed of the fault past the elements, rad/s.
    fn rel_speed(&self, kind: Option<FaultKind>, speed_hz: f64) -> f64 {
        let g = &self.bearing.geometry;
        match kind {
            Some(FaultKind::Inner) => g.inner_relative_rad_s(speed_hz),
            _ => g.cage_rad_s(speed_hz),
        }
    }

    /// Simulate the window around one passage of element 0 over the fault (docs/model.md §6):
    /// element 0 meets the front edge after a short lead-in, and the run ends a few ms after it
    /// leaves. Inner faults meet the element at the load-zone centre.
    pub fn passage(&self, sc: &Scenario, record: bool) -> Result<Outcome, ModelError> {
        self.check(sc)?;
        let (lead, tail, span) = self.window(sc);
        self.simulate(sc, lead, lead + span + tail, record)
    }

    /// The events of one passage only, as cheaply as possible (for table sweeps): the run
    /// starts from equilibrium just before the element enters (10 steps with RK4,
    /// `PASSAGE_LEAD_S` with the adaptive integrator) and stops as it leaves (RK4) or as it
    /// regains compression (adaptive; enter and leave are then the kinematic instants).
    pub fn passage_events(&self, sc: &Scenario) -> Result<Events, ModelError> {
        Ok(self.passage_events_counted(sc)?.0)
    }

    /// `passage_events`, and the steps it took.
    pub fn passage_events_counted(&self, sc: &Scenario) -> Result<(Events, StepCount), ModelError> {
        self.check(sc)?;
        let (_, _, span) = self.window(sc);
        let (lead, tail) = match sc.integrator {
            Integrator::Rk4 => (10.0 * sc.dt_s, 10.0 * sc.dt_s),
            Integrator::Adaptive(_) => (PASSAGE_LEAD_S, PASSAGE_LEAD_S),
        };
        let out = self.simulate_with(sc, lead, lead + span + tail, false, true)?;
        let mut events = out.events;
        if let Integrator::Adaptive(_) = sc.integrator {
            if sc.fault.is_some() {
                events.enter = Some(lead);
                events.leave = Some(lead + span);
            }
        }
        Ok((events, out.steps))
    }

    /// Lead-in, tail and fault-crossing time of the passage window, s.
    pub fn window(&self, sc: &Scenario) -> (f64, f64, f64) {
        let g = &self.bearing.geometry;
        let f = g.frequencies(sc.speed_hz);
        let period = 1.0
            / match sc.fault.map(|f| f.kind) {
                Some(FaultKind::Inner) => f.bpfi_hz,
                _ => f.bpfo_hz,
            };
        let lead = (3e-3f64).min(0.3 * period);
        let tail = (4e-3f64).min(0.3 * period);
        let span = match sc.fault {
            Some(fs) => {
                let path = FaultPath::new(
                    g,
                    fs.kind,
                    fs.size_m,
                    self.bearing.fault_depth_m,
                    fs.excitation,
                );
                2.0 * path.half_angle_rad / self.rel_speed(Some(fs.kind), sc.speed_hz)
            }
            None => 2e-3,
        };
        (lead, tail, span)
    }

    /// Simulate `duration_s` from static equilibrium, element 0 placed to meet the fault at
    /// `lead_s` (a full record of many passages when `duration_s` is long).
    pub fn simulate(
        &self,
        sc: &Scenario,
        lead_s: f64,
        duration_s: f64,
        record: bool,
    ) -> Result<Outcome, ModelError> {
        self.simulate_with(sc, lead_s, duration_s, record, false)
    }

    /// `simulate`; with `events_only` the static compression at the fault is not computed and
    /// the adaptive integrator stops at the first regain.
    fn simulate_with(
        &self,
        sc: &Scenario,
        lead_s: f64,
        duration_s: f64,
        record: bool,
        events_only: bool,
    ) -> Result<Outcome, ModelError> {
        self.check(sc)?;
        if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= 600.0) {
            return Err(ModelError::BadScenario(format!(
                "duration must be in (0, 600] s, got {duration_s}"
            )));
        }
        let b = &self.bearing;
        let g = &b.geometry;
        let cage = g.cage_rad_s(sc.speed_hz);
        let shaft = 2.0 * PI * sc.speed_hz;
        let kind = sc.fault.map(|f| f.kind);
        let rel = self.rel_speed(kind, sc.speed_hz);
        let theta_f = b.fault_position_rad;
        let fault = sc
            .fault
            .map(|fs| FaultPath::new(g, fs.kind, fs.size_m, b.fault_depth_m, fs.excitation));
        let beta = fault.map_or(0.0, |f| f.half_angle_rad);
        // Placement (docs/model.md §6): element 0 reaches the front edge at t1 = lead_s.
        let (theta0, fault_phase0) = match kind {
            Some(FaultKind::Inner) => {
                let tm = lead_s + beta / rel;
                (theta_f - cage * tm, theta_f - shaft * tm)
            }
            _ => (theta_f - beta - cage * lead_s, theta_f),
        };
        let impact_force_n = match (sc.impact, fault) {
            (true, Some(f)) => {
                b.element_mass_kg * 2.0 * rel * f.edge_slope_m_per_rad() / IMPACT_DURATION_S
            }
            _ => 0.0,
        };
        let mut load = [0.0, sc.load_n];
        if b.gravity {
            load[1] += b.rig.rotor_mass_kg * G_M_S2;
        }
        let run = Run {
            model: self,
            fault,
            impact_force_n,
            theta0,
            fault_phase0,
            cage_rad_s: cage,
            shaft_rad_s: shaft,
            rel_rad_s: rel,
            load,
        };
        let eq = equilibrium::solve(
            &self.contact,
            &self.pitch,
            theta0,
            b.rig.rotor_stiffness_n_per_m,
            b.rig.seat_stiffness_n_per_m,
            load,
        )
        .map_err(ModelError::Equilibrium)?;
        // Static compression of the element at the fault position (no fault acting).
        let static_compression_m = if events_only {
            f64::NAN
        } else {
            let at_fault = equilibrium::solve(
                &self.contact,
                &self.pitch,
                theta_f,
                b.rig.rotor_stiffness_n_per_m,
                b.rig.seat_stiffness_n_per_m,
                load,
            )
            .map_err(ModelError::Equilibrium)?;
            at_fault.relative_m[0] * theta_f.cos() + at_fault.relative_m[1] * theta_f.sin()
                - self.contact.clearance_m
        };

        let y0: State = [
            eq.rotor_m[0],
            eq.rotor_m[1],
            eq.seat_m[0],
            eq.seat_m[1],
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        if let Integrator::Adaptive(tol) = sc.integrator {
            let out =
                adaptive::integrate(&run, &tol, y0, duration_s, sc.dt_s, record, events_only)?;
            let events = out
                .passages
                .iter()
                .copied()
                .find(|e| e.enter.is_some_and(|t| (t - lead_s).abs() < 1e-9))
                .or(out.open)
                .unwrap_or_default();
            return Ok(Outcome {
                events,
                passages: out.passages,
                static_compression_m,
                duration_s,
                trace: out.trace,
                steps: out.steps,
            });
        }
        let mut y = y0;
        let dt = sc.dt_s;
        let steps = (duration_s / dt).round().max(1.0) as usize;
        let mut trace = record.then(|| Trace::with_capacity(dt, steps + 1));
        let mut tracker = PassageTracker::default();
        // Rotations of the element directions by half and one step: (cos, sin).
        let half_rot = ((0.5 * cage * dt).cos(), (0.5 * cage * dt).sin());
        let full_rot = ((cage * dt).cos(), (cage * dt).sin());
        let mut prev = run.probe(0.0, &y);
        for n in 0..=steps {
            let t = n as f64 * dt;
            // Element 0's direction: exact at the step start, rotated for the later stages.
            let (s0, c0) = (run.theta0 + cage * t).sin_cos();
            let (sh, ch) = (
                s0 * half_rot.0 + c0 * half_rot.1,
                c0 * half_rot.0 - s0 * half_rot.1,
            );
            let (sf, cf) = (
                s0 * full_rot.0 + c0 * full_rot.1,
                c0 * full_rot.0 - s0 * full_rot.1,
            );
            let k1 = run.rhs(t, &y, c0, s0);
            if let Some(tr) = trace.as_mut() {
                let p0 = run.element_probe(0, t, &y);
                tr.t_s.push(t);
                tr.seat_accel_y_m_s2.push(k1[7]);
                tr.seat_accel_x_m_s2.push(k1[6]);
                tr.additional_displacement_m.push(p0.h_m);
                tr.compression_m
                    .push(p0.approach_m - self.contact.clearance_m - p0.h_m);
            }
            if n == steps {
                break;
            }
            let k2 = run.rhs(t + 0.5 * dt, &axpy(&y, 0.5 * dt, &k1), ch, sh);
            let k3 = run.rhs(t + 0.5 * dt, &axpy(&y, 0.5 * dt, &k2), ch, sh);
            let k4 = run.rhs(t + dt, &axpy(&y, dt, &k3), cf, sf);
            for i in 0..8 {
                y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            if !y.iter().all(|v| v.is_finite()) {
                return Err(ModelError::Diverged { t_s: t + dt });
            }
            if run.fault.is_some() {
                let cur = run.probe(t + dt, &y);
                tracker.step(&run, t, t + dt, &prev, &cur);
                prev = cur;
            }
        }
        let passages = tracker.done;
        let events = passages
            .iter()
            .copied()
            .find(|e| e.enter.is_some_and(|t| (t - lead_s).abs() < 2.0 * dt))
            .or_else(|| tracker.open.map(|o| o.events))
            .unwrap_or_default();
        Ok(Outcome {
            events,
            passages,
            static_compression_m,
            duration_s: steps as f64 * dt,
            trace,
            steps: StepCount {
                accepted: steps as u64,
                rejected: 0,
                rhs_evals: 4 * steps as u64 + 1,
            },
        })
    }
}

/// `x.round()` (half away from zero) without a library call (baseline x86_64 has no rounding
/// instruction), for |x| < 2⁵².
#[inline]
pub(super) fn round_half_away(x: f64) -> f64 {
    let t = x as i64 as f64;
    let r = x - t;
    if r >= 0.5 {
        t + 1.0
    } else if r <= -0.5 {
        t - 1.0
    } else {
        t
    }
}

fn axpy(y: &State, h: f64, k: &State) -> State {
    let mut out = *y;
    for i in 0..8 {
        out[i] += h * k[i];
    }
    out
}

/// The state of one element at one instant, for event location.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Probe {
    /// Element over the fault (or nearest to entering), if any.
    element: Option<usize>,
    /// Its angle relative to the fault centre, rad.
    delta_rad: f64,
    /// Its geometric approach `e · u`, m.
    pub(super) approach_m: f64,
    /// Its additional displacement, m.
    pub(super) h_m: f64,
}

impl Run<'_> {
    /// Angle of element 0 relative to the fault centre at time t, rad.
    #[inline]
    pub(super) fn delta0(&self, t: f64) -> f64 {
        let theta = self.theta0 + self.cage_rad_s * t;
        let phi = match self.fault.map(|f| f.kind) {
            Some(FaultKind::Inner) => self.fault_phase0 + self.shaft_rad_s * t,
            _ => self.fault_phase0,
        };
        let d = theta - phi;
        // Cheaper than a floating remainder; lands in [−π, π].
        d - 2.0 * PI * round_half_away(d * (0.5 / PI))
    }

    /// Index of the element nearest the fault centre, given element 0's relative angle `d0`.
    #[inline]
    pub(super) fn nearest_element(&self, d0: f64) -> usize {
        let z = self.model.pitch.len();
        let step = 2.0 * PI / z as f64;
        // Element i has relative angle d0 + i·step; the nearest to zero:
        (round_half_away(-d0 / step) as i64).rem_euclid(z as i64) as usize
    }

    /// The state of element `i` at time t.
    pub(super) fn element_probe(&self, i: usize, t: f64, y: &State) -> Probe {
        let theta = self.theta0 + self.cage_rad_s * t + self.model.pitch.offset_rad(i);
        let delta = wrap_angle(self.delta0(t) + self.model.pitch.offset_rad(i));
        let (sin, cos) = theta.sin_cos();
        let approach = (y[0] - y[2]) * cos + (y[1] - y[3]) * sin;
        let h = self.fault.map_or(0.0, |f| f.displacement_m(delta));
        Probe {
            element: Some(i),
            delta_rad: delta,
            approach_m: approach,
            h_m: h,
        }
    }

    /// The element nearest the fault centre (the only one that can be over it).
    fn probe(&self, t: f64, y: &State) -> Probe {
        let i = self.nearest_element(self.delta0(t));
        self.element_probe(i, t, y)
    }

    /// `dy/dt` at time t; `(c0, s0)` is the direction of element 0 at t.
    #[inline]
    pub(super) fn rhs(&self, t: f64, y: &State, c0: f64, s0: f64) -> State {
        let m = self.model;
        let b = &m.bearing;
        let c = &m.contact;
        let ex = y[0] - y[2];
        let ey = y[1] - y[3];
        let mut imp = [0.0f64; 4];
        // Only the element nearest the fault centre can be over it (a local fault is shorter
        // than the element pitch): its index and additional displacement.
        let (faulted, h) = match &self.fault {
            None => (usize::MAX, 0.0),
            Some(f) => {
                let d0 = self.delta0(t);
                let i = self.nearest_element(d0);
                let mut delta = d0 + m.pitch.offset_rad(i);
                if delta > PI {
                    delta -= 2.0 * PI;
                }
                if delta.abs() < f.half_angle_rad {
                    if self.impact_force_n != 0.0 {
                        // Time since the element crossed the fault centre.
                        let since = match f.kind {
                            FaultKind::Outer => delta / self.rel_rad_s,
                            FaultKind::Inner => -delta / self.rel_rad_s,
                        };
                        if (0.0..IMPACT_DURATION_S).contains(&since) {
                            let p = self.impact_force_n;
                            match f.kind {
                                FaultKind::Outer => {
                                    let (s, co) = b.fault_position_rad.sin_cos();
                                    imp[2] += p * co;
                                    imp[3] += p * s;
                                }
                                FaultKind::Inner => {
                                    let phi = self.fault_phase0 + self.shaft_rad_s * t;
                                    let (s, co) = phi.sin_cos();
                                    imp[0] -= p * co;
                                    imp[1] -= p * s;
                                }
                            }
                        }
                    }
                    (i, f.displacement_m(delta))
                } else {
                    (usize::MAX, 0.0)
                }
            }
        };
        // In the frame of element 0: element i at offset α_i has approach
        // e·u_i = cos α_i (e·u₀) + sin α_i (u₀ × e), and its force is summed in that frame.
        let along = ex * c0 + ey * s0;
        let across = ey * c0 - ex * s0;
        let (mut fa, mut fb) = (0.0, 0.0);
        for (i, &(co, so)) in m.pitch.offset_dirs().iter().enumerate() {
            let mut d = co * along + so * across - c.clearance_m;
            if i == faulted {
                d -= h;
            }
            if d > 0.0 {
                let q = c.force_n(d);
                fa += q * co;
                fb += q * so;
            }
        }
        let fx = c0 * fa - s0 * fb;
        let fy = s0 * fa + c0 * fb;
        let (ms, mh) = (b.rig.rotor_mass_kg, b.rig.seat_mass_kg);
        let (ks, kh) = (b.rig.rotor_stiffness_n_per_m, b.rig.seat_stiffness_n_per_m);
        let (cs, ch, cb) = (
            b.rig.rotor_damping_n_s_per_m,
            b.rig.seat_damping_n_s_per_m,
            b.rig.bearing_damping_n_s_per_m,
        );
        let rvx = y[4] - y[6];
        let rvy = y[5] - y[7];
        [
            y[4],
            y[5],
            y[6],
            y[7],
            (self.load[0] + imp[0] - cs * y[4] - cb * rvx - ks * y[0] - fx) / ms,
            (self.load[1] + imp[1] - cs * y[5] - cb * rvy - ks * y[1] - fy) / ms,
            (imp[2] - ch * y[6] + cb * rvx - kh * y[2] + fx) / mh,
            (imp[3] - ch * y[7] + cb * rvy - kh * y[3] + fy) / mh,
        ]
    }
}

#[derive(Debug, Clone, Copy)]
struct OpenPassage {
    element: usize,
    events: Events,
    unloaded: bool,
}

/// Follows the element over the fault from step to step and records its events.
#[derive(Debug, Default)]
struct PassageTracker {
    open: Option<OpenPassage>,
    done: Vec<Events>,
}

impl PassageTracker {
    fn step(&mut self, run: &Run<'_>, t0: f64, t1: f64, p0: &Probe, p1: &Probe) {
        let Some(fault) = run.fault else { return };
        let beta = fault.half_angle_rad;
        // Signed progress through the fault: −β at the front edge, +β at the back edge.
        let sign = match fault.kind {
            FaultKind::Outer => 1.0,
            FaultKind::Inner => -1.0,
        };
        let Some(el) = p1.element else { return };
        let same = p0.element == Some(el);
        let u0 = if same { sign * p0.delta_rad } else { -PI };
        let u1 = sign * p1.delta_rad;
        let cross = |a: f64, b: f64, level: f64| t0 + (t1 - t0) * (level - a) / (b - a);
        // Enter: progress crosses −β.
        if self.open.is_none() && u0 < -beta && u1 >= -beta && same {
            self.open = Some(OpenPassage {
                element: el,
                events: Events {
                    enter: Some(cross(u0, u1, -beta)),
                    ..Events::default()
                },
                unloaded: false,
            });
        }
        let Some(open) = self.open.as_mut() else {
            return;
        };
        if open.element != el || !same {
            return;
        }
        let clearance = run.model.contact.clearance_m;
        let comp = |p: &Probe| p.approach_m - clearance - p.h_m;
        let (c0, c1) = (comp(p0), comp(p1));
        let inside = |u: f64| u > -beta && u < beta + 1e-12;
        if inside(u1) || inside(u0) {
            if !open.unloaded && open.events.lose.is_none() && c0 > 0.0 && c1 <= 0.0 {
                open.events.lose = Some(locate(run, fault, t0, t1, p0, p1, clearance, sign));
                open.unloaded = true;
            } else if open.unloaded && open.events.regain.is_none() && c0 <= 0.0 && c1 > 0.0 {
                open.events.regain = Some(locate(run, fault, t0, t1, p0, p1, clearance, sign));
                open.unloaded = false;
            }
        }
        // Leave: progress crosses +β.
        if u0 < beta && u1 >= beta {
            open.events.leave = Some(cross(u0, u1, beta));
            // An element still unloaded at the leave edge regains contact there at the latest.
            self.done.push(open.events);
            self.open = None;
        }
    }
}

/// Locate the sign change of the element's compression within one step: the geometric approach
/// is interpolated linearly, the additional displacement is evaluated exactly (it may jump).
#[allow(clippy::too_many_arguments)]
fn locate(
    run: &Run<'_>,
    fault: FaultPath,
    t0: f64,
    t1: f64,
    p0: &Probe,
    p1: &Probe,
    clearance: f64,
    _sign: f64,
) -> f64 {
    let d0 = p0.delta_rad;
    let d1 = p1.delta_rad;
    let g = |s: f64| {
        let a = p0.approach_m + s * (p1.approach_m - p0.approach_m);
        let delta = d0 + s * (d1 - d0);
        a - clearance - fault.displacement_m(delta)
    };
    let positive_at_start = g(0.0) > 0.0;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if (g(mid) > 0.0) == positive_at_start {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let _ = run;
    t0 + (t1 - t0) * 0.5 * (lo + hi)
}
