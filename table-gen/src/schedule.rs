//! Recordings whose conditions change over time: a schedule of stretches (fault size, load,
//! speed and the sensor chain's gain, each held or ramped) with events laid over them (a
//! knock, a dropout, clipping), rendered from the model (docs/scenarios.md).
//!
//! Each distinct operating point is simulated once, for [`Schedule::tile_s`], cut at a whole
//! number of the fault's periods, and repeated for as long as a stretch holds it: an hour of
//! stream costs the model a few seconds per operating point. A ramp is rendered as
//! [`Stretch::steps`] held sub-stretches (the truth steps with it). The white noise is one
//! level for the whole recording, [`Schedule::snr_db`] below the first stretch's signal
//! power, added before the gain: the gain is the sensor chain's (a loosened mount, an
//! amplifier range), so it scales the noise too.
//!
//! The schedule file is TOML, in the units its field names say:
//!
//! ```toml
//! fault = "outer"
//! fs_hz = 20000
//! snr_db = 10
//! [[stretch]]
//! duration_s = 60
//! size_mm = 0.62
//! load_n = 1200
//! speed_hz = 3
//! [[stretch]]
//! duration_s = 600
//! size_mm = 0.62
//! to_size_mm = 0.93
//! load_n = 1200
//! speed_hz = 3
//! [[event]]
//! kind = "knock"
//! at_s = 10
//! duration_s = 0.001
//! peak = 200
//! ```

use std::collections::HashMap;

use estimator_core::table::FaultKind;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use serde::Deserialize;

use crate::bearing::Bearing;
use crate::record::{self, SimulateError, SimulateSpec};

/// A recording's conditions over time.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// The faulted raceway.
    pub fault: FaultKind,
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// White noise this far below the first stretch's signal power, dB (none if absent).
    #[serde(default)]
    pub snr_db: Option<f64>,
    /// Seed of the noise.
    #[serde(default)]
    pub seed: u64,
    /// Model time simulated per operating point, s (default 4).
    #[serde(default = "default_tile_s")]
    pub tile_s: f64,
    /// The stretches, in order.
    #[serde(rename = "stretch")]
    pub stretches: Vec<Stretch>,
    /// Events laid over the stretches.
    #[serde(default, rename = "event")]
    pub events: Vec<Event>,
}

fn default_tile_s() -> f64 {
    4.0
}

fn one() -> f64 {
    1.0
}

fn default_steps() -> usize {
    10
}

/// A stretch of fixed or linearly changing conditions.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stretch {
    /// Length, s.
    pub duration_s: f64,
    /// Fault size at the stretch's start, mm.
    pub size_mm: f64,
    /// Radial load at the start, N.
    pub load_n: f64,
    /// Shaft speed at the start, Hz.
    pub speed_hz: f64,
    /// Gain of the sensor chain at the start (default 1).
    #[serde(default = "one")]
    pub gain: f64,
    /// Size at the stretch's end, mm (a ramp; default: held).
    #[serde(default)]
    pub to_size_mm: Option<f64>,
    /// Load at the end, N.
    #[serde(default)]
    pub to_load_n: Option<f64>,
    /// Speed at the end, Hz.
    #[serde(default)]
    pub to_speed_hz: Option<f64>,
    /// Gain at the end.
    #[serde(default)]
    pub to_gain: Option<f64>,
    /// Held steps a ramp is rendered as (default 10).
    #[serde(default = "default_steps")]
    pub steps: usize,
}

/// What an [`Event`] does to the samples it covers.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "lowercase", tag = "kind")]
pub enum Event {
    /// A knock on the machine: a decaying 3 kHz burst whose peak is `peak` times the
    /// recording's largest sample so far, added to the signal.
    Knock {
        /// Start, s.
        at_s: f64,
        /// Length, s.
        duration_s: f64,
        /// Peak over the recording's largest sample.
        peak: f64,
    },
    /// The sensor gives nothing: zeros.
    Dropout {
        /// Start, s.
        at_s: f64,
        /// Length, s.
        duration_s: f64,
    },
    /// The sensor gives non-numbers (a disconnected channel).
    Nan {
        /// Start, s.
        at_s: f64,
        /// Length, s.
        duration_s: f64,
    },
    /// The amplifier clips at `level` times the recording's largest sample.
    Clip {
        /// Start, s.
        at_s: f64,
        /// Length, s.
        duration_s: f64,
        /// Clip level over the largest sample, in (0, 1].
        level: f64,
    },
}

