//! The pulse figure of one roller passage over the fault (docs/model.md §3.1, like the paper's
//! Figure 5(b)): seat acceleration with the four events labelled and the dual-impulse interval
//! annotated, and below it the additional displacement H and the faulted roller's compression δ.

use std::ops::Range;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use spallgauge_plot::axes::{finite_bounds, padded, tick_fmt};
use spallgauge_plot::style::{bold, ensure_fonts, legend, line_sample, style_mesh, AXIS, PALETTE};
use spallgauge_plot::PlotError;

fn backend<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::backend(e)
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

/// Label, colour of the four events.
const EVENT_STYLE: [(&str, RGBColor); 4] = [
    ("enter", RGBColor(90, 90, 90)),
    ("lose", RGBColor(214, 39, 40)),
    ("regain", RGBColor(148, 103, 189)),
    ("leave", RGBColor(90, 90, 90)),
];

/// `(t·1e3, v·scale)` for each sample where both are finite.
fn finite_pairs(t_ms: &[f64], v: &[f64], scale: f64) -> Vec<(f64, f64)> {
    t_ms.iter()
        .zip(v)
        .map(|(&t, &v)| (t, v * scale))
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .collect()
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
    style_mesh(&mut chart.configure_mesh(), 17.0, 19.0)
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

/// Draws `pts` (if any) as a line of colour `c` with its legend entry `label` at `pos`.
fn labelled_line<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    pts: &[(f64, f64)],
    c: RGBColor,
    label: &str,
    pos: SeriesLabelPosition,
) -> Result<(), PlotError> {
    if pts.is_empty() {
        return Ok(());
    }
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
        .map_err(backend)?
        .label(label)
        .legend(line_sample(c));
    legend(chart, pos)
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
    labelled_line(
        &mut chart,
        &h_um,
        PALETTE[3],
        "additional displacement H",
        SeriesLabelPosition::UpperRight,
    )?;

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
    labelled_line(
        &mut chart,
        &d_um,
        PALETTE[2],
        "faulted roller's compression δ",
        SeriesLabelPosition::LowerRight,
    )?;

    root.present().map_err(backend)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use spallgauge_plot::testing::{assert_png, out_dir};

    /// A roller passage shaped like docs/model.md §3 (outer fault 0.48 mm, 1000 N): enter 0.2 ms,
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
}
