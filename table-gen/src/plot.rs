//! PNG figures of the model's output (MODEL.md §3.1 and §9): the pulse structure of one roller
//! passage (Figure 5(b)-like), the dual-impulse interval against radial load (Figure 14(d)-like)
//! and a generic line chart for spectra and the like.
//!
//! Text is rendered with an embedded DejaVu Sans font (`assets/`, Bitstream Vera licence) through
//! plotters' pure-Rust `ab_glyph` backend, so plots work on a machine without fontconfig or any
//! system font. Non-finite samples are skipped; data with nothing finite to draw gives
//! [`PlotError::NoData`] instead of a panic.

use std::fmt;
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// DejaVu Sans, regular weight (see `assets/LICENSE-DejaVu.txt`).
static FONT_REGULAR: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// DejaVu Sans, bold weight (see `assets/LICENSE-DejaVu.txt`).
static FONT_BOLD: &[u8] = include_bytes!("../assets/DejaVuSans-Bold.ttf");

/// The font family name every text style in this module uses.
const FAMILY: &str = "sans-serif";

/// Colour cycle for data series (the "tab10" palette, darkest entries first).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];
const GRID_BOLD: RGBColor = RGBColor(218, 218, 218);
const GRID_LIGHT: RGBColor = RGBColor(243, 243, 243);
const AXIS: RGBColor = RGBColor(70, 70, 70);
const TEXT: RGBColor = RGBColor(30, 30, 30);

/// Why a plot could not be produced.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum PlotError {
    /// Nothing finite to draw (empty input, or every sample NaN/infinite).
    NoData(String),
    /// The input is inconsistent (e.g. slices of different lengths).
    InvalidInput(String),
    /// The embedded font could not be registered with plotters.
    Font,
    /// plotters (drawing or PNG encoding/writing) failed; its message.
    Backend(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::NoData(what) => write!(f, "nothing to plot: {what}"),
            PlotError::InvalidInput(what) => write!(f, "invalid plot input: {what}"),
            PlotError::Font => write!(f, "the embedded DejaVu Sans font could not be loaded"),
            PlotError::Backend(msg) => write!(f, "plotting failed: {msg}"),
        }
    }
}

impl std::error::Error for PlotError {}

/// Wraps any plotters error as [`PlotError::Backend`].
fn backend<E: fmt::Display>(e: E) -> PlotError {
    PlotError::Backend(e.to_string())
}

/// Registers the embedded font once per process (for the generic family names plotters uses).
fn ensure_fonts() -> Result<(), PlotError> {
    static OK: OnceLock<bool> = OnceLock::new();
    let ok = *OK.get_or_init(|| {
        ["sans-serif", "serif", "monospace"].iter().all(|fam| {
            register_font(fam, FontStyle::Normal, FONT_REGULAR).is_ok()
                && register_font(fam, FontStyle::Bold, FONT_BOLD).is_ok()
        })
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&TEXT)
}

fn bold(size: f64) -> TextStyle<'static> {
    (FAMILY, size, FontStyle::Bold).into_font().color(&TEXT)
}

/// Times of the four events of one roller passage over the fault, seconds (None where it does not occur).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EventMarks {
    /// The contact point reaches the fault's front edge.
    pub enter: Option<f64>,
    /// The faulted roller's compression drops to zero (first impulse).
    pub lose: Option<f64>,
    /// The faulted roller's compression rises above zero again (second impulse).
    pub regain: Option<f64>,
    /// The contact point leaves the fault at its back edge.
    pub leave: Option<f64>,
}

/// One roller passage over the fault, sampled at times `t_s` (all slices the same length).
#[derive(Debug, Clone, Copy, Default)]
pub struct PulseTrace<'a> {
    /// Figure title.
    pub title: &'a str,
    /// Sample times, s.
    pub t_s: &'a [f64],
    /// Bearing-seat acceleration, m/s².
    pub seat_accel_m_s2: &'a [f64],
    /// Additional displacement H of the faulted roller over the fault, m.
    pub additional_displacement_m: &'a [f64],
    /// Compression δ of the faulted roller, m (≤ 0 means out of contact).
    pub compression_m: &'a [f64],
    /// Event times, s.
    pub events: EventMarks,
}

/// One named data series, points `(x, y)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Series<'a> {
    /// Legend text.
    pub label: &'a str,
    /// Points `(x, y)`; non-finite points are skipped.
    pub points: &'a [(f64, f64)],
}

/// A labelled vertical marker line (e.g. a fault frequency in a spectrum).
#[derive(Debug, Clone, Copy, Default)]
pub struct VLine<'a> {
    /// Position on the x axis, in x units.
    pub x: f64,
    /// Text written beside the line's top end ("" for none).
    pub label: &'a str,
}

