//! One operating point simulated the way `table-gen simulate` does it: the scenario from
//! user-facing options, a passage window or a record of a given length, the seat acceleration
//! resampled to the output rate with optional white noise, and the summary that
//! `simulate --json` prints.
//!
//! The command line and the Python package both call [`simulate`] and [`summary_json`], so
//! the two cannot drift apart.

use estimator_core::table::FaultKind;
use serde_json::json;

use crate::bearing::Bearing;
use crate::model::{
    quasistatic, Excitation, FaultPath, FaultSpec, Integrator, Model, ModelError, Scenario,
};
use crate::model::{Outcome, Trace};
use crate::signal;

/// The fault's excitation law, as the user gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExcitationLaw {
    /// The paper's pivot path about the fault edges.
    Paper,
    /// Rectangular step of this depth, m (`None`: the pivot path's geometric depth).
    Step(Option<f64>),
    /// Half sine of this amplitude, m (`None`: the pivot path's geometric depth).
    HalfSine(Option<f64>),
}

/// The time integrator, as the user chooses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IntegratorChoice {
    /// Error-controlled Dormand–Prince 5(4) with exact events, at the bearing definition's
    /// table tolerances.
    #[default]
    Dopri5,
    /// The paper's fixed-step RK4.
    Rk4,
}

impl IntegratorChoice {
    /// The name `simulate --integrator` takes and its JSON reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Dopri5 => "dopri5",
            Self::Rk4 => "rk4",
        }
    }
}

/// What to simulate (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateSpec {
    /// Faulted ring (`None`: a healthy bearing).
    pub fault: Option<FaultKind>,
    /// Fault length along the raceway, m.
    pub size_m: f64,
    /// Radial load, N (`None`: the definition's rig load, else 1000 N).
    pub load_n: Option<f64>,
    /// Shaft speed, Hz.
    pub speed_hz: f64,
    /// Fault depth, m (`None`: the definition's).
    pub fault_depth_m: Option<f64>,
    /// Excitation law.
    pub excitation: ExcitationLaw,
    /// Add the back-edge impact force.
    pub impact: bool,
    /// Simulated time, s (`None`: one passage window).
    pub duration_s: Option<f64>,
    /// Sample rate of the output signal, Hz.
    pub fs_hz: f64,
    /// Time integrator.
    pub integrator: IntegratorChoice,
    /// RK4: the step, s (`None`: 1e-5, the paper's). Dormand–Prince: the step of the
    /// recorded trace, s (`None`: 1 / `fs_hz`).
    pub dt_s: Option<f64>,
    /// White noise at this SNR (signal power over noise power), dB.
    pub noise_snr_db: Option<f64>,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl Default for SimulateSpec {
    /// The command line's defaults: outer 0.48 mm, 4 Hz, one passage window at 20 kHz.
    fn default() -> Self {
        Self {
            fault: Some(FaultKind::Outer),
            size_m: 0.48e-3,
            load_n: None,
            speed_hz: 4.0,
            fault_depth_m: None,
            excitation: ExcitationLaw::Paper,
            impact: false,
            duration_s: None,
            fs_hz: 20_000.0,
            integrator: IntegratorChoice::Dopri5,
            dt_s: None,
            noise_snr_db: None,
            seed: 1,
        }
    }
}

/// Why a simulation was refused or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulateError {
    /// An option is out of range (the message names it).
    #[error("{0}")]
    Invalid(String),
    /// The model failed.
    #[error(transparent)]
    Model(#[from] ModelError),
}

fn invalid<T>(m: String) -> Result<T, SimulateError> {
    Err(SimulateError::Invalid(m))
}

