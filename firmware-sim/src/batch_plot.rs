//! `batch --plot`: estimated against documented fault size, one PNG ([`plot_size_accuracy`]).
//!
//! Every row with status `ok` and a documented size is a filled marker (one shape and colour
//! per data set); the naive reading `v·T` of the same interval is the same marker hollow,
//! joined to it by a faint line. The `y = x` line, the ±15 % band (right) and the ±30 % lines
//! (beyond them an `ok` size is *confident wrong*, and labelled with its file) frame them.
//!
//! Drawn with plotters in the look of the chart kit [`spallgauge_plot::style`] (its embedded
//! DejaVu Sans font, so no system font is needed, palette and grid colours).

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use spallgauge_plot::style::{bold, ensure_fonts, font, style_mesh, PALETTE, TEXT};
use spallgauge_plot::PlotError;

use crate::batch::{BatchResults, BatchRow, CONFIDENT_WRONG_PCT, WITHIN_PCT};

/// The file name `batch --plot-dir DIR` writes into `DIR`.
pub const PLOT_FILE: &str = "size_accuracy.png";

/// Errors from drawing the plot.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BatchPlotError {
    /// The chart kit could not be set up (its embedded font could not be registered).
    #[error(transparent)]
    Kit(#[from] PlotError),
    /// The folder could not be created.
    #[error("cannot create {}", path.display())]
    Dir {
        /// The folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// plotters failed (drawing, encoding or writing the PNG).
    #[error("plot {}: {message}", path.display())]
    Backend {
        /// The file.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}

#[derive(Clone, Copy)]
enum Shape {
    Circle,
    Square,
    Triangle,
    Diamond,
}

const SHAPES: [Shape; 4] = [
    Shape::Circle,
    Shape::Square,
    Shape::Triangle,
    Shape::Diamond,
];

/// A closed marker outline of `shape` around the anchor, pixel offsets.
fn outline(shape: Shape, r: i32) -> Vec<(i32, i32)> {
    match shape {
        Shape::Circle => (0..=16)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 16.0;
                (
                    (f64::from(r) * a.cos()).round() as i32,
                    (f64::from(r) * a.sin()).round() as i32,
                )
            })
            .collect(),
        Shape::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r), (-r, -r)],
        Shape::Triangle => vec![(0, -r - 1), (r + 1, r), (-r - 1, r), (0, -r - 1)],
        Shape::Diamond => vec![
            (0, -r - 1),
            (r + 1, 0),
            (0, r + 1),
            (-r - 1, 0),
            (0, -r - 1),
        ],
    }
}

/// Points of one data set: `(documented, estimated, naive, file)`.
type Points<'a> = Vec<(f64, f64, Option<f64>, &'a str)>;

