//! The settings a run starts from: the conditions file, the shaft speed and the radial load
//! (each with where it came from), and the estimator configured with them.

use estimator_core::estimator::{Config, Estimator, DEFAULT_SILENT_S};
use estimator_core::table::Table;

use super::{FirmwareEstimator, RefineSpeed, RunError, RunOptions};
use crate::conditions::{self, Conditions};
use crate::report::{LoadSource, SpeedOrigin};

/// What the input itself states (a file's metadata; nothing for a raw stream).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Stated {
    /// Shaft speed, Hz.
    pub shaft_hz: Option<f64>,
    /// Radial load, N.
    pub radial_load_n: Option<f64>,
}

/// A configured estimator, the conditions it will follow, and its settings.
pub(super) struct Setup<'t> {
    pub est: FirmwareEstimator<'t>,
    /// The conditions file, read.
    pub conds: Option<Conditions>,
    pub settings: Settings,
}

/// What the estimator starts with, and what the report says of it.
#[derive(Debug, Clone)]
pub(super) struct Settings {
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// The speed the estimator starts at, Hz, and where it came from.
    pub nominal_hz: f64,
    pub speed_origin: SpeedOrigin,
    /// The load the estimator starts at, N, and where it came from.
    pub load_n: f64,
    pub load_source: LoadSource,
    /// The table's load axis, N.
    pub loads: Vec<f64>,
    /// The estimator's acceptance settings, for the report.
    pub min_pulses: usize,
    pub max_interval_cv: f64,
}

/// Read the conditions file (if any), settle the speed and the load, configure the estimator.
pub(super) fn settle<'t>(
    opts: &RunOptions,
    stated: Stated,
    fs_hz: f64,
    table: Table<'t>,
    input: &std::path::Path,
) -> Result<Setup<'t>, RunError> {
    if let Some(every) = opts.trace_every_s {
        if !(every.is_finite() && every > 0.0) {
            return Err(RunError::BadTraceEvery(every));
        }
    }
    let conds = read_conditions(opts)?;
    let (nominal_hz, speed_origin) = speed(opts, stated, conds.as_ref(), input)?;
    let refine = match opts.refine_speed {
        RefineSpeed::No => false,
        RefineSpeed::Yes => true,
        RefineSpeed::UnlessInFile => stated.shaft_hz.is_none(),
    };
    let loads: Vec<f64> = table.load_axis_n().iter().collect();
    let (load_n, load_source) = load(opts, stated, conds.as_ref(), &table, &loads)?;
    let mut cfg = Config::new(fs_hz as f32, nominal_hz as f32, load_n as f32);
    // The size bounds cover the load's uncertainty: a given range, or, where the load is
    // unknown, the table's whole load axis (the rig load alone would make them far too
    // narrow: HIT-SM inner 0.54 mm at 600 rpm, 0.70 mm [0.65, 0.75] at the assumed 100 N).
    cfg.load_range_n = match load_source {
        LoadSource::Range => opts.load_range_n,
        LoadSource::Unknown => loads.first().copied().zip(loads.last().copied()),
        LoadSource::Given | LoadSource::File | LoadSource::Conditions => None,
    }
    .map(|(a, b)| (a as f32, b as f32));
    cfg.speed_span = refine.then_some(estimator_core::speed::DEFAULT_SPAN);
    cfg.fault = opts.fault;
    cfg.clip_level = opts.clip_level;
    cfg.silent_s = Some(DEFAULT_SILENT_S);
    let (min_pulses, max_interval_cv) = (cfg.min_pulses, f64::from(cfg.max_interval_cv));
    let est: FirmwareEstimator<'t> =
        Estimator::new(cfg, table).map_err(|source| RunError::Config {
            fs_hz,
            shaft_hz: nominal_hz,
            load_n,
            source,
        })?;
    Ok(Setup {
        est,
        conds,
        settings: Settings {
            fs_hz,
            nominal_hz,
            speed_origin,
            load_n,
            load_source,
            loads,
            min_pulses,
            max_interval_cv,
        },
    })
}

fn read_conditions(opts: &RunOptions) -> Result<Option<Conditions>, RunError> {
    opts.conditions
        .as_ref()
        .map(|path| {
            Conditions::read(path).map_err(|source| RunError::Conditions {
                path: path.clone(),
                source,
            })
        })
        .transpose()
}

/// The error where the conditions file gives `what` only after t = 0 and nothing else gives
/// it at t = 0: names the file's first time of it.
fn late(
    opts: &RunOptions,
    conds: Option<&Conditions>,
    what: &'static str,
    flag: &'static str,
    of: fn(&conditions::Condition) -> bool,
) -> RunError {
    let first_s = conds
        .and_then(|c| c.rows.iter().find(|r| of(r)))
        .map_or(0.0, |r| r.t_s);
    RunError::ConditionsStart {
        path: opts.conditions.clone().unwrap_or_default(),
        what,
        first_s,
        flag,
    }
}

/// The speed the estimator starts at, Hz: the conditions' at t = 0, else the option, else
/// the file's.
fn speed(
    opts: &RunOptions,
    stated: Stated,
    conds: Option<&Conditions>,
    input: &std::path::Path,
) -> Result<(f64, SpeedOrigin), RunError> {
    let (cond_speed, _) = conds.map_or((None, None), Conditions::initial);
    let from_conditions = conds.is_some_and(Conditions::has_speed);
    Ok(match (cond_speed, opts.speed_hz, stated.shaft_hz) {
        (Some(s), _, _) => (s, SpeedOrigin::Conditions),
        (None, Some(s), _) if from_conditions => (s, SpeedOrigin::Conditions),
        (None, None, Some(s)) if from_conditions => (s, SpeedOrigin::Conditions),
        (None, None, None) if from_conditions => {
            return Err(late(
                opts,
                conds,
                "speed",
                "--speed-hz or --speed-rpm",
                |r| r.speed_hz.is_some(),
            ))
        }
        (None, Some(s), _) => (s, SpeedOrigin::Given),
        (None, None, Some(s)) => (s, SpeedOrigin::File),
        (None, None, None) => {
            return Err(RunError::UnknownSpeed {
                path: input.to_path_buf(),
            })
        }
    })
}

/// The load the estimator starts at, N: the conditions' at t = 0, else the option, else a
/// given range's (the rig load clamped into it), else the file's, else the table's rig load.
fn load(
    opts: &RunOptions,
    stated: Stated,
    conds: Option<&Conditions>,
    table: &Table<'_>,
    loads: &[f64],
) -> Result<(f64, LoadSource), RunError> {
    let (_, cond_load) = conds.map_or((None, None), Conditions::initial);
    let mid = loads.get(loads.len() / 2).copied().unwrap_or(0.0);
    let rig = table.rig_load_n().unwrap_or(mid);
    let initial_load = if conds.is_some_and(Conditions::has_load) {
        match cond_load.or(opts.load_n).or(stated.radial_load_n) {
            Some(q) => Some(q),
            None => {
                return Err(late(opts, conds, "load", "--load-n", |r| {
                    r.load_n.is_some()
                }))
            }
        }
    } else {
        None
    };
    Ok(
        match (
            initial_load,
            opts.load_n,
            stated.radial_load_n,
            opts.load_range_n,
        ) {
            (Some(q), ..) => (q, LoadSource::Conditions),
            (None, Some(q), _, _) => (q, LoadSource::Given),
            (None, None, _, Some((lo, hi))) => (rig.clamp(lo, hi.max(lo)), LoadSource::Range),
            (None, None, Some(q), None) => (q, LoadSource::File),
            (None, None, None, None) => (rig, LoadSource::Unknown),
        },
    )
}