/// A simulated operating point.
#[derive(Debug, Clone)]
pub struct Record {
    /// The bearing as simulated (with the fault depth of the spec).
    pub bearing: Bearing,
    /// The scenario run.
    pub scenario: Scenario,
    /// The model's outcome (with its RK4-step trace where one was asked for).
    pub outcome: Outcome,
    /// The seat acceleration resampled at [`SimulateSpec::fs_hz`] (noise added), m/s²;
    /// sample `k` is at `k / fs_hz` from the start of the record.
    pub signal: Option<Vec<f64>>,
    /// Dominant frequency of the seat acceleration (records of 0.1 s or more), Hz.
    pub dominant_hz: Option<f64>,
}

/// The bearing with the spec's fault depth, after checking the spec's depth and sample rate.
pub fn prepare(mut bearing: Bearing, spec: &SimulateSpec) -> Result<Bearing, SimulateError> {
    if let Some(h) = spec.fault_depth_m {
        if !(h.is_finite() && h > 0.0) {
            return invalid(format!(
                "fault depth must be a positive number, got {} mm",
                h * 1e3
            ));
        }
        bearing.fault_depth_m = h;
    }
    if !(spec.fs_hz.is_finite() && spec.fs_hz >= 100.0 && spec.fs_hz <= 10e6) {
        return invalid(format!(
            "the sample rate must be between 100 Hz and 10 MHz, got {} Hz",
            spec.fs_hz
        ));
    }
    Ok(bearing)
}

/// The model scenario of `spec` at `load_n`.
pub fn scenario(
    bearing: &Bearing,
    spec: &SimulateSpec,
    load_n: f64,
) -> Result<Scenario, SimulateError> {
    if !(spec.size_m.is_finite() && spec.size_m > 0.0) {
        return invalid(format!(
            "the fault size must be a positive number, got {} mm",
            spec.size_m * 1e3
        ));
    }
    let amplitude = |given_m: Option<f64>, kind: FaultKind| -> Result<f64, SimulateError> {
        match given_m {
            Some(a) if a.is_finite() && a > 0.0 => Ok(a),
            Some(a) => invalid(format!(
                "excitation amplitude must be positive, got {} µm",
                a * 1e6
            )),
            None => Ok(FaultPath::new(
                &bearing.geometry,
                kind,
                spec.size_m,
                bearing.fault_depth_m,
                Excitation::Paper,
            )
            .max_drop_m()),
        }
    };
    let fault = match spec.fault {
        None => None,
        Some(kind) => Some(FaultSpec {
            kind,
            size_m: spec.size_m,
            excitation: match spec.excitation {
                ExcitationLaw::Paper => Excitation::Paper,
                ExcitationLaw::Step(a) => Excitation::Step {
                    amplitude_m: amplitude(a, kind)?,
                },
                ExcitationLaw::HalfSine(a) => Excitation::HalfSine {
                    amplitude_m: amplitude(a, kind)?,
                },
            },
        }),
    };
    let (integrator, default_dt_s) = match spec.integrator {
        IntegratorChoice::Rk4 => (Integrator::Rk4, 1e-5),
        IntegratorChoice::Dopri5 => (
            match bearing.table_integrator {
                Integrator::Adaptive(tol) => Integrator::Adaptive(tol),
                Integrator::Rk4 => Integrator::default(),
            },
            1.0 / spec.fs_hz,
        ),
    };
    let dt_s = spec.dt_s.unwrap_or(default_dt_s);
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return invalid(format!(
            "the step must be a positive number of seconds, got {dt_s}"
        ));
    }
    Ok(Scenario {
        fault,
        load_n,
        speed_hz: spec.speed_hz,
        impact: spec.impact,
        dt_s,
        integrator,
    })
}

