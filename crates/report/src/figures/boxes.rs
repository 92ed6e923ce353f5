//! What the box plots of the crate share: the box statistics, the deterministic jitter of
//! the dots and the drawing of one box over its dots, so that every box plot of the
//! workspace (the grouped one here, a task's own) reads the same way.

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::error::{ReportError, draw_err};
use crate::frame::Chart;
use crate::stats::quantile;

/// Opacity of the box fill: light enough for the dots to show through.
pub const BOX_FILL: f64 = 0.15;
/// Opacity of the dots of the individual values.
pub const DOT: f64 = 0.35;

/// p10, p25, p50, p75 and p90 of a slice sorted ascending.
pub fn box_stats(sorted: &[f64]) -> [f64; 5] {
    [0.1, 0.25, 0.5, 0.75, 0.9].map(|q| quantile(sorted, q))
}

/// A deterministic jitter in [-1, 1) for the `i`-th point (the golden-ratio sequence, so that
/// any prefix of the points spreads evenly).
pub fn jitter(i: usize) -> f64 {
    let u = (0.5 + i as f64 * 0.618_033_988_749_895).fract();
    2.0 * u - 1.0
}

/// One box at `x = centre`, `2 half` wide, over the values `sorted` (ascending, not empty) in
/// colour `c`: a light fill from p25 to p75, the values as dots jittered across 80 % of the
/// box, the box outline, a dark median line and whiskers from p10 to p90 with caps. The dots
/// come before the outline and the median so that a crowd of dots cannot hide them.
pub fn draw_box<X: Ranged<ValueType = f64>>(
    chart: &mut Chart<'_, X, RangedCoordf64>,
    centre: f64,
    half: f64,
    sorted: &[f64],
    c: RGBColor,
    what: &str,
) -> Result<(), ReportError> {
    let (t, [p10, p25, p50, p75, p90]) = (centre, box_stats(sorted));
    let corners = [(t - half, p25), (t + half, p75)];
    chart.draw_series([Rectangle::new(corners, c.mix(BOX_FILL).filled())]).map_err(draw_err(what))?;
    let dot = c.mix(DOT).filled();
    let dots = sorted.iter().enumerate().map(|(i, &y)| Circle::new((t + 0.8 * half * jitter(i), y), 2, dot));
    chart.draw_series(dots).map_err(draw_err(what))?;
    chart.draw_series([Rectangle::new(corners, c.stroke_width(2))]).map_err(draw_err(what))?;
    let median = PathElement::new([(t - half, p50), (t + half, p50)], BLACK.mix(0.8).stroke_width(3));
    chart.draw_series([median]).map_err(draw_err(what))?;
    let cap = 0.5 * half;
    let whiskers = [
        [(t, p25), (t, p10)],
        [(t, p75), (t, p90)],
        [(t - cap, p10), (t + cap, p10)],
        [(t - cap, p90), (t + cap, p90)],
    ];
    chart.draw_series(whiskers.map(|w| PathElement::new(w, c.stroke_width(2)))).map_err(draw_err(what))?;
    Ok(())
}

/// A legend entry without anything drawn on the chart: plotters attaches legend entries to
/// series, and an empty series lets a figure list its entries in the order it wants.
pub fn legend_entry<'b, X, E, F>(
    chart: &mut Chart<'b, X, RangedCoordf64>,
    label: &str,
    sample: F,
    what: &str,
) -> Result<(), ReportError>
where
    X: Ranged<ValueType = f64>,
    E: IntoDynElement<'b, SVGBackend<'b>, (i32, i32)>,
    F: Fn((i32, i32)) -> E + 'b,
{
    let nothing = std::iter::empty::<Circle<(f64, f64), i32>>();
    chart.draw_series(nothing).map_err(draw_err(what))?.label(label).legend(sample);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_stats_and_jitter() {
        let sorted: Vec<f64> = (1..=11).map(f64::from).collect();
        assert_eq!(box_stats(&sorted), [2.0, 3.5, 6.0, 8.5, 10.0]);
        let j: Vec<f64> = (0..100).map(jitter).collect();
        assert!(j.iter().all(|v| (-1.0..1.0).contains(v)));
        assert_eq!(j, (0..100).map(jitter).collect::<Vec<_>>());
        assert!(j.iter().filter(|v| **v < 0.0).count().abs_diff(50) <= 2, "{j:?}");
    }
}