/// A generic line chart (spectra etc.) for [`plot_lines`]. Build with `..Default::default()`.
#[derive(Debug, Clone, Copy, Default)]
pub struct LineChart<'a> {
    /// Figure title.
    pub title: &'a str,
    /// x-axis label, with units.
    pub x_label: &'a str,
    /// y-axis label, with units.
    pub y_label: &'a str,
    /// The lines; each gets its own colour and legend entry (legend omitted if all labels are "").
    pub series: &'a [Series<'a>],
    /// Logarithmic y axis (points with y ≤ 0 are skipped).
    pub log_y: bool,
    /// Dashed vertical marker lines with labels.
    pub vlines: &'a [VLine<'a>],
    /// Fixed x range; default: the data's extent. Points outside are not drawn.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; default: the data's extent (padded). Points outside are clamped to it.
    pub y_range: Option<(f64, f64)>,
    /// Image size in pixels; default 1200 x 700.
    pub size: Option<(u32, u32)>,
}

/// Label, colour of the four events.
const EVENT_STYLE: [(&str, RGBColor); 4] = [
    ("enter", RGBColor(90, 90, 90)),
    ("lose", RGBColor(214, 39, 40)),
    ("regain", RGBColor(148, 103, 189)),
    ("leave", RGBColor(90, 90, 90)),
];

/// Min and max of the finite values, if any.
fn finite_bounds<I: IntoIterator<Item = f64>>(values: I) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// `lo..hi` widened by `below`/`above` times its span (by ±10 % of |lo|, or ±0.5 at 0, when
/// the span is zero).
fn padded(lo: f64, hi: f64, below: f64, above: f64) -> Range<f64> {
    let span = hi - lo;
    if span > 0.0 && span.is_finite() {
        (lo - below * span)..(hi + above * span)
    } else {
        let half = if lo == 0.0 { 0.5 } else { 0.1 * lo.abs() };
        (lo - half)..(hi + half)
    }
}

/// `(t·1e3, v·scale)` for each sample where both are finite.
fn finite_pairs(t_ms: &[f64], v: &[f64], scale: f64) -> Vec<(f64, f64)> {
    t_ms.iter()
        .zip(v)
        .map(|(&t, &v)| (t, v * scale))
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .collect()
}

fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = if a >= 100.0 {
            format!("{v:.0}")
        } else if a >= 10.0 {
            format!("{v:.1}")
        } else if a >= 1.0 {
            format!("{v:.2}")
        } else {
            format!("{v:.4}")
        };
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// Tick-label formatter for a linear axis over `range`: like [`fmt_num`], but values within
/// 1e-9 of the span of zero (rounding residue such as -5.6e-17) print as "0".
fn tick_fmt(range: &Range<f64>) -> impl Fn(&f64) -> String {
    let eps = 1e-9 * (range.end - range.start).abs();
    move |v: &f64| {
        if v.abs() <= eps {
            "0".into()
        } else {
            fmt_num(*v)
        }
    }
}

/// Formats an interval in ms for the "T = … ms" annotation.
fn fmt_ms(t_ms: f64) -> String {
    if t_ms.abs() >= 0.1 {
        format!("{t_ms:.2}")
    } else {
        format!("{t_ms:.3}")
    }
}

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One panel of the pulse figure.
fn pulse_panel<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    x: Range<f64>,
    y: Range<f64>,
    y_desc: &str,
    x_desc: Option<&str>,
) -> Result<Chart<'a, 'b>, PlotError> {
    let (xf, yf) = (tick_fmt(&x), tick_fmt(&y));
    let mut chart = ChartBuilder::on(area)
        .margin_left(10)
        .margin_right(30)
        .margin_top(8)
        .margin_bottom(4)
        .x_label_area_size(if x_desc.is_some() { 58 } else { 30 })
        .y_label_area_size(82)
        .build_cartesian_2d(x, y)
        .map_err(backend)?;
    chart
        .configure_mesh()
        .bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .max_light_lines(4)
        .axis_style(AXIS)
        .label_style(font(17.0))
        .axis_desc_style(font(19.0))
        .x_labels(12)
        .y_labels(6)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .y_desc(y_desc)
        .x_desc(x_desc.unwrap_or(""))
        .draw()
        .map_err(backend)?;
    Ok(chart)
}

/// The events inside the x range, as (label, colour, t_ms), in time order.
fn visible_events(ev: &EventMarks, x: &Range<f64>) -> Vec<(&'static str, RGBColor, f64)> {
    let mut out: Vec<_> = [ev.enter, ev.lose, ev.regain, ev.leave]
        .iter()
        .zip(EVENT_STYLE)
        .filter_map(|(t, (name, c))| {
            t.map(|t| t * 1e3)
                .filter(|t| t.is_finite() && x.contains(t))
                .map(|t| (name, c, t))
        })
        .collect();
    out.sort_by(|a, b| a.2.total_cmp(&b.2));
    out
}

