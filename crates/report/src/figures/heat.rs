//! A heat map of a score over a 2-D window (the CoachGAN critic over bat-tip positions, the
//! paper's Fig. 2), with point sets and polylines (an arm) drawn over it.

use plotters::prelude::*;

use crate::error::{ReportError, draw_err};
use crate::frame::{Axes, MARGIN, SIZE, TITLE_H, chart_frame, colour, draw_legend_at, svg_document};

/// Values (>= 0) on a `cols` x `rows` grid of cells over `[x0, x1] x [y0, y1]`, row-major from
/// the bottom row; shaded from white (0) to dark blue (the grid's highest value).
#[derive(Debug, Clone, PartialEq)]
pub struct HeatGrid {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub cols: usize,
    pub rows: usize,
    pub values: Vec<f64>,
}

/// A named overlay of a [`heat_map`]: dots, or one polyline through the points.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    pub name: String,
    pub points: Vec<[f64; 2]>,
    pub polyline: bool,
}

/// White (0) to dark blue (1).
fn shade(v: f64) -> RGBColor {
    let t = v.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(mix(255.0, 8.0), mix(255.0, 48.0), mix(255.0, 107.0))
}

/// The grid as coloured cells on an equal-aspect frame, the overlays on top with a legend.
pub fn heat_map(
    title: &str,
    x_label: &str,
    y_label: &str,
    grid: &HeatGrid,
    overlays: &[Overlay],
) -> Result<String, ReportError> {
    let what = format!("heat map '{title}'");
    if grid.cols == 0 || grid.rows == 0 || grid.values.len() != grid.cols * grid.rows {
        return Err(ReportError::Empty(what));
    }
    svg_document(&what, SIZE, |root| {
        let axes = Axes::numeric(x_label, y_label);
        // Side margins that give the plotting area the window's aspect.
        let plot_h = SIZE.1 - TITLE_H - 2 * MARGIN - axes.x_area;
        let aspect = (grid.x[1] - grid.x[0]) / (grid.y[1] - grid.y[0]);
        let plot_w = (f64::from(plot_h) * aspect) as u32;
        let side = (SIZE.0 - 2 * MARGIN - axes.y_area).saturating_sub(plot_w) / 2;
        let area = root.margin(0, 0, side, side);
        let mut chart = chart_frame(&area, title, &axes, grid.x[0]..grid.x[1], grid.y[0]..grid.y[1])?;
        let (dx, dy) = ((grid.x[1] - grid.x[0]) / grid.cols as f64, (grid.y[1] - grid.y[0]) / grid.rows as f64);
        let top = grid.values.iter().copied().fold(0.0, f64::max);
        let top = if top > 0.0 { top } else { 1.0 };
        let cells = (0..grid.rows).flat_map(|r| (0..grid.cols).map(move |c| (r, c))).map(|(r, c)| {
            let (x, y) = (grid.x[0] + c as f64 * dx, grid.y[0] + r as f64 * dy);
            Rectangle::new([(x, y), (x + dx, y + dy)], shade(grid.values[r * grid.cols + c] / top).filled())
        });
        chart.draw_series(cells).map_err(draw_err(&what))?;
        for (i, o) in overlays.iter().enumerate() {
            let c = colour(i + 1);
            let points: Vec<(f64, f64)> = o.points.iter().map(|p| (p[0], p[1])).collect();
            if o.polyline {
                chart
                    .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(3)))
                    .map_err(draw_err(&what))?
                    .label(o.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)));
                chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, c.filled()))).map_err(draw_err(&what))?;
            } else {
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 4, c.filled())))
                    .map_err(draw_err(&what))?
                    .label(o.name.clone())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
            }
        }
        // Lower left: the high scores are where the ball meets the arm, up and to the right.
        draw_legend_at(&mut chart, SeriesLabelPosition::LowerLeft, &what)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_take_their_shade_and_a_wrong_grid_is_an_error() {
        let grid = HeatGrid { x: [0.0, 2.0], y: [0.0, 1.0], cols: 2, rows: 1, values: vec![0.0, 0.5] };
        let arm = Overlay { name: "arm".into(), points: vec![[0.0, 0.0], [1.0, 0.5]], polyline: true };
        let svg = heat_map("t", "x", "y", &grid, &[arm]).unwrap();
        assert!(svg.contains("#FFFFFF") || svg.contains("#ffffff"), "the 0 cell is white");
        assert!(svg.contains("#08306B") || svg.contains("#08306b"), "the highest cell is dark blue");
        assert!(svg.lines().any(|l| l.trim() == "arm"), "the legend names the overlay");
        let bad = HeatGrid { values: vec![0.5], ..grid };
        assert!(heat_map("t", "x", "y", &bad, &[]).is_err());
    }
}
