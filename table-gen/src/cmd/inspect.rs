//! `table-gen inspect` and `table-gen plot`: look into a table file.

use std::path::PathBuf;

use anyhow::{Context, Result};
use estimator_core::table::{FaultKind, Table};
use serde_json::json;
use table_gen::plot;

/// Arguments of `table-gen inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// Table file (`.tbl`).
    pub file: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `table-gen plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// Table file (`.tbl`).
    pub file: PathBuf,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
    /// Fault kind to draw.
    #[arg(long, default_value = "outer")]
    pub fault: String,
    /// Shaft speed, Hz (default: the first speed of the table).
    #[arg(long)]
    pub speed_hz: Option<f64>,
}

fn read(file: &PathBuf) -> Result<Vec<u8>> {
    std::fs::read(file).with_context(|| format!("reading {}", file.display()))
}

fn axis(a: estimator_core::table::Axis<'_>, scale: f64) -> Vec<f64> {
    a.iter().map(|v| v * scale).collect()
}

/// Run `table-gen inspect`.
pub fn inspect(args: &InspectArgs) -> Result<()> {
    let bytes = read(&args.file)?;
    let t = Table::from_bytes(&bytes)
        .with_context(|| format!("{} is not a valid table", args.file.display()))?;
    let speed0 = t.speed_axis_hz().first().unwrap_or(1.0);
    let limits: Vec<_> = t
        .kinds()
        .map(|k| {
            let per_load: Vec<_> = t
                .load_axis_n()
                .iter()
                .map(|q| json!({ "load_n": q, "min_size_mm": t.detection_limit_m(k, q, speed0).ok().map(|m| m * 1e3) }))
                .collect();
            json!({ "kind": k.to_string(), "at_speed_hz": speed0, "limits": per_load })
        })
        .collect();
    let kinds: Vec<String> = t.kinds().map(|k| k.to_string()).collect();
    if args.json {
        println!(
            "{}",
            json!({
                "file": args.file.display().to_string(),
                "bearing": t.bearing_name(),
                "format_version": t.format_version(),
                "model_version": t.model_version(),
                "definition_hash": format!("{:016x}", t.definition_hash()),
                "crc32": format!("{:08x}", t.crc32()),
                "bytes": t.len_bytes(),
                "kinds": kinds,
                "elements": t.geometry().elements,
                "element_diameter_mm": t.geometry().element_diameter_m * 1e3,
                "pitch_diameter_mm": t.geometry().pitch_diameter_m * 1e3,
                "rig_load_n": t.rig_load_n(),
                "load_axis_n": axis(t.load_axis_n(), 1.0),
                "speed_axis_hz": axis(t.speed_axis_hz(), 1.0),
                "size_axis_mm": axis(t.size_axis_m(), 1e3),
                "resolution_um": t.resolution_m() * 1e6,
                "detection_limits": limits,
            })
        );
        return Ok(());
    }
    let g = t.geometry();
    println!(
        "{}: {} table, format v{}, model v{}",
        args.file.display(),
        t.bearing_name(),
        t.format_version(),
        t.model_version()
    );
    println!(
        "  {} bytes, CRC-32 {:08x}, definition hash {:016x}",
        t.len_bytes(),
        t.crc32(),
        t.definition_hash()
    );
    println!(
        "  geometry: {} elements of {:.3} mm on a {:.2} mm pitch circle",
        g.elements,
        g.element_diameter_m * 1e3,
        g.pitch_diameter_m * 1e3
    );
    println!("  fault kinds: {}", kinds.join(", "));
    let show = |name: &str, v: Vec<f64>, unit: &str| {
        let s: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
        println!("  {name} ({} points, {unit}): {}", v.len(), s.join(" "));
    };
    show("load", axis(t.load_axis_n(), 1.0), "N");
    show("speed", axis(t.speed_axis_hz(), 1.0), "Hz");
    show("size", axis(t.size_axis_m(), 1e3), "mm");
    println!(
        "  value resolution: {:.4} µm of effective arc length",
        t.resolution_m() * 1e6
    );
    if let Some(q) = t.rig_load_n() {
        println!("  rig load: {q} N");
    }
    for k in t.kinds() {
        let lims: Vec<String> = t
            .load_axis_n()
            .iter()
            .map(|q| match t.detection_limit_m(k, q, speed0) {
                Ok(m) => format!("{q} N: {:.3} mm", m * 1e3),
                Err(_) => format!("{q} N: -"),
            })
            .collect();
        println!("  {k} detection limit at {speed0} Hz: {}", lims.join(", "));
    }
    Ok(())
}

/// Run `table-gen plot`.
pub fn plot(args: &PlotArgs) -> Result<()> {
    let bytes = read(&args.file)?;
    let t = Table::from_bytes(&bytes)
        .with_context(|| format!("{} is not a valid table", args.file.display()))?;
    let kind = match args.fault.as_str() {
        "outer" => FaultKind::Outer,
        "inner" => FaultKind::Inner,
        other => anyhow::bail!("--fault must be outer or inner, got {other}"),
    };
    let speed = args.speed_hz.or(t.speed_axis_hz().first()).unwrap_or(1.0);
    let sizes: Vec<f64> = t.size_axis_m().iter().collect();
    let pick: Vec<f64> = sizes
        .iter()
        .copied()
        .step_by((sizes.len() / 6).max(1))
        .collect();
    let loads: Vec<f64> = t.load_axis_n().iter().collect();
    let (lo, hi) = (
        loads.first().copied().unwrap_or(0.0),
        loads.last().copied().unwrap_or(1.0),
    );
    let fine: Vec<f64> = (0..=100)
        .map(|i| lo + (hi - lo) * i as f64 / 100.0)
        .collect();
    let labels: Vec<String> = pick.iter().map(|s| format!("{:.2} mm", s * 1e3)).collect();
    let data: Vec<Vec<(f64, f64)>> = pick
        .iter()
        .map(|&s| {
            fine.iter()
                .filter_map(|&q| t.interval_s(kind, q, speed, s).ok().map(|v| (q, v * 1e3)))
                .collect()
        })
        .collect();
    let series: Vec<plot::Series<'_>> = labels
        .iter()
        .zip(&data)
        .map(|(l, p)| plot::Series {
            label: l,
            points: p,
        })
        .collect();
    plot::plot_interval_vs_load(
        &args.out,
        &format!(
            "{} {kind} fault: dual-impulse interval against load at {speed} Hz (table)",
            t.bearing_name()
        ),
        &series,
    )
    .with_context(|| format!("plotting {}", args.out.display()))?;
    Ok(())
}