/// Light band between lose and regain plus dashed event lines across a panel.
fn draw_event_lines(chart: &mut Chart<'_, '_>, ev: &EventMarks) -> Result<(), PlotError> {
    let x = chart.x_range();
    let y = chart.y_range();
    if let (Some(a), Some(b)) = (ev.lose, ev.regain) {
        let (a, b) = (a * 1e3, b * 1e3);
        if a.is_finite() && b.is_finite() && b > a {
            let (a, b) = (a.max(x.start), b.min(x.end));
            if b > a {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(a, y.start), (b, y.end)],
                        RGBColor(214, 39, 40).mix(0.07).filled(),
                    )))
                    .map_err(backend)?;
            }
        }
    }
    for (_, c, t) in visible_events(ev, &x) {
        chart
            .draw_series(DashedLineSeries::new(
                [(t, y.start), (t, y.end)],
                9,
                6,
                c.stroke_width(2),
            ))
            .map_err(backend)?;
    }
    Ok(())
}

/// Figure 5(b)-like: top panel seat acceleration (m/s²) vs time (ms) with the four events as
/// labelled vertical lines and the lose → regain interval annotated; below it the additional
/// displacement H (µm) and the faulted roller's compression δ (µm) on the same time axis.
/// PNG, 1200 x 900.
///
/// All slices must have the length of `t_s` (H and δ may also be empty, which leaves their panel
/// blank). Non-finite samples are skipped; no finite acceleration sample gives
/// [`PlotError::NoData`].
pub fn plot_pulse(path: &Path, trace: &PulseTrace<'_>) -> Result<(), PlotError> {
    ensure_fonts()?;
    let n = trace.t_s.len();
    if n == 0 {
        return Err(PlotError::NoData("pulse trace has no samples".into()));
    }
    let check = |name: &str, s: &[f64], may_be_empty: bool| {
        if s.len() == n || (may_be_empty && s.is_empty()) {
            Ok(())
        } else {
            Err(PlotError::InvalidInput(format!(
                "{name} has {} samples but t_s has {n}",
                s.len()
            )))
        }
    };
    check("seat_accel_m_s2", trace.seat_accel_m_s2, false)?;
    check(
        "additional_displacement_m",
        trace.additional_displacement_m,
        true,
    )?;
    check("compression_m", trace.compression_m, true)?;

    let t_ms: Vec<f64> = trace.t_s.iter().map(|t| t * 1e3).collect();
    let accel = finite_pairs(&t_ms, trace.seat_accel_m_s2, 1.0);
    let h_um = finite_pairs(&t_ms, trace.additional_displacement_m, 1e6);
    let d_um = finite_pairs(&t_ms, trace.compression_m, 1e6);
    if accel.is_empty() {
        return Err(PlotError::NoData(
            "no finite seat-acceleration sample".into(),
        ));
    }
    let (x0, x1) = finite_bounds(accel.iter().map(|p| p.0))
        .ok_or_else(|| PlotError::NoData("no finite time".into()))?;
    let x = padded(x0, x1, 0.0, 0.0);

    let root = BitMapBackend::new(path, (1200, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(backend)?;
    let root = root
        .margin(10, 0, 0, 0)
        .titled(trace.title, bold(26.0))
        .map_err(backend)?
        .margin(0, 6, 6, 6);
    let (_, h_px) = root.dim_in_pixel();
    let top_h = (h_px as f64 * 0.50) as i32;
    let mid_h = (h_px as f64 * 0.23) as i32;
    let panels = root.split_by_breakpoints([] as [i32; 0], [top_h, top_h + mid_h]);

    // --- top: seat acceleration, events labelled, interval annotated -------------------------
    let (a0, a1) = finite_bounds(accel.iter().map(|p| p.1)).unwrap_or((0.0, 0.0));
    let ya = padded(a0, a1, 0.06, 0.42);
    let mut chart = pulse_panel(
        &panels[0],
        x.clone(),
        ya.clone(),
        "seat acceleration (m/s²)",
        None,
    )?;
    draw_event_lines(&mut chart, &trace.events)?;
    chart
        .draw_series(LineSeries::new(
            accel.iter().copied(),
            PALETTE[0].stroke_width(1),
        ))
        .map_err(backend)?;

    // Event labels, staggered in rows so that close events do not overlap.
    let label_style = bold(17.0);
    let row_h = 22;
    let mut row_end: Vec<i32> = Vec::new();
    for (name, c, t) in visible_events(&trace.events, &x) {
        let px = chart.backend_coord(&(t, ya.end)).0;
        let w = panels[0]
            .estimate_text_size(name, &label_style)
            .map(|s| s.0 as i32)
            .unwrap_or(9 * name.len() as i32);
        let start = px + 7;
        let row = row_end
            .iter()
            .position(|&end| start > end + 6)
            .unwrap_or(row_end.len());
        if row == row_end.len() {
            row_end.push(start + w);
        } else {
            row_end[row] = start + w;
        }
        // a white box behind the text keeps it readable where another event's line crosses it
        let y0 = 4 + row as i32 * row_h;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((t, ya.end))
                    + Rectangle::new([(5, y0 - 1), (9 + w, y0 + 19)], WHITE.mix(0.85).filled())
                    + Text::new(name, (7, y0), label_style.color(&c)),
            ))
            .map_err(backend)?;
    }
    let rows = row_end.len().max(1) as i32;

    // "T = … ms" between lose and regain.
    if let (Some(lo), Some(re)) = (trace.events.lose, trace.events.regain) {
        let (lo, re) = (lo * 1e3, re * 1e3);
        if lo.is_finite() && re.is_finite() && re > lo && x.contains(&lo) && x.contains(&re) {
            let p0 = chart.backend_coord(&(lo, ya.end));
            let p1 = chart.backend_coord(&(re, ya.end));
            let dx = p1.0 - p0.0;
            let dy = 4 + rows * row_h + 34;
            let c = RGBColor(170, 20, 30);
            let style = c.stroke_width(2);
            let head = 8.min(dx / 3);
            let text = format!("T = {} ms", fmt_ms(re - lo));
            let t_style = bold(18.0).color(&c);
            let tw = panels[0]
                .estimate_text_size(&text, &t_style)
                .map(|s| s.0 as i32)
                .unwrap_or(10 * text.len() as i32);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((lo, ya.end))
                        + PathElement::new(vec![(0, dy), (dx, dy)], style)
                        + Polygon::new(vec![(0, dy), (head, dy - 5), (head, dy + 5)], c.filled())
                        + Polygon::new(
                            vec![(dx, dy), (dx - head, dy - 5), (dx - head, dy + 5)],
                            c.filled(),
                        )
                        + Rectangle::new(
                            [
                                (dx / 2 - tw / 2 - 4, dy - 29),
                                (dx / 2 + tw / 2 + 4, dy - 7),
                            ],
                            WHITE.mix(0.85).filled(),
                        )
                        + Text::new(
                            text,
                            (dx / 2, dy - 6),
                            t_style.pos(Pos::new(HPos::Center, VPos::Bottom)),
                        ),
                ))
                .map_err(backend)?;
        }
    }

    // --- middle: additional displacement H ----------------------------------------------------
    let (h0, h1) = finite_bounds(h_um.iter().map(|p| p.1)).unwrap_or((0.0, 1.0));
    let yh = padded(h0.min(0.0), h1, 0.08, 0.25);
    let mut chart = pulse_panel(&panels[1], x.clone(), yh, "H (µm)", None)?;
    draw_event_lines(&mut chart, &trace.events)?;
    if !h_um.is_empty() {
        chart
            .draw_series(LineSeries::new(
                h_um.iter().copied(),
                PALETTE[3].stroke_width(2),
            ))
            .map_err(backend)?
            .label("additional displacement H")
            .legend(|(x, y)| {
                PathElement::new(vec![(x - 12, y), (x + 12, y)], PALETTE[3].stroke_width(3))
            });
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }

    // --- bottom: compression δ ----------------------------------------------------------------
    let (d0, d1) = finite_bounds(d_um.iter().map(|p| p.1)).unwrap_or((0.0, 1.0));
    let yd = padded(d0.min(0.0), d1.max(0.0), 0.08, 0.25);
    let mut chart = pulse_panel(&panels[2], x.clone(), yd, "δ (µm)", Some("time (ms)"))?;
    draw_event_lines(&mut chart, &trace.events)?;
    chart
        .draw_series(LineSeries::new(
            [(x.start, 0.0), (x.end, 0.0)],
            AXIS.mix(0.6).stroke_width(1),
        ))
        .map_err(backend)?;
    if !d_um.is_empty() {
        chart
            .draw_series(LineSeries::new(
                d_um.iter().copied(),
                PALETTE[2].stroke_width(2),
            ))
            .map_err(backend)?
            .label("faulted roller's compression δ")
            .legend(|(x, y)| {
                PathElement::new(vec![(x - 12, y), (x + 12, y)], PALETTE[2].stroke_width(3))
            });
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    }

    root.present().map_err(backend)?;
    Ok(())
}