fn sized(rows: &[BatchRow]) -> Vec<(&str, Points<'_>)> {
    let mut sets: Vec<(&str, Points<'_>)> = Vec::new();
    for r in rows {
        let i = match sets.iter().position(|(d, _)| *d == r.dataset) {
            Some(i) => i,
            None => {
                sets.push((&r.dataset, Vec::new()));
                sets.len() - 1
            }
        };
        if let (Some(t), Some(s), Some(_)) = (r.true_size_mm, r.size_mm, r.size_error_pct) {
            if let Some((_, p)) = sets.get_mut(i) {
                p.push((t, s, r.naive_size_mm, &r.file));
            }
        }
    }
    sets
}

/// Write the size-accuracy scatter of `results` to `path` (PNG, 1100 × 900). With no `ok`
/// row with a documented size the axes are still drawn and the title says so.
pub fn plot_size_accuracy(path: &Path, results: &BatchResults) -> Result<(), BatchPlotError> {
    ensure_fonts()?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| BatchPlotError::Dir {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    let err = |e: &dyn std::fmt::Display| BatchPlotError::Backend {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let sets = sized(&results.rows);
    let documented = results
        .rows
        .iter()
        .filter(|r| r.true_size_mm.is_some())
        .count();
    let n_ok: usize = sets.iter().map(|(_, p)| p.len()).sum();
    let wrong: usize = results.rows.iter().filter(|r| r.confident_wrong()).count();
    let max = sets
        .iter()
        .flat_map(|(_, p)| p.iter())
        .flat_map(|&(t, s, n, _)| [Some(t), Some(s), n])
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let top = if max > 0.0 { 1.08 * max } else { 1.0 };

    let root = BitMapBackend::new(path, (1100, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let title = if n_ok == 0 {
        format!("Estimated vs documented size: no file with a documented size has status ok ({documented} documented)")
    } else {
        format!(
            "Estimated vs documented size: {n_ok} of {documented} documented files sized, {wrong} confident wrong"
        )
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, bold(22.0))
        .margin(18)
        .margin_right(36)
        .x_label_area_size(64)
        .y_label_area_size(82)
        .build_cartesian_2d(0.0..top, 0.0..top)
        .map_err(|e| err(&e))?;
    style_mesh(&mut chart.configure_mesh(), 18.0, 20.0)
        .x_label_formatter(&|v| format!("{v:.1}"))
        .y_label_formatter(&|v| format!("{v:.1}"))
        .x_desc("documented fault size (mm)")
        .y_desc("estimated fault size (mm)")
        .draw()
        .map_err(|e| err(&e))?;

    let (lo, hi) = (1.0 - WITHIN_PCT / 100.0, 1.0 + WITHIN_PCT / 100.0);
    let band = RGBColor(44, 160, 44);
    chart
        .draw_series(std::iter::once(Polygon::new(
            vec![(0.0, 0.0), (top / hi, top), (top, top), (top, lo * top)],
            band.mix(0.14).filled(),
        )))
        .map_err(|e| err(&e))?
        .label(format!("±{WITHIN_PCT:.0} % of the documented size"))
        .legend(move |(x, y)| {
            Rectangle::new([(x - 12, y - 6), (x + 12, y + 6)], band.mix(0.3).filled())
        });
    let (wl, wh) = (
        1.0 - CONFIDENT_WRONG_PCT / 100.0,
        1.0 + CONFIDENT_WRONG_PCT / 100.0,
    );
    let red = RGBColor(200, 60, 60);
    for (k, f) in [wl, wh].into_iter().enumerate() {
        let s = chart
            .draw_series(DashedLineSeries::new(
                [(0.0, 0.0), (top.min(top / f), (f * top).min(top))],
                8,
                6,
                red.mix(0.7).stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        if k == 0 {
            s.label(format!(
                "±{CONFIDENT_WRONG_PCT:.0} %: an ok size beyond is confident wrong"
            ))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x - 12, y), (x + 12, y)], red.stroke_width(1))
            });
        }
    }
    let grey = RGBColor(90, 90, 90);
    chart
        .draw_series(LineSeries::new(
            [(0.0, 0.0), (top, top)],
            grey.stroke_width(2),
        ))
        .map_err(|e| err(&e))?
        .label("y = x")
        .legend(move |(x, y)| {
            PathElement::new(vec![(x - 12, y), (x + 12, y)], grey.stroke_width(2))
        });

    for (i, (dataset, pts)) in sets.iter().enumerate() {
        if pts.is_empty() {
            continue;
        }
        let c = PALETTE.get(i % PALETTE.len()).copied().unwrap_or(TEXT);
        let m = SHAPES
            .get(i % SHAPES.len())
            .copied()
            .unwrap_or(Shape::Circle);
        // Estimator to naive, faint.
        chart
            .draw_series(pts.iter().filter_map(|&(t, s, n, _)| {
                n.map(|n| PathElement::new(vec![(t, s), (t, n)], c.mix(0.35).stroke_width(1)))
            }))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(pts.iter().map(|&(t, s, _, _)| {
                EmptyElement::at((t, s))
                    + Polygon::new(outline(m, 6), c.filled())
                    + PathElement::new(outline(m, 6), WHITE.stroke_width(1))
            }))
            .map_err(|e| err(&e))?
            .label(format!("{dataset}: estimator, status ok ({})", pts.len()))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y)) + Polygon::new(outline(m, 6), c.filled())
            });
        let n_naive = pts.iter().filter(|p| p.2.is_some()).count();
        chart
            .draw_series(pts.iter().filter_map(|&(t, _, n, _)| {
                n.map(|n| {
                    EmptyElement::at((t, n))
                        + Polygon::new(outline(m, 6), WHITE.filled())
                        + PathElement::new(outline(m, 6), c.stroke_width(2))
                })
            }))
            .map_err(|e| err(&e))?
            .label(format!(
                "{dataset}: naive v·T of the same interval ({n_naive})"
            ))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + Polygon::new(outline(m, 6), WHITE.filled())
                    + PathElement::new(outline(m, 6), c.stroke_width(2))
            });
        // Name the confident-wrong points.
        chart
            .draw_series(
                pts.iter()
                    .filter(|&&(t, s, _, _)| {
                        t > 0.0 && (s - t).abs() / t * 100.0 > CONFIDENT_WRONG_PCT
                    })
                    .map(|&(t, s, _, file)| {
                        let name = Path::new(file)
                            .file_stem()
                            .and_then(|n| n.to_str())
                            .unwrap_or(file)
                            .to_string();
                        EmptyElement::at((t, s)) + Text::new(name, (10, -8), font(15.0).color(&red))
                    }),
            )
            .map_err(|e| err(&e))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .margin(12)
        .legend_area_size(34)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(180, 180, 180))
        .label_font(font(16.0))
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
