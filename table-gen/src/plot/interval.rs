//! The dual-impulse interval against radial load (docs/model.md §9, like the paper's Figure
//! 14(d)): one line with markers per model series, and reference values as large hollow
//! markers.

use std::path::Path;

use plotters::prelude::*;
use spallgauge_plot::axes::{finite_bounds, padded, tick_fmt};
use spallgauge_plot::marker::Marker;
use spallgauge_plot::style::{bold, ensure_fonts, legend, style_mesh, PALETTE};
use spallgauge_plot::{PlotError, Series};

fn backend<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::backend(e)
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
    style_mesh(&mut chart.configure_mesh(), 18.0, 20.0)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_desc("radial load Q (N)")
        .y_desc("dual-impulse interval T (ms)")
        .draw()
        .map_err(backend)?;

    let mut labelled = false;
    for (i, (label, pts)) in lines.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let m = Marker::nth(i);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(backend)?;
        let anno = chart
            .draw_series(pts.iter().map(|&p| {
                EmptyElement::at(p)
                    + Polygon::new(m.path(5), c.filled())
                    + PathElement::new(m.path(5), c.stroke_width(1))
            }))
            .map_err(backend)?;
        if !label.is_empty() {
            labelled = true;
            anno.label(*label).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(-14, 0), (14, 0)], c.stroke_width(2))
                    + Polygon::new(m.path(5), c.filled())
            });
        }
    }
    for (j, (label, pts)) in refs.iter().enumerate() {
        let i = lines.len() + j;
        let c = PALETTE[i % PALETTE.len()];
        let m = Marker::nth(i);
        let anno = chart
            .draw_series(pts.iter().map(|&p| {
                EmptyElement::at(p)
                    + Polygon::new(m.path(8), WHITE.mix(0.6).filled())
                    + PathElement::new(m.path(8), c.stroke_width(3))
            }))
            .map_err(backend)?;
        if !label.is_empty() {
            labelled = true;
            anno.label(*label).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + Polygon::new(m.path(7), WHITE.filled())
                    + PathElement::new(m.path(7), c.stroke_width(2))
            });
        }
    }
    if labelled {
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present().map_err(backend)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use spallgauge_plot::testing::{assert_png, out_dir, unwritable_png};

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
    fn backend_error_is_reported() {
        let pts = [(1.0, 1.0), (2.0, 2.0)];
        let p = unwritable_png();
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