fn legend<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>,
    pos: SeriesLabelPosition,
) -> Result<(), PlotError>
where
    X: Ranged,
    Y: Ranged,
{
    chart
        .configure_series_labels()
        .position(pos)
        .margin(12)
        .legend_area_size(34)
        .label_font(font(17.0))
        .background_style(WHITE.mix(0.88))
        .border_style(RGBColor(190, 190, 190))
        .draw()
        .map_err(backend)
}

/// Marker shapes cycled through the series of [`plot_interval_vs_load`].
#[derive(Clone, Copy)]
enum Marker {
    Circle,
    Triangle,
    Square,
    Diamond,
}

const MARKERS: [Marker; 4] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
];

/// A marker of `shape` centred on the anchor, in pixel offsets.
fn marker_path(shape: Marker, r: i32) -> Vec<(i32, i32)> {
    match shape {
        Marker::Circle => (0..=16)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 16.0;
                (
                    (r as f64 * a.cos()).round() as i32,
                    (r as f64 * a.sin()).round() as i32,
                )
            })
            .collect(),
        Marker::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r), (-r, -r)],
        Marker::Triangle => {
            let r = r + 1;
            vec![(0, -r), (r, r * 2 / 3), (-r, r * 2 / 3), (0, -r)]
        }
        Marker::Diamond => {
            let r = r + 1;
            vec![(0, -r), (r, 0), (0, r), (-r, 0), (0, -r)]
        }
    }
}

