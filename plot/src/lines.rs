//! A generic line chart ([`plot_lines`]): several named series, an optional log y axis and
//! labelled dashed vertical marker lines, e.g. a spectrum with its fault frequencies.

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::axes::{finite_bounds, fmt_num, padded, tick_fmt};
use crate::style::{bold, ensure_fonts, font, legend, line_sample, style_mesh, PALETTE};
use crate::PlotError;

fn backend<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::backend(e)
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
    style_mesh(&mut chart.configure_mesh(), 18.0, 20.0)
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
            anno.label(*label).legend(line_sample(c));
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
    use crate::testing::{assert_png, out_dir, unwritable_png};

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
        let p = out_dir("lines-empty").join("x.png");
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
        let p = unwritable_png();
        let r = plot_lines(
            &p,
            &LineChart {
                series: &[Series {
                    label: "a",
                    points: &pts,
                }],
                ..Default::default()
            },
        );
        assert!(matches!(r, Err(PlotError::Backend(_))), "{r:?}");
    }
}
