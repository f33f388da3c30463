//! `table-gen simulate`: run the model at one operating point and show the result, or render
//! a schedule of changing conditions (`--schedule`) with its truth and conditions files.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use estimator_core::table::FaultKind;
use serde_json::json;
use table_gen::bearing::Bearing;
use table_gen::model::{quasistatic, Integrator, Model, Scenario};
use table_gen::record::{self, ExcitationLaw, IntegratorChoice, Record, SimulateSpec};
use table_gen::schedule::{self, Schedule};
use table_gen::{plot, signal_out};

/// Which ring carries the fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FaultArg {
    /// Outer ring (stationary, at the load-zone centre).
    Outer,
    /// Inner ring (rotating with the shaft).
    Inner,
    /// Healthy bearing.
    None,
}

/// The fault's excitation law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExcitationArg {
    /// The paper's pivot path about the fault edges.
    Paper,
    /// Rectangular step (traditional).
    Step,
    /// Half sine (traditional).
    HalfSine,
}

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IntegratorArg {
    /// Error-controlled Dormand–Prince 5(4) with exact events (the bearing's table tolerances).
    Dopri5,
    /// The paper's fixed-step RK4 at --dt-s.
    Rk4,
}

/// Arguments of `table-gen simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bearing definition (TOML).
    #[arg(long, default_value = "tables/NU1007.toml")]
    pub bearing: PathBuf,
    /// Fault location.
    #[arg(long, value_enum, default_value_t = FaultArg::Outer)]
    pub fault: FaultArg,
    /// Fault length along the raceway, mm.
    #[arg(long, default_value_t = 0.48)]
    pub size_mm: f64,
    /// Radial load, N (default: the bearing definition's rig load, else 1000).
    #[arg(long)]
    pub load_n: Option<f64>,
    /// Shaft speed, Hz.
    #[arg(long, default_value_t = 4.0)]
    pub speed_hz: f64,
    /// Fault depth, mm (default: the bearing definition's `rig.fault_depth_mm`); the element
    /// bottoms out where the pivot path would go deeper.
    #[arg(long)]
    pub fault_depth_mm: Option<f64>,
    /// Excitation law of the fault.
    #[arg(long, value_enum, default_value_t = ExcitationArg::Paper)]
    pub excitation: ExcitationArg,
    /// Amplitude of the half-sine excitation, µm (default: the pivot path's geometric depth).
    #[arg(long)]
    pub half_sine_amplitude_um: Option<f64>,
    /// Depth of the step excitation, µm (default: the pivot path's geometric depth).
    #[arg(long)]
    pub step_amplitude_um: Option<f64>,
    /// Add the back-edge impact force.
    #[arg(long)]
    pub impact: bool,
    /// Simulated time, s (default: one passage window).
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Sample rate of the written signal, Hz.
    #[arg(long, default_value_t = 20_000.0)]
    pub fs_hz: f64,
    /// Time integrator.
    #[arg(long, value_enum, default_value_t = IntegratorArg::Dopri5)]
    pub integrator: IntegratorArg,
    /// RK4: the step, s (default 1e-5, the paper's). dopri5: the step of the recorded trace
    /// (default 1/--fs-hz, or 1e-5 for --plot).
    #[arg(long)]
    pub dt_s: Option<f64>,
    /// Add white noise at this SNR (signal power over noise power in the written signal), dB.
    #[arg(long)]
    pub noise_snr_db: Option<f64>,
    /// Seed of the noise generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the seat acceleration (m/s², at --fs-hz) to FILE: .wav (float), .csv or .npy.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw the fault pulse (like the paper's Figure 5(b)) to a PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Sweep the interval over these loads (N, comma separated) instead of one run; with
    /// --plot draws interval against load (like Figure 14(d)).
    #[arg(long, value_delimiter = ',')]
    pub sweep_load_n: Option<Vec<f64>>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Render a schedule of changing conditions (docs/scenarios.md) to --out instead of one
    /// operating point: the file gives the fault, sizes, loads, speeds, gains, sample rate,
    /// noise and seed.
    #[arg(
        long,
        value_name = "FILE.toml",
        requires = "out",
        conflicts_with_all = CONFLICTS_WITH_SCHEDULE
    )]
    pub schedule: Option<PathBuf>,
    /// With --schedule: write the truth (`start_s,end_s,size_mm,load_n,speed_hz,gain`, one row
    /// per held stretch) to FILE (default: `<out stem>.truth.csv` beside --out).
    #[arg(long, value_name = "FILE.csv", requires = "schedule")]
    pub truth: Option<PathBuf>,
    /// With --schedule: write the speed and load at every stretch start
    /// (`t_s,speed_hz,load_n`, what `firmware-sim run --conditions` reads) to FILE (default:
    /// `<out stem>.conditions.csv` beside --out).
    #[arg(long, value_name = "FILE.csv", requires = "schedule")]
    pub conditions: Option<PathBuf>,
}