/// Figure 14(d)-like: dual-impulse interval (ms) vs radial load (N), one line + markers per
/// series (e.g. per fault size). Points are `(load in N, interval in ms)`. PNG, 1100 x 750.
pub fn plot_interval_vs_load(
    path: &Path,
    title: &str,
    series: &[Series<'_>],
) -> Result<(), PlotError> {
    plot_interval_vs_load_with_reference(path, title, series, &[])
}

/// As [`plot_interval_vs_load`], plus `reference` series drawn as large hollow markers without a
/// line (e.g. the paper's values: 1.42 / 0.70 / 0.40 ms at 10 / 1000 / 2000 N).
pub fn plot_interval_vs_load_with_reference(
    path: &Path,
    title: &str,
    series: &[Series<'_>],
    reference: &[Series<'_>],
) -> Result<(), PlotError> {
    ensure_fonts()?;
    let finite = |s: &Series<'_>| -> Vec<(f64, f64)> {
        s.points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect()
    };
    let lines: Vec<_> = series.iter().map(|s| (s.label, finite(s))).collect();
    let refs: Vec<_> = reference.iter().map(|s| (s.label, finite(s))).collect();
    let all = || lines.iter().chain(&refs).flat_map(|(_, p)| p.iter());
    let (x0, x1) = finite_bounds(all().map(|p| p.0))
        .ok_or_else(|| PlotError::NoData("no finite (load, interval) point".into()))?;
    let (y0, y1) = finite_bounds(all().map(|p| p.1)).unwrap_or((0.0, 1.0));
    let xr = if x0 >= 0.0 && x0 <= 0.3 * x1 {
        0.0..(x1 + 0.06 * x1.max(1e-9))
    } else {
        padded(x0, x1, 0.06, 0.06)
    };
    let yr = if y0 >= 0.0 {
        0.0..(y1.max(1e-9) * 1.15)
    } else {
        padded(y0, y1, 0.08, 0.15)
    };

    let (xf, yf) = (tick_fmt(&xr), tick_fmt(&yr));
    let root = BitMapBackend::new(path, (1100, 750)).into_drawing_area();
    root.fill(&WHITE).map_err(backend)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, bold(26.0))
        .margin(18)
        .margin_right(36)
        .x_label_area_size(64)
        .y_label_area_size(82)
        .build_cartesian_2d(xr, yr)
        .map_err(backend)?;
    chart
        .configure_mesh()
        .bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .max_light_lines(4)
        .axis_style(AXIS)
        .label_style(font(18.0))
        .axis_desc_style(font(20.0))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_desc("radial load Q (N)")
        .y_desc("dual-impulse interval T (ms)")
        .draw()
        .map_err(backend)?;

    let mut labelled = false;
    for (i, (label, pts)) in lines.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let m = MARKERS[i % MARKERS.len()];
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(backend)?;
        let anno = chart
            .draw_series(pts.iter().map(|&p| {
                EmptyElement::at(p)
                    + Polygon::new(marker_path(m, 5), c.filled())
                    + PathElement::new(marker_path(m, 5), c.stroke_width(1))
            }))
            .map_err(backend)?;
        if !label.is_empty() {
            labelled = true;
            anno.label(*label).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(-14, 0), (14, 0)], c.stroke_width(2))
                    + Polygon::new(marker_path(m, 5), c.filled())
            });
        }
    }
    for (j, (label, pts)) in refs.iter().enumerate() {
        let i = lines.len() + j;
        let c = PALETTE[i % PALETTE.len()];
        let m = MARKERS[i % MARKERS.len()];
        let anno = chart
            .draw_series(pts.iter().map(|&p| {
                EmptyElement::at(p)
                    + Polygon::new(marker_path(m, 8), WHITE.mix(0.6).filled())
                    + PathElement::new(marker_path(m, 8), c.stroke_width(3))
            }))
            .map_err(backend)?;
        if !label.is_empty() {
            labelled = true;
            anno.label(*label).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + Polygon::new(marker_path(m, 7), WHITE.filled())
                    + PathElement::new(marker_path(m, 7), c.stroke_width(2))
            });
        }
    }
    if labelled {
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present().map_err(backend)?;
    Ok(())
}