impl Event {
    /// Start and length, s.
    pub fn span(&self) -> (f64, f64) {
        match *self {
            Event::Knock {
                at_s, duration_s, ..
            }
            | Event::Dropout { at_s, duration_s }
            | Event::Nan { at_s, duration_s }
            | Event::Clip {
                at_s, duration_s, ..
            } => (at_s, duration_s),
        }
    }
}

/// The conditions of one held stretch of the rendered recording: the truth of its moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Start, s from the recording's start.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// Fault size, m.
    pub size_m: f64,
    /// Radial load, N.
    pub load_n: f64,
    /// Shaft speed, Hz.
    pub speed_hz: f64,
    /// Gain of the sensor chain.
    pub gain: f64,
}

/// A rendered schedule.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The samples at [`Schedule::fs_hz`] (m/s² times the gain; NaN where an event says).
    pub signal: Vec<f64>,
    /// The held stretches, in order, covering the recording.
    pub truth: Vec<Truth>,
}

impl Rendered {
    /// The conditions at `t_s` (the last stretch past the end).
    pub fn truth_at(&self, t_s: f64) -> Option<&Truth> {
        self.truth
            .iter()
            .find(|t| t_s < t.end_s)
            .or(self.truth.last())
    }
}

impl Rendered {
    /// The truth as CSV: a header `start_s,end_s,size_mm,load_n,speed_hz,gain`, then one row
    /// per held stretch (full `f64` precision).
    pub fn truth_csv(&self) -> String {
        let mut s = String::from("start_s,end_s,size_mm,load_n,speed_hz,gain\n");
        for t in &self.truth {
            s.push_str(&format!(
                "{},{},{},{},{},{}\n",
                t.start_s,
                t.end_s,
                t.size_m * 1e3,
                t.load_n,
                t.speed_hz,
                t.gain
            ));
        }
        s
    }

    /// The operating conditions as the CSV `firmware-sim run --conditions` reads: a header
    /// `t_s,speed_hz,load_n`, then the speed and load at every held stretch's start.
    pub fn conditions_csv(&self) -> String {
        let mut s = String::from("t_s,speed_hz,load_n\n");
        for t in &self.truth {
            s.push_str(&format!("{},{},{}\n", t.start_s, t.speed_hz, t.load_n));
        }
        s
    }
}

impl Schedule {
    /// Parse a schedule file's text.
    pub fn from_toml(text: &str) -> Result<Self, SimulateError> {
        toml::from_str(text).map_err(|e| SimulateError::Invalid(format!("schedule: {e}")))
    }

    /// The held stretches the schedule stands for (ramps split into their steps).
    pub fn held(&self) -> Result<Vec<Truth>, SimulateError> {
        let bad = |m: String| Err(SimulateError::Invalid(format!("schedule: {m}")));
        if !(self.fs_hz.is_finite() && self.fs_hz > 0.0) {
            return bad(format!("fs_hz {} must be positive", self.fs_hz));
        }
        if !(self.tile_s.is_finite() && self.tile_s >= 0.5) {
            return bad(format!("tile_s {} must be at least 0.5 s", self.tile_s));
        }
        if self.stretches.is_empty() {
            return bad("no [[stretch]]".into());
        }
        let mut out = Vec::new();
        let mut t0 = 0.0;
        for (i, s) in self.stretches.iter().enumerate() {
            if !(s.duration_s.is_finite() && s.duration_s > 0.0) {
                return bad(format!(
                    "stretch {i}: duration_s {} must be positive",
                    s.duration_s
                ));
            }
            let ramp = [s.to_size_mm, s.to_load_n, s.to_speed_hz, s.to_gain]
                .iter()
                .any(Option::is_some);
            let steps = if ramp { s.steps.max(1) } else { 1 };
            let lerp = |a: f64, b: Option<f64>, k: usize| {
                let f = if steps > 1 {
                    k as f64 / (steps - 1) as f64
                } else {
                    0.0
                };
                a + (b.unwrap_or(a) - a) * f
            };
            for k in 0..steps {
                let t = Truth {
                    start_s: t0 + s.duration_s * k as f64 / steps as f64,
                    end_s: t0 + s.duration_s * (k + 1) as f64 / steps as f64,
                    size_m: lerp(s.size_mm, s.to_size_mm, k) * 1e-3,
                    load_n: lerp(s.load_n, s.to_load_n, k),
                    speed_hz: lerp(s.speed_hz, s.to_speed_hz, k),
                    gain: lerp(s.gain, s.to_gain, k),
                };
                let ok = |v: f64| v.is_finite() && v > 0.0;
                if !(ok(t.size_m) && ok(t.load_n) && ok(t.speed_hz) && t.gain.is_finite()) {
                    return bad(format!(
                        "stretch {i}: size, load and speed must be positive, the gain finite"
                    ));
                }
                out.push(t);
            }
            t0 += s.duration_s;
        }
        Ok(out)
    }
}