/// The options a schedule file takes the place of (the file sets them, or the schedule's
/// renderer does not use them): given with --schedule they are refused, not ignored.
const CONFLICTS_WITH_SCHEDULE: [&str; 16] = [
    "fault",
    "size_mm",
    "load_n",
    "speed_hz",
    "fault_depth_mm",
    "excitation",
    "half_sine_amplitude_um",
    "step_amplitude_um",
    "impact",
    "duration_s",
    "fs_hz",
    "integrator",
    "dt_s",
    "noise_snr_db",
    "seed",
    "sweep_load_n",
];

impl Args {
    /// The library's spec of these options (SI units).
    fn spec(&self) -> SimulateSpec {
        let um = |a: Option<f64>| a.map(|a| a * 1e-6);
        SimulateSpec {
            fault: match self.fault {
                FaultArg::Outer => Some(FaultKind::Outer),
                FaultArg::Inner => Some(FaultKind::Inner),
                FaultArg::None => None,
            },
            size_m: self.size_mm * 1e-3,
            load_n: self.load_n,
            speed_hz: self.speed_hz,
            fault_depth_m: self.fault_depth_mm.map(|h| h * 1e-3),
            excitation: match self.excitation {
                ExcitationArg::Paper => ExcitationLaw::Paper,
                ExcitationArg::Step => ExcitationLaw::Step(um(self.step_amplitude_um)),
                ExcitationArg::HalfSine => ExcitationLaw::HalfSine(um(self.half_sine_amplitude_um)),
            },
            impact: self.impact,
            duration_s: self.duration_s,
            fs_hz: self.fs_hz,
            integrator: match self.integrator {
                IntegratorArg::Dopri5 => IntegratorChoice::Dopri5,
                IntegratorArg::Rk4 => IntegratorChoice::Rk4,
            },
            // A plot of the dopri5 trace wants at least the paper's resolution.
            dt_s: self.dt_s.or_else(|| {
                (self.integrator == IntegratorArg::Dopri5 && self.plot.is_some())
                    .then(|| (1.0 / self.fs_hz).min(1e-5))
            }),
            noise_snr_db: self.noise_snr_db,
            seed: self.seed,
        }
    }
}

