//! The accuracy of the Tennis task (Fig. 11 right of the paper): for each of several target
//! heights, the distribution of the wall impact heights of the shots aimed at it.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use tsl_report::error::{ReportError, draw_err};
use tsl_report::figures::boxes::{draw_box, legend_entry};
use tsl_report::frame::{
    Axes, MARGIN, SIZE, TITLE_H, chart_frame, colour, draw_legend_at, min_max, padded, svg_document,
};

/// The wall impact heights of the shots aimed at one target height, for
/// [`impact_distribution`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImpactSet {
    pub target: f64,
    pub impacts: Vec<f64>,
}

/// Impact height against target height on a square plotting area with the same range on
/// both axes: for each set, its impacts as dots jittered horizontally around `x = target`, a
/// box from p25 to p75 with a line at the median, whiskers from p10 to p90, and a dashed
/// `y = x` diagonal ("perfect aim"). Non-finite impacts are skipped, and so are sets with a
/// non-finite target or no impact left; no set left is [`ReportError::Empty`].
pub fn impact_distribution(title: &str, targets: &[ImpactSet]) -> Result<String, ReportError> {
    let what = format!("impact distribution '{title}'");
    let sets: Vec<(f64, Vec<f64>)> = targets
        .iter()
        .filter(|s| s.target.is_finite())
        .map(|s| {
            let mut v: Vec<f64> = s.impacts.iter().copied().filter(|v| v.is_finite()).collect();
            v.sort_by(f64::total_cmp);
            (s.target, v)
        })
        .filter(|(_, v)| !v.is_empty())
        .collect();
    let Some((lo, hi)) = min_max(sets.iter().flat_map(|(t, v)| v.iter().copied().chain([*t]))) else {
        return Err(ReportError::Empty(what));
    };
    // Half the box width: 30 % of the smallest gap between targets, or 6 % of the span.
    let mut ts: Vec<f64> = sets.iter().map(|s| s.0).collect();
    ts.sort_by(f64::total_cmp);
    let gap = ts.windows(2).map(|w| w[1] - w[0]).filter(|g| *g > 0.0).fold(f64::INFINITY, f64::min);
    let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    let half = if gap.is_finite() { 0.3 * gap } else { 0.06 * span }.min(0.06 * span);
    let (lo, hi) = (lo.min(ts[0] - 1.5 * half), hi.max(ts[ts.len() - 1] + 1.5 * half));
    let range = padded(lo, hi, 0.05);
    svg_document(&what, SIZE, |root| {
        let axes = Axes::numeric("target height (L)", "impact height (L)");
        // Side margins that make the plotting area square.
        let plot_h = SIZE.1 - TITLE_H - 2 * MARGIN - axes.x_area;
        let side = (SIZE.0 - 2 * MARGIN - axes.y_area).saturating_sub(plot_h) / 2;
        let area = root.margin(0, 0, side, side);
        let mut chart = chart_frame(&area, title, &axes, range.clone(), range.clone())?;
        let grey = BLACK.mix(0.5);
        chart
            .draw_series(DashedLineSeries::new([(range.start, range.start), (range.end, range.end)], 8, 5, grey.into()))
            .map_err(draw_err(&what))?
            .label("perfect aim")
            .legend(move |(x, y)| DashedPathElement::new([(x, y), (x + 20, y)], 5, 3, grey.stroke_width(1)));
        // The sets are told apart by their position: the legend explains the parts of a
        // box with grey samples.
        let grey = RGBColor(90, 90, 90);
        legend_entry(&mut chart, "shots", move |(x, y)| Circle::new((x + 10, y), 3, grey.filled()), &what)?;
        let box_sample = move |(x, y): (i32, i32)| {
            EmptyElement::at((x, y))
                + Rectangle::new([(2, -6), (18, 6)], grey.stroke_width(2))
                + PathElement::new([(2, 0), (18, 0)], BLACK.mix(0.8).stroke_width(3))
        };
        legend_entry(&mut chart, "p25-p75, median", box_sample, &what)?;
        let whisker_sample =
            move |(x, y): (i32, i32)| PathElement::new([(x + 10, y - 7), (x + 10, y + 7)], grey.stroke_width(2));
        legend_entry(&mut chart, "p10-p90", whisker_sample, &what)?;
        for (k, (t, v)) in sets.iter().enumerate() {
            draw_box(&mut chart, *t, half, v, colour(k), &what)?;
        }
        draw_legend_at(&mut chart, SeriesLabelPosition::UpperLeft, &what)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tsl_report::frame::testing::{assert_svg_with, count, fill, save_example};

    #[test]
    fn one_box_and_one_dot_per_shot_for_each_target() {
        // Six targets with 100 shots each, aimed a little low and spread more for high targets.
        let mut sets: Vec<ImpactSet> = (0..6)
            .map(|k| {
                let target = 0.4 + 0.2 * k as f64;
                let spread = 0.02 + 0.01 * k as f64;
                let impacts = (0..100).map(|i| target - 0.01 + spread * (i as f64 * 2.39).sin()).collect();
                ImpactSet { target, impacts }
            })
            .collect();
        sets[2].impacts[7] = f64::NAN;
        sets.insert(3, ImpactSet { target: 0.9, impacts: vec![f64::NAN] });
        sets.push(ImpactSet { target: f64::NAN, impacts: vec![1.0] });
        let svg = impact_distribution("Wall impacts", &sets).unwrap();
        save_example("impact_distribution.svg", &svg);
        assert_svg_with(
            &svg,
            &["Wall impacts", "target height (L)", "impact height (L)", "perfect aim", "shots", "p10-p90"],
        );
        assert!(!svg.contains("NaN"));
        for k in 0..6 {
            let shots = if k == 2 { 99 } else { 100 };
            assert_eq!(count(&svg, "<circle", &fill(colour(k), "0.35")), shots, "set {k}");
            assert_eq!(count(&svg, "<rect", &fill(colour(k), "0.15")), 1, "set {k}");
        }
        assert_eq!(count(&svg, "<circle", &fill(colour(6), "0.35")), 0, "the skipped sets drew nothing");
    }

    #[test]
    fn no_impact_is_an_error() {
        assert!(matches!(impact_distribution("t", &[]), Err(ReportError::Empty(_))));
        let empty = [ImpactSet { target: 1.0, impacts: vec![] }, ImpactSet { target: 0.5, impacts: vec![f64::NAN] }];
        assert!(matches!(impact_distribution("t", &empty), Err(ReportError::Empty(_))));
        let one = impact_distribution("One", &[ImpactSet { target: 1.0, impacts: vec![1.0] }]).unwrap();
        assert_svg_with(&one, &["One", "perfect aim"]);
        assert_eq!(count(&one, "<circle", &fill(colour(0), "0.35")), 1);
    }
}