/// Simulate `spec` on `bearing`. `want_trace` keeps the RK4-step histories and the output
/// signal; a record of 0.1 s or more always has them (its dominant frequency is computed).
pub fn simulate(
    bearing: Bearing,
    spec: &SimulateSpec,
    want_trace: bool,
) -> Result<Record, SimulateError> {
    let bearing = prepare(bearing, spec)?;
    let model = Model::new(&bearing);
    let load_n = spec.load_n.or(bearing.rig_load_n).unwrap_or(1000.0);
    let sc = scenario(&bearing, spec, load_n)?;
    let want_trace = want_trace || spec.duration_s.is_some_and(|d| d >= 0.1);
    let outcome = match spec.duration_s {
        None => model.passage(&sc, want_trace)?,
        Some(d) => {
            let (lead, _, _) = model.window(&sc);
            model.simulate(&sc, lead, d, want_trace)?
        }
    };
    let mut written = outcome
        .trace
        .as_ref()
        .map(|t: &Trace| signal::resample(&t.seat_accel_y_m_s2, t.dt_s, spec.fs_hz));
    let dominant_hz = match (&written, outcome.duration_s >= 0.1) {
        (Some(x), true) => signal::dominant_frequency_hz(x, spec.fs_hz, 200.0),
        _ => None,
    };
    if let (Some(x), Some(snr)) = (written.as_mut(), spec.noise_snr_db) {
        if !snr.is_finite() {
            return invalid("the noise SNR must be finite".into());
        }
        signal::add_noise(x, snr, spec.seed);
    }
    Ok(Record {
        bearing,
        scenario: sc,
        outcome,
        signal: written,
        dominant_hz,
    })
}

/// Geometric depth of the pivot path at the fault centre, before the depth limit, m: the
/// element bottoms out where this exceeds the fault depth.
pub fn pivot_depth_m(b: &Bearing, sc: &Scenario) -> Option<f64> {
    sc.fault.map(|fs| {
        let path = FaultPath::new(
            &b.geometry,
            fs.kind,
            fs.size_m,
            b.fault_depth_m,
            fs.excitation,
        );
        path.pivot_drop_m(path.half_angle_rad)
    })
}

/// The summary `table-gen simulate --json` prints: the bearing's frequencies, the events and
/// the dual-impulse interval (model and quasi-static), the depths, the record's length.
pub fn summary_json(r: &Record) -> serde_json::Value {
    let (b, sc, out) = (&r.bearing, &r.scenario, &r.outcome);
    let f = b.geometry.frequencies(sc.speed_hz);
    let v = b.geometry.surface_speed_m_s(sc.speed_hz);
    let qs = sc
        .fault
        .and_then(|fs| quasistatic::interval_s(b, fs.kind, fs.size_m, sc.load_n, sc.speed_hz));
    let pivot_depth = pivot_depth_m(b, sc);
    let e = out.events;
    let mut obj = json!({
        "bearing": b.name,
        "fault": sc.fault.map(|f| f.kind.to_string()),
        "size_mm": sc.fault.map(|f| f.size_m * 1e3),
        "load_n": sc.load_n,
        "speed_hz": sc.speed_hz,
        "bpfo_hz": f.bpfo_hz,
        "bpfi_hz": f.bpfi_hz,
        "ftf_hz": f.ftf_hz,
        "bsf_hz": f.bsf_hz,
        "surface_speed_m_s": v,
        "events_s": { "enter": e.enter, "lose": e.lose, "regain": e.regain, "leave": e.leave },
        "interval_s": e.interval_s(),
        "quasi_static_interval_s": qs,
        "arc_length_of_interval_mm": e.interval_s().map(|t| t * v * 1e3),
        "fault_depth_m": b.fault_depth_m,
        "pivot_path_depth_m": pivot_depth,
        "bottoms_out": pivot_depth.map(|p| p > b.fault_depth_m),
        "static_compression_m": out.static_compression_m,
        "passages": out.passages.len(),
        "duration_s": out.duration_s,
        "dt_s": sc.dt_s,
        "integrator": match sc.integrator {
            Integrator::Rk4 => "rk4",
            Integrator::Adaptive(_) => "dopri5",
        },
        "steps": {
            "accepted": out.steps.accepted,
            "rejected": out.steps.rejected,
            "rhs_evals": out.steps.rhs_evals,
        },
    });
    if let Some(d) = r.dominant_hz {
        obj["dominant_frequency_hz"] = json!(d);
    }
    obj
}