/// Run `table-gen simulate`.
pub fn run(args: &Args) -> Result<()> {
    let bearing = Bearing::load(&args.bearing)
        .with_context(|| format!("reading bearing definition {}", args.bearing.display()))?;
    if let Some(path) = &args.schedule {
        return simulate_schedule(args, &bearing, path);
    }
    let spec = args.spec();
    if let Some(loads) = &args.sweep_load_n {
        let bearing = record::prepare(bearing, &spec)?;
        return sweep(args, &spec, &Model::new(&bearing), loads);
    }
    let want_trace = args.out.is_some() || args.plot.is_some();
    let rec = record::simulate(bearing, &spec, want_trace)?;
    let (bearing, sc, out) = (&rec.bearing, &rec.scenario, &rec.outcome);
    let model = Model::new(bearing);
    if let (Some(path), Some(x)) = (&args.out, &rec.signal) {
        signal_out::write_signal(path, args.fs_hz, x)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let (Some(path), Some(t)) = (&args.plot, out.trace.as_ref()) {
        let title = title(bearing, sc);
        // A long record is plotted over its first passage window only.
        let (lead, tail, span) = model.window(sc);
        let n = ((lead + span + tail) / t.dt_s).ceil() as usize + 1;
        let n = n.min(t.t_s.len());
        plot::plot_pulse(
            path,
            &plot::PulseTrace {
                title: &title,
                t_s: &t.t_s[..n],
                seat_accel_m_s2: &t.seat_accel_y_m_s2[..n],
                additional_displacement_m: &t.additional_displacement_m[..n],
                compression_m: &t.compression_m[..n],
                events: plot::EventMarks {
                    enter: out.events.enter,
                    lose: out.events.lose,
                    regain: out.events.regain,
                    leave: out.events.leave,
                },
            },
        )
        .with_context(|| format!("plotting {}", path.display()))?;
    }
    report(args, &rec);
    Ok(())
}

/// `path` beside `out`, named `<out stem><suffix>`.
fn beside(out: &Path, suffix: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}{suffix}"))
}

/// `table-gen simulate --schedule`: render the schedule, write the recording, its truth and
/// its conditions.
fn simulate_schedule(args: &Args, bearing: &Bearing, path: &Path) -> Result<()> {
    let out = args
        .out
        .as_deref()
        .context("--schedule needs --out FILE (.wav, .csv or .npy)")?;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading schedule {}", path.display()))?;
    let sched =
        Schedule::from_toml(&text).with_context(|| format!("schedule {}", path.display()))?;
    let rendered = schedule::render(bearing, &sched)
        .with_context(|| format!("rendering schedule {}", path.display()))?;
    signal_out::write_signal(out, sched.fs_hz, &rendered.signal)
        .with_context(|| format!("writing {}", out.display()))?;
    let truth = args
        .truth
        .clone()
        .unwrap_or_else(|| beside(out, ".truth.csv"));
    std::fs::write(&truth, rendered.truth_csv())
        .with_context(|| format!("writing {}", truth.display()))?;
    let conditions = args
        .conditions
        .clone()
        .unwrap_or_else(|| beside(out, ".conditions.csv"));
    std::fs::write(&conditions, rendered.conditions_csv())
        .with_context(|| format!("writing {}", conditions.display()))?;
    let duration_s = rendered.signal.len() as f64 / sched.fs_hz;
    if args.json {
        println!(
            "{}",
            json!({
                "bearing": bearing.name,
                "schedule": path.display().to_string(),
                "fault": sched.fault.as_str(),
                "fs_hz": sched.fs_hz,
                "samples": rendered.signal.len(),
                "duration_s": duration_s,
                "stretches": rendered.truth.len(),
                "out": out.display().to_string(),
                "truth": truth.display().to_string(),
                "conditions": conditions.display().to_string(),
            })
        );
    } else {
        println!(
            "{} {} fault, schedule {}: {} samples ({duration_s:.3} s at {} Hz), {} held stretches",
            bearing.name,
            sched.fault.as_str(),
            path.display(),
            rendered.signal.len(),
            sched.fs_hz,
            rendered.truth.len()
        );
        println!("  recording  {}", out.display());
        println!("  truth      {}", truth.display());
        println!("  conditions {}", conditions.display());
    }
    Ok(())
}

fn title(b: &Bearing, sc: &Scenario) -> String {
    match sc.fault {
        Some(f) => format!(
            "{} {} fault {:.2} mm, {:.0} N, {} Hz",
            b.name,
            f.kind,
            f.size_m * 1e3,
            sc.load_n,
            sc.speed_hz
        ),
        None => format!("{} healthy, {:.0} N, {} Hz", b.name, sc.load_n, sc.speed_hz),
    }
}

