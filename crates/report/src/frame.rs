//! The common frame of every figure: one colour palette ([`colour`]), one SVG document
//! wrapper ([`svg_document`]) and one chart frame ([`chart_frame`]: title strip, axes, axis
//! labels, mesh) used by the charts of [`crate::figures`] and the panels of [`crate::arms`].

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{ReportError, draw_err};

/// Size of every chart.
pub const SIZE: (u32, u32) = (640, 420);
/// Height of the title strip above a chart frame.
pub const TITLE_H: u32 = 30;
/// Margin around the plotting area of a frame.
pub const MARGIN: u32 = 10;

pub type Area<'b> = DrawingArea<SVGBackend<'b>, Shift>;
pub type Chart<'b, X, Y> = ChartContext<'b, SVGBackend<'b>, Cartesian2d<X, Y>>;

/// A fixed palette (Tableau 10): index `i` gives the same colour in every figure.
pub fn colour(i: usize) -> RGBColor {
    const PALETTE: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

/// A compact number for tick labels: at most four significant digits, exponent form for
/// very small or large magnitudes.
pub fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !v.is_finite() {
        return if v.is_finite() { "0".into() } else { v.to_string() };
    }
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

pub fn fmt_tick(v: &f64) -> String {
    fmt_num(*v)
}

/// Axis labels, tick formatters and label-area sizes of a frame.
pub struct Axes<'f, XV, YV> {
    pub x_label: &'f str,
    pub y_label: &'f str,
    pub x_fmt: &'f dyn Fn(&XV) -> String,
    pub y_fmt: &'f dyn Fn(&YV) -> String,
    pub x_labels: usize,
    pub y_labels: usize,
    /// Height of the area under the plot (tick labels and x label), pixels.
    pub x_area: u32,
    /// Width of the area left of the plot (tick labels and y label), pixels.
    pub y_area: u32,
}

impl<'f, XV, YV> Axes<'f, XV, YV> {
    /// Axes with the given labels and tick formatters and the default sizes.
    pub fn new(
        x_label: &'f str,
        y_label: &'f str,
        x_fmt: &'f dyn Fn(&XV) -> String,
        y_fmt: &'f dyn Fn(&YV) -> String,
    ) -> Self {
        Axes { x_label, y_label, x_fmt, y_fmt, x_labels: 8, y_labels: 7, x_area: 46, y_area: 66 }
    }
}

impl<'f> Axes<'f, f64, f64> {
    /// Two numeric axes with the default sizes.
    pub fn numeric(x_label: &'f str, y_label: &'f str) -> Self {
        Axes::new(x_label, y_label, &fmt_tick, &fmt_tick)
    }
}

/// The common frame of every chart: a title strip on top of `area`, then axes with tick
/// labels, axis descriptions and a light mesh. Returns the chart to draw series on.
pub fn chart_frame<'b, X, Y>(
    area: &Area<'b>,
    title: &str,
    axes: &Axes<'_, X::Value, Y::Value>,
    x: X,
    y: Y,
) -> Result<Chart<'b, X::CoordDescType, Y::CoordDescType>, ReportError>
where
    X: AsRangedCoord,
    Y: AsRangedCoord,
    X::CoordDescType: ValueFormatter<X::Value>,
    Y::CoordDescType: ValueFormatter<Y::Value>,
{
    let what = format!("chart '{title}'");
    let (top, body) = area.split_vertically(TITLE_H);
    let (w, _) = top.dim_in_pixel();
    let title_style =
        ("sans-serif", 20, FontStyle::Bold).into_text_style(&top).pos(Pos::new(HPos::Center, VPos::Center));
    top.draw(&Text::new(title.to_string(), ((w / 2) as i32, (TITLE_H / 2) as i32), title_style))
        .map_err(draw_err(&what))?;
    let mut chart = ChartBuilder::on(&body)
        .margin(MARGIN)
        .x_label_area_size(axes.x_area)
        .y_label_area_size(axes.y_area)
        .build_cartesian_2d(x, y)
        .map_err(draw_err(&what))?;
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(axes.x_labels)
        .y_labels(axes.y_labels)
        .x_label_formatter(axes.x_fmt)
        .y_label_formatter(axes.y_fmt)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .axis_style(BLACK.mix(0.7))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16));
    if !axes.x_label.is_empty() {
        mesh.x_desc(axes.x_label);
    }
    if !axes.y_label.is_empty() {
        mesh.y_desc(axes.y_label);
    }
    mesh.draw().map_err(draw_err(&what))?;
    Ok(chart)
}

/// Runs `draw` on a white SVG canvas of `size` and returns the document.
pub fn svg_document(
    what: &str,
    size: (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), ReportError>,
) -> Result<String, ReportError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err(what))?;
        draw(&root)?;
        root.present().map_err(draw_err(what))?;
    }
    Ok(buf)
}

/// The range of `values` widened by `pad` of its span on each side (or by a unit if flat).
pub fn padded(lo: f64, hi: f64, pad: f64) -> Range<f64> {
    let span = hi - lo;
    if span > 0.0 {
        lo - pad * span..hi + pad * span
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        lo - d..hi + d
    }
}

pub fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

pub fn draw_legend<X: Ranged, Y: Ranged>(chart: &mut Chart<'_, X, Y>, what: &str) -> Result<(), ReportError> {
    draw_legend_at(chart, SeriesLabelPosition::UpperRight, what)
}

/// The legend of every chart, at `position` (where the chart's data leaves room).
pub fn draw_legend_at<X: Ranged, Y: Ranged>(
    chart: &mut Chart<'_, X, Y>,
    position: SeriesLabelPosition,
    what: &str,
) -> Result<(), ReportError> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(draw_err(what))
}

/// Helpers shared by the figure tests (of this crate and of the tasks' figures).
#[doc(hidden)]
pub mod testing {
    use plotters::style::RGBColor;

    /// Writes a figure the tests drew under the temp dir's `report-examples/`, to look at.
    pub fn save_example(name: &str, svg: &str) {
        let dir = std::env::temp_dir().join("report-examples");
        std::fs::create_dir_all(&dir).expect("create the examples folder");
        std::fs::write(dir.join(name), svg).expect("write example");
    }

    /// The SVG attributes of a fill of colour `c` at `opacity`.
    pub fn fill(c: RGBColor, opacity: &str) -> String {
        format!("opacity=\"{opacity}\" fill=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2)
    }

    /// The `tag` elements whose attributes contain `attrs`.
    pub fn count(svg: &str, tag: &str, attrs: &str) -> usize {
        svg.split(tag).skip(1).filter(|t| t.split('>').next().unwrap().contains(attrs)).count()
    }

    /// The text contents of the SVG's <text> elements.
    pub fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.to_string()))
            .collect()
    }

    pub fn assert_svg_with(svg: &str, words: &[&str]) {
        assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "{}", &svg[..80.min(svg.len())]);
        let texts = texts(svg);
        for w in words {
            assert!(texts.iter().any(|t| t.contains(w)), "no <text> with {w:?} in {texts:?}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_numbers_are_compact() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(0.0125), "0.0125");
        assert_eq!(fmt_num(123.456), "123.5");
        assert_eq!(fmt_num(1e-4), "1e-4");
        assert_eq!(fmt_num(2.0), "2");
    }
}