/// One operating point's tile: a whole number of fault periods of the model's signal.
fn tile(
    bearing: &Bearing,
    kind: FaultKind,
    fs_hz: f64,
    tile_s: f64,
    t: &Truth,
) -> Result<Vec<f64>, SimulateError> {
    let f = bearing.geometry.frequencies(t.speed_hz);
    let period_s = 1.0
        / match kind {
            FaultKind::Outer => f.bpfo_hz,
            FaultKind::Inner => f.bpfi_hz,
        };
    let periods = (tile_s / period_s).floor().max(1.0);
    let spec = SimulateSpec {
        fault: Some(kind),
        size_m: t.size_m,
        load_n: Some(t.load_n),
        speed_hz: t.speed_hz,
        duration_s: Some(periods * period_s + 2.0 / fs_hz),
        fs_hz,
        noise_snr_db: None,
        ..SimulateSpec::default()
    };
    let mut x = record::simulate(bearing.clone(), &spec, true)?
        .signal
        .unwrap_or_default();
    x.truncate(((periods * period_s * fs_hz).round() as usize).max(1));
    Ok(x)
}

/// Render `schedule` on `bearing` (see the module docs).
pub fn render(bearing: &Bearing, schedule: &Schedule) -> Result<Rendered, SimulateError> {
    use rayon::prelude::*;
    let truth = schedule.held()?;
    let fs = schedule.fs_hz;
    // Each distinct operating point once, in parallel.
    let key = |t: &Truth| (t.size_m.to_bits(), t.load_n.to_bits(), t.speed_hz.to_bits());
    let mut points: Vec<Truth> = Vec::new();
    for t in &truth {
        if !points.iter().any(|p| key(p) == key(t)) {
            points.push(*t);
        }
    }
    let tiles: Vec<Vec<f64>> = points
        .par_iter()
        .map(|t| tile(bearing, schedule.fault, fs, schedule.tile_s, t))
        .collect::<Result<_, _>>()?;
    let tiles: HashMap<_, _> = points.iter().map(key).zip(tiles).collect();
    // Fill each held stretch from its tile, continuing where that tile last stopped.
    let n_total = (truth.last().map_or(0.0, |t| t.end_s) * fs).round() as usize;
    let mut signal = Vec::with_capacity(n_total);
    let mut gains = Vec::with_capacity(n_total);
    let mut phase: HashMap<_, usize> = HashMap::new();
    for t in &truth {
        let end = ((t.end_s * fs).round() as usize).min(n_total);
        let x = tiles.get(&key(t)).map(Vec::as_slice).unwrap_or_default();
        let k = phase.entry(key(t)).or_insert(0);
        while signal.len() < end {
            signal.push(x.get(*k % x.len().max(1)).copied().unwrap_or(0.0));
            gains.push(t.gain);
            *k += 1;
        }
    }
    if let Some(snr) = schedule.snr_db {
        if !snr.is_finite() {
            return Err(SimulateError::Invalid(
                "schedule: snr_db must be finite".into(),
            ));
        }
        let first = truth
            .first()
            .map_or(0, |t| ((t.end_s * fs).round() as usize).min(signal.len()));
        let head = signal.get(..first.max(1)).unwrap_or_default();
        let power = head.iter().map(|v| v * v).sum::<f64>() / head.len().max(1) as f64;
        let sigma = (power / 10f64.powf(snr / 10.0)).sqrt();
        if let Ok(normal) = Normal::new(0.0, sigma) {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(schedule.seed);
            for v in signal.iter_mut() {
                *v += normal.sample(&mut rng);
            }
        }
    }
    for (v, g) in signal.iter_mut().zip(&gains) {
        *v *= g;
    }
    let peak = signal.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for e in &schedule.events {
        let (at_s, duration_s) = e.span();
        let a = ((at_s * fs).round().max(0.0) as usize).min(signal.len());
        let b = (((at_s + duration_s) * fs).round().max(0.0) as usize).min(signal.len());
        let span = signal.get_mut(a..b).unwrap_or_default();
        match *e {
            Event::Knock { peak: p, .. } => {
                for (i, v) in span.iter_mut().enumerate() {
                    let t = i as f64 / fs;
                    *v += p
                        * peak
                        * (-t / (0.25 * duration_s.max(1.0 / fs))).exp()
                        * (2.0 * std::f64::consts::PI * 3000.0 * t + 0.5).sin();
                }
            }
            Event::Dropout { .. } => span.fill(0.0),
            Event::Nan { .. } => span.fill(f64::NAN),
            Event::Clip { level, .. } => {
                let c = level * peak;
                for v in span.iter_mut() {
                    *v = v.clamp(-c, c);
                }
            }
        }
    }
    Ok(Rendered { signal, truth })
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"
fault = "outer"
fs_hz = 20000
snr_db = 10
[[stretch]]
duration_s = 2
size_mm = 0.62
load_n = 1200
speed_hz = 3
[[stretch]]
duration_s = 4
size_mm = 0.62
to_size_mm = 0.93
steps = 4
load_n = 1200
speed_hz = 3
gain = 0.5
[[event]]
kind = "nan"
at_s = 1
duration_s = 0.1
"#;

    #[test]
    fn a_ramp_is_held_steps_and_the_truth_follows_it() {
        let s = Schedule::from_toml(FILE).unwrap();
        let h = s.held().unwrap();
        assert_eq!(h.len(), 5);
        assert_eq!(h[1].start_s, 2.0);
        assert!((h[1].size_m - 0.62e-3).abs() < 1e-12);
        assert!((h[4].size_m - 0.93e-3).abs() < 1e-12);
        assert!((h[4].end_s - 6.0).abs() < 1e-12);
        assert_eq!(h[2].gain, 0.5);
    }

    #[test]
    fn truth_and_conditions_csv_have_a_row_per_held_stretch() {
        let s = Schedule::from_toml(FILE).unwrap();
        let r = Rendered {
            signal: Vec::new(),
            truth: s.held().unwrap(),
        };
        let truth = r.truth_csv();
        let lines: Vec<&str> = truth.lines().collect();
        assert_eq!(lines[0], "start_s,end_s,size_mm,load_n,speed_hz,gain");
        assert_eq!(lines.len(), 6);
        assert_eq!(lines[1], "0,2,0.62,1200,3,1");
        assert!(lines[5].starts_with("5,6,0.93"), "{}", lines[5]);
        let cond = r.conditions_csv();
        let lines: Vec<&str> = cond.lines().collect();
        assert_eq!(lines[0], "t_s,speed_hz,load_n");
        assert_eq!(
            lines[1..],
            ["0,3,1200", "2,3,1200", "3,3,1200", "4,3,1200", "5,3,1200"]
        );
    }

    #[test]
    fn bad_schedules_are_refused_by_name() {
        let no_stretch = "fault = \"outer\"\nfs_hz = 20000\nstretch = []\n";
        let e = Schedule::from_toml(no_stretch).unwrap().held().unwrap_err();
        assert!(e.to_string().contains("no [[stretch]]"), "{e}");
        let typo = FILE.replace("size_mm = 0.62\nload_n", "sise_mm = 0.62\nload_n");
        let e = Schedule::from_toml(&typo).unwrap_err();
        assert!(e.to_string().contains("sise_mm"), "{e}");
        let neg = FILE.replace("duration_s = 2\n", "duration_s = -2\n");
        let e = Schedule::from_toml(&neg).unwrap().held().unwrap_err();
        assert!(e.to_string().contains("stretch 0: duration_s -2"), "{e}");
    }
}