/// A generic line chart used for spectra etc.: x label, y label, optional log-y, optional
/// dashed vertical marker lines with labels. PNG, `spec.size` (default 1200 x 700).
pub fn plot_lines(path: &Path, spec: &LineChart<'_>) -> Result<(), PlotError> {
    ensure_fonts()?;
    let in_x = |x: f64| match spec.x_range {
        Some((a, b)) => x >= a.min(b) && x <= a.max(b),
        None => true,
    };
    let keep = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && in_x(x) && (!spec.log_y || y > 0.0)
    };
    let data: Vec<(&str, Vec<(f64, f64)>)> = spec
        .series
        .iter()
        .map(|s| (s.label, s.points.iter().copied().filter(keep).collect()))
        .collect();
    let all = || data.iter().flat_map(|(_, p)| p.iter());
    let bx = finite_bounds(all().map(|p| p.0));
    let by = finite_bounds(all().map(|p| p.1));
    let (bx, by) = match (bx, by) {
        (Some(bx), Some(by)) => (bx, by),
        _ => return Err(PlotError::NoData("no finite point in any series".into())),
    };
    let xr = match spec.x_range {
        Some((a, b)) if a.is_finite() && b.is_finite() && a != b => a.min(b)..a.max(b),
        Some(_) => {
            return Err(PlotError::InvalidInput(
                "x_range is empty or not finite".into(),
            ))
        }
        None => padded(bx.0, bx.1, 0.0, 0.0),
    };
    let yr = match spec.y_range {
        Some((a, b)) if a.is_finite() && b.is_finite() && a != b => {
            let r = a.min(b)..a.max(b);
            if spec.log_y && r.start <= 0.0 {
                return Err(PlotError::InvalidInput(
                    "log y_range must be positive".into(),
                ));
            }
            r
        }
        Some(_) => {
            return Err(PlotError::InvalidInput(
                "y_range is empty or not finite".into(),
            ))
        }
        // log: half a decade below the minimum and ~0.6 of a decade of headroom for labels
        None if spec.log_y => (by.0 / 3.0)..(by.1 * 4.0),
        None => padded(by.0, by.1, 0.05, 0.12),
    };
    let (w, h) = spec.size.unwrap_or((1200, 700));
    let root = BitMapBackend::new(path, (w.max(200), h.max(150))).into_drawing_area();
    root.fill(&WHITE).map_err(backend)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .margin(18)
        .margin_right(36)
        .x_label_area_size(64)
        .y_label_area_size(82);
    if !spec.title.is_empty() {
        builder.caption(spec.title, bold(26.0));
    }
    if spec.log_y {
        let chart = builder
            .build_cartesian_2d(xr, yr.log_scale())
            .map_err(backend)?;
        line_chart_body(chart, spec, &data)
    } else {
        let chart = builder.build_cartesian_2d(xr, yr).map_err(backend)?;
        line_chart_body(chart, spec, &data)
    }?;
    root.present().map_err(backend)?;
    Ok(())
}

fn line_chart_body<'a, 'b: 'a, Y>(
    mut chart: ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, Y>>,
    spec: &LineChart<'_>,
    data: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), PlotError>