fn report(args: &Args, rec: &Record) {
    let (b, sc, out, dominant) = (&rec.bearing, &rec.scenario, &rec.outcome, rec.dominant_hz);
    let f = b.geometry.frequencies(sc.speed_hz);
    let v = b.geometry.surface_speed_m_s(sc.speed_hz);
    let qs = sc
        .fault
        .and_then(|fs| quasistatic::interval_s(b, fs.kind, fs.size_m, sc.load_n, sc.speed_hz));
    let pivot_depth = record::pivot_depth_m(b, sc);
    let e = out.events;
    if args.json {
        println!("{}", record::summary_json(rec));
        return;
    }
    println!("{}", title(b, sc));
    println!(
        "  BPFO {:.3} Hz  BPFI {:.3} Hz  FTF {:.3} Hz  BSF {:.3} Hz  surface speed {:.2} mm/s",
        f.bpfo_hz,
        f.bpfi_hz,
        f.ftf_hz,
        f.bsf_hz,
        v * 1e3
    );
    println!(
        "  static compression of the element at the fault: {:.3} µm",
        out.static_compression_m * 1e6
    );
    if let Some(p) = pivot_depth {
        println!(
            "  pivot path depth at the fault centre {:.1} µm, fault depth {:.1} µm{}",
            p * 1e6,
            b.fault_depth_m * 1e6,
            if p > b.fault_depth_m {
                ": the element bottoms out"
            } else {
                ""
            }
        );
    }
    let ms = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{:.4} ms", t * 1e3));
    println!(
        "  events: enter {}  lose {}  regain {}  leave {}",
        ms(e.enter),
        ms(e.lose),
        ms(e.regain),
        ms(e.leave)
    );
    match e.interval_s() {
        Some(t) => println!(
            "  dual-impulse interval {:.4} ms (quasi-static {}), as arc length {:.3} mm",
            t * 1e3,
            ms(qs),
            t * v * 1e3
        ),
        None if sc.fault.is_some() => {
            println!("  the element never unloads: fault below the detection limit at this load")
        }
        None => {}
    }
    if let Some(d) = dominant {
        println!("  dominant frequency of the seat acceleration: {d:.1} Hz");
    }
    println!(
        "  {}: {} steps ({} rejected), {} right-hand-side evaluations over {:.4} s",
        match sc.integrator {
            Integrator::Rk4 => "rk4",
            Integrator::Adaptive(_) => "dopri5",
        },
        out.steps.accepted,
        out.steps.rejected,
        out.steps.rhs_evals,
        out.duration_s
    );
}

fn sweep(args: &Args, spec: &SimulateSpec, model: &Model, loads: &[f64]) -> Result<()> {
    if loads.is_empty() {
        bail!("--sweep-load-n needs at least one load");
    }
    let b = model.bearing();
    let mut points = Vec::new();
    let mut rows = Vec::new();
    for &q in loads {
        let sc = record::scenario(b, spec, q)?;
        let out = model
            .passage(&sc, false)
            .with_context(|| format!("at {q} N"))?;
        let t = out.events.interval_s();
        if let Some(t) = t {
            points.push((q, t * 1e3));
        }
        rows.push(json!({ "load_n": q, "interval_s": t, "events_s": {
            "enter": out.events.enter, "lose": out.events.lose, "regain": out.events.regain, "leave": out.events.leave } }));
        if !args.json {
            match t {
                Some(t) => println!("{q:>8.1} N  interval {:.4} ms", t * 1e3),
                None => println!("{q:>8.1} N  never unloads"),
            }
        }
    }
    if args.json {
        println!("{}", json!({ "bearing": b.name, "sweep": rows }));
    }
    if let Some(path) = &args.plot {
        let label = format!("model, {:.2} mm", args.size_mm);
        plot::plot_interval_vs_load(
            path,
            &format!(
                "{}: dual-impulse interval against load, {} Hz",
                b.name, args.speed_hz
            ),
            &[plot::Series {
                label: &label,
                points: &points,
            }],
        )
        .with_context(|| format!("plotting {}", path.display()))?;
    }
    Ok(())
}
