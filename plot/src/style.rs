//! The look every figure shares: the embedded DejaVu Sans font, the colour cycle, grid, axis
//! and text colours, and the legend box.

use std::sync::OnceLock;

use plotters::chart::MeshStyle;
use plotters::prelude::*;
use plotters::style::register_font;

use crate::PlotError;

/// DejaVu Sans, regular weight (see `assets/LICENSE-DejaVu.txt`).
static FONT_REGULAR: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// DejaVu Sans, bold weight (see `assets/LICENSE-DejaVu.txt`).
static FONT_BOLD: &[u8] = include_bytes!("../assets/DejaVuSans-Bold.ttf");

/// The font family name every text style of the kit uses.
pub const FAMILY: &str = "sans-serif";

/// Colour cycle for data series (the "tab10" palette, darkest entries first).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];
/// Major grid lines.
pub const GRID_BOLD: RGBColor = RGBColor(218, 218, 218);
/// Minor grid lines.
pub const GRID_LIGHT: RGBColor = RGBColor(243, 243, 243);
/// Axis lines.
pub const AXIS: RGBColor = RGBColor(70, 70, 70);
/// Text.
pub const TEXT: RGBColor = RGBColor(30, 30, 30);

/// Registers the embedded font once per process (for the generic family names plotters
/// uses). Every drawing function calls this first.
pub fn ensure_fonts() -> Result<(), PlotError> {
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

/// Regular text of `size` pixels in the text colour.
pub fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&TEXT)
}

/// Bold text of `size` pixels in the text colour (titles, event labels).
pub fn bold(size: f64) -> TextStyle<'static> {
    (FAMILY, size, FontStyle::Bold).into_font().color(&TEXT)
}

/// Gives `mesh` the kit's look: grid and axis colours, at most four minor lines between major
/// ones, tick labels of `label_px` and axis descriptions of `desc_px` pixels.
pub fn style_mesh<'m, 'a, 'b, X, Y, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    label_px: f64,
    desc_px: f64,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged,
    Y: Ranged,
    DB: DrawingBackend,
{
    mesh.bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .max_light_lines(4)
        .axis_style(AXIS)
        .label_style(font(label_px))
        .axis_desc_style(font(desc_px))
}

/// Draws the legend of `chart`'s labelled series at `pos`, in a white box.
pub fn legend<'a, 'b: 'a, X, Y>(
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
        .map_err(PlotError::backend)
}

/// The legend sample of a line of colour `c`: a short stroke centred on `(x, y)`.
pub fn line_sample(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x - 12, y), (x + 12, y)], c.stroke_width(3))
}