where
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let xf = tick_fmt(&chart.x_range());
    let y_lin = tick_fmt(&chart.y_range());
    let yf = |v: &f64| if spec.log_y { fmt_num(*v) } else { y_lin(v) };
    chart
        .configure_mesh()
        .bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .max_light_lines(4)
        .axis_style(AXIS)
        .label_style(font(18.0))
        .axis_desc_style(font(20.0))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_desc(spec.x_label)
        .y_desc(spec.y_label)
        .draw()
        .map_err(backend)?;
    let yr = chart.y_range();
    let (ylo, yhi) = (yr.start.min(yr.end), yr.start.max(yr.end));
    let xr = chart.x_range();

    // Vertical marker lines below the data.
    let label_style = font(16.0).color(&RGBColor(60, 60, 60));
    let mut row_end: Vec<i32> = Vec::new();
    for v in spec.vlines {
        if !v.x.is_finite() || !xr.contains(&v.x) {
            continue;
        }
        let c = RGBColor(120, 120, 120);
        chart
            .draw_series(DashedLineSeries::new(
                [(v.x, ylo), (v.x, yhi)],
                7,
                5,
                c.stroke_width(1),
            ))
            .map_err(backend)?;
        if !v.label.is_empty() {
            let px = chart.backend_coord(&(v.x, yhi)).0;
            let w = chart
                .plotting_area()
                .estimate_text_size(v.label, &label_style)
                .map(|s| s.0 as i32)
                .unwrap_or(8 * v.label.len() as i32);
            let start = px + 6;
            let row = row_end
                .iter()
                .position(|&end| start > end + 4)
                .unwrap_or(row_end.len());
            if row == row_end.len() {
                row_end.push(start + w);
            } else {
                row_end[row] = start + w;
            }
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((v.x, yhi))
                        + Text::new(
                            v.label.to_string(),
                            (6, 4 + 20 * row as i32),
                            label_style.clone(),
                        ),
                ))
                .map_err(backend)?;
        }
    }

    let mut labelled = false;
    for (i, (label, pts)) in data.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let anno = chart
            .draw_series(LineSeries::new(
                pts.iter().map(|&(x, y)| (x, y.clamp(ylo, yhi))),
                c.stroke_width(2),
            ))
            .map_err(backend)?;
        if !label.is_empty() {
            labelled = true;
            anno.label(*label).legend(move |(x, y)| {
                PathElement::new(vec![(x - 12, y), (x + 12, y)], c.stroke_width(3))
            });
        }
    }
    if labelled {
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

    /// A fresh, empty directory under the system temp dir (or under `$SPALLGAUGE_PLOT_DIR`, kept,
    /// to look at the figures).
    fn out_dir(name: &str) -> PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        if let Some(d) = std::env::var_os("SPALLGAUGE_PLOT_DIR") {
            let d = PathBuf::from(d);
            std::fs::create_dir_all(&d).unwrap();
            return d;
        }
        let d = std::env::temp_dir().join(format!(
            "spallgauge-plot-{name}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn assert_png(p: &Path) {
        let bytes = std::fs::read(p).unwrap();
        assert!(
            bytes.len() > 1000,
            "{} is only {} bytes",
            p.display(),
            bytes.len()
        );
        assert_eq!(bytes[..8], PNG_SIGNATURE);
    }

    /// A roller passage shaped like MODEL.md §3 (outer fault 0.48 mm, 1000 N): enter 0.2 ms,
    /// leave 1.804 ms, lose/regain where H exceeds δ′ = 2.326 µm, 2.8 kHz ringing after each.
    struct Synthetic {
        t: Vec<f64>,
        a: Vec<f64>,
        h: Vec<f64>,
        d: Vec<f64>,
        ev: EventMarks,
    }

    fn synthetic() -> Synthetic {
        let (t1, t4) = (0.2e-3, 1.804e-3);
        let (d_static, d_prime, h_max) = (1.784e-6, 2.326e-6, 7.0e-6);
        let h_of = |t: f64| {
            if (t1..=t4).contains(&t) {
                h_max * (std::f64::consts::PI * (t - t1) / (t4 - t1)).sin().powi(2)
            } else {
                0.0
            }
        };
        // H(t) = δ′ on the rising and falling flank.
        let frac = (d_prime / h_max).sqrt().asin() / std::f64::consts::PI;
        let t2 = t1 + frac * (t4 - t1);
        let t3 = t4 - frac * (t4 - t1);
        let ring = |t: f64, t0: f64, amp: f64| {
            if t < t0 {
                0.0
            } else {
                let u = t - t0;
                amp * (std::f64::consts::TAU * 2800.0 * u).sin() * (-u * 4000.0).exp()
            }
        };
        let mut s = Synthetic {
            t: vec![],
            a: vec![],
            h: vec![],
            d: vec![],
            ev: EventMarks {
                enter: Some(t1),
                lose: Some(t2),
                regain: Some(t3),
                leave: Some(t4),
            },
        };
        for i in 0..=2100 {
            let t = i as f64 * 1e-6;
            let h = h_of(t);
            s.t.push(t);
            s.h.push(h);
            let ramp = (d_prime - d_static) * (h / d_prime).min(1.0);
            s.d.push(d_static + ramp - h);
            s.a.push(ring(t, t2, -35.0) + ring(t, t3, 60.0) + 0.5 * (t * 9e4).sin());
        }
        s
    }

    #[test]
    fn pulse_plot_is_a_png() {
        let s = synthetic();
        let d = out_dir("pulse");
        let p = d.join("pulse.png");
        let trace = PulseTrace {
            title: "Outer-race fault 0.48 mm, 1000 N, 4 Hz: one roller passage (synthetic)",
            t_s: &s.t,
            seat_accel_m_s2: &s.a,
            additional_displacement_m: &s.h,
            compression_m: &s.d,
            events: s.ev,
        };
        plot_pulse(&p, &trace).unwrap();
        assert_png(&p);
    }

    #[test]
    fn pulse_plot_tolerates_nan_and_missing_events() {
        let mut s = synthetic();
        s.a[10] = f64::NAN;
        s.h[20] = f64::INFINITY;
        s.d.iter_mut().take(50).for_each(|v| *v = f64::NAN);
        let d = out_dir("pulse-nan");
        let p = d.join("pulse-nan.png");
        let trace = PulseTrace {
            title: "no unloading",
            t_s: &s.t,
            seat_accel_m_s2: &s.a,
            additional_displacement_m: &[],
            compression_m: &s.d,
            events: EventMarks {
                enter: Some(0.2e-3),
                lose: None,
                regain: Some(f64::NAN),
                leave: Some(5.0), // outside the trace: skipped
            },
        };
        plot_pulse(&p, &trace).unwrap();
        assert_png(&p);
    }

    #[test]
    fn pulse_plot_rejects_bad_data() {
        let d = out_dir("pulse-bad");
        let p = d.join("bad.png");
        let empty = PulseTrace::default();
        assert!(matches!(plot_pulse(&p, &empty), Err(PlotError::NoData(_))));
        let nan = [f64::NAN; 4];
        let t = [0.0, 1e-5, 2e-5, 3e-5];
        let all_nan = PulseTrace {
            t_s: &t,
            seat_accel_m_s2: &nan,
            ..Default::default()
        };
        assert!(matches!(
            plot_pulse(&p, &all_nan),
            Err(PlotError::NoData(_))
        ));
        let short = PulseTrace {
            t_s: &t,
            seat_accel_m_s2: &t[..3],
            ..Default::default()
        };
        assert!(matches!(
            plot_pulse(&p, &short),
            Err(PlotError::InvalidInput(_))
        ));
        // a single finite sample still plots (degenerate ranges are padded)
        let one = PulseTrace {
            t_s: &t[..1],
            seat_accel_m_s2: &t[..1],
            ..Default::default()
        };
        plot_pulse(&p, &one).unwrap();
        assert_png(&p);
    }

    #[test]
    fn interval_plot_is_a_png() {
        let d = out_dir("interval");
        let p = d.join("interval_vs_load.png");
        let m048 = [
            (10.0, 1.50),
            (500.0, 0.963),
            (1000.0, 0.73),
            (1500.0, 0.554),
            (2000.0, 0.41),
        ];
        let m050 = [
            (10.0, 1.575),
            (500.0, 1.111),
            (1000.0, 0.906),
            (1500.0, 0.753),
            (2000.0, 0.626),
            (f64::NAN, 1.0),
        ];
        let paper = [(10.0, 1.42), (1000.0, 0.70), (2000.0, 0.40)];
        plot_interval_vs_load_with_reference(
            &p,
            "Dual-impulse interval vs radial load, 4 Hz",
            &[
                Series {
                    label: "model, outer L = 0.48 mm",
                    points: &m048,
                },
                Series {
                    label: "model, inner L = 0.50 mm",
                    points: &m050,
                },
            ],
            &[Series {
                label: "paper, outer 0.48 mm",
                points: &paper,
            }],
        )
        .unwrap();
        assert_png(&p);
        let p2 = d.join("interval_plain.png");
        plot_interval_vs_load(
            &p2,
            "plain",
            &[Series {
                label: "",
                points: &m048,
            }],
        )
        .unwrap();
        assert_png(&p2);
    }

    #[test]
    fn interval_plot_rejects_empty() {
        let d = out_dir("interval-empty");
        let p = d.join("x.png");
        assert!(matches!(
            plot_interval_vs_load(&p, "t", &[]),
            Err(PlotError::NoData(_))
        ));
        let nan = [(f64::NAN, 1.0), (1.0, f64::INFINITY)];
        let s = [
            Series {
                label: "a",
                points: &nan,
            },
            Series {
                label: "b",
                points: &[],
            },
        ];
        assert!(matches!(
            plot_interval_vs_load(&p, "t", &s),
            Err(PlotError::NoData(_))
        ));
        assert!(!p.exists());
    }

    #[test]
    fn line_chart_is_a_png() {
        let d = out_dir("lines");
        let spec_pts: Vec<(f64, f64)> = (1..2000)
            .map(|i| {
                let f = i as f64 * 0.25;
                let peaks: f64 = (1..8)
                    .map(|k| {
                        let fk = 27.71 * k as f64;
                        (1.0 / k as f64) / (1.0 + ((f - fk) / 0.4).powi(2))
                    })
                    .sum();
                (f, 1e-3 + peaks)
            })
            .collect();
        let marks: Vec<VLine<'_>> = ["BPFO", "2×", "3×"]
            .iter()
            .enumerate()
            .map(|(k, l)| VLine {
                x: 27.71 * (k + 1) as f64,
                label: l,
            })
            .collect();
        let series = [Series {
            label: "envelope spectrum",
            points: &spec_pts,
        }];
        for log_y in [false, true] {
            let p = d.join(format!("lines_log{log_y}.png"));
            let spec = LineChart {
                title: "Envelope spectrum, outer fault (synthetic)",
                x_label: "frequency (Hz)",
                y_label: "amplitude (m/s²)",
                series: &series,
                log_y,
                vlines: &marks,
                x_range: Some((0.0, 200.0)),
                ..Default::default()
            };
            plot_lines(&p, &spec).unwrap();
            assert_png(&p);
        }
    }

    #[test]
    fn line_chart_rejects_empty() {
        let d = out_dir("lines-empty");
        let p = d.join("x.png");
        assert!(matches!(
            plot_lines(&p, &LineChart::default()),
            Err(PlotError::NoData(_))
        ));
        let neg = [(1.0, -1.0), (2.0, 0.0)];
        let series = [Series {
            label: "neg",
            points: &neg,
        }];
        let spec = LineChart {
            series: &series,
            log_y: true,
            ..Default::default()
        };
        assert!(matches!(plot_lines(&p, &spec), Err(PlotError::NoData(_))));
        let spec = LineChart {
            series: &series,
            x_range: Some((1.0, 1.0)),
            ..Default::default()
        };
        assert!(matches!(
            plot_lines(&p, &spec),
            Err(PlotError::InvalidInput(_))
        ));
    }

    #[test]
    fn backend_error_is_reported() {
        let pts = [(1.0, 1.0), (2.0, 2.0)];
        let p = std::env::temp_dir()
            .join("spallgauge-no-such-dir-xyz")
            .join("a")
            .join("x.png");
        let r = plot_interval_vs_load(
            &p,
            "t",
            &[Series {
                label: "a",
                points: &pts,
            }],
        );
        assert!(matches!(r, Err(PlotError::Backend(_))), "{r:?}");
    }
}
