//! Charts as SVG documents (640x420): line charts, scatter plots, histograms, bar charts,
//! curves with bands, grouped box plots, heat maps, all drawn on the common chart frame (`frame.rs`).

use plotters::coord::ranged1d::{Ranged, SegmentValue};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{ReportError, draw_err};
use crate::frame::{
    Axes, Chart, MARGIN, SIZE, TITLE_H, chart_frame, colour, draw_legend, fmt_num, fmt_tick, min_max, padded,
    svg_document,
};

mod bands;
pub use bands::{Band, curves_with_bands};
pub mod boxes;
mod grouped;
pub use grouped::{BoxGroup, grouped_box_plot};
mod heat;
pub use heat::{HeatGrid, Overlay, heat_map};
mod histogram;
pub use histogram::{HistogramSeries, bin_counts, histogram};

/// Charts of this module placed side by side in one SVG document (each keeps its own size; the
/// document is as wide as their sum and as high as the highest). Anything but this module's
/// charts (an `<svg width=.. height=..>` root) is [`ReportError::Empty`].
pub fn side_by_side(panels: &[String]) -> Result<String, ReportError> {
    let size = |svg: &str, key: &str| -> Option<u32> {
        let head = &svg[..svg.find('>')?];
        let at = head.find(&format!(" {key}=\""))? + key.len() + 3;
        head[at..].split('"').next()?.parse().ok()
    };
    let mut body = String::new();
    let (mut width, mut height) = (0u32, 0u32);
    for panel in panels {
        let (Some(w), Some(h)) = (size(panel, "width"), size(panel, "height")) else {
            return Err(ReportError::Empty("side-by-side figure: a panel is not an <svg> chart".into()));
        };
        body.push_str(&panel.trim().replacen("<svg ", &format!("<svg x=\"{width}\" "), 1));
        body.push('\n');
        width += w;
        height = height.max(h);
    }
    if panels.is_empty() {
        return Err(ReportError::Empty("side-by-side figure: no panel".into()));
    }
    Ok(format!(
        "<svg width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" xmlns=\"http://www.w3.org/2000/svg\">\n{body}</svg>\n"
    ))
}

/// One named line of a [`line_chart`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Several named lines with a legend; `log_y` draws the y axis logarithmically (points with
/// y <= 0 are skipped). Non-finite points are skipped; no point left is an error.
pub fn line_chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
) -> Result<String, ReportError> {
    let what = format!("line chart '{title}'");
    let kept: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| {
            let ok = |&&(x, y): &&(f64, f64)| x.is_finite() && y.is_finite() && (!log_y || y > 0.0);
            s.points.iter().filter(ok).copied().collect()
        })
        .collect();
    let all = || kept.iter().flatten();
    let (Some((x0, x1)), Some((y0, y1))) = (min_max(all().map(|p| p.0)), min_max(all().map(|p| p.1))) else {
        return Err(ReportError::Empty(what));
    };
    let x = padded(x0, x1, 0.0);
    svg_document(&what, SIZE, |root| {
        let axes = Axes::numeric(x_label, y_label);
        if log_y {
            let (lo, hi) = if y1 > y0 { (y0 / 1.3, y1 * 1.3) } else { (y0 / 2.0, y1 * 2.0) };
            let mut chart = chart_frame(root, title, &axes, x, (lo..hi).log_scale())?;
            draw_lines(&mut chart, series, &kept, &what)
        } else {
            let mut chart = chart_frame(root, title, &axes, x, padded(y0, y1, 0.05))?;
            draw_lines(&mut chart, series, &kept, &what)
        }
    })
}

fn draw_lines<Y: Ranged<ValueType = f64>>(
    chart: &mut Chart<'_, RangedCoordf64, Y>,
    series: &[Series],
    kept: &[Vec<(f64, f64)>],
    what: &str,
) -> Result<(), ReportError> {
    for (i, (s, points)) in series.iter().zip(kept).enumerate() {
        let c = colour(i);
        if points.len() == 1 {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(draw_err(what))?;
        }
        chart
            .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
            .map_err(draw_err(what))?
            .label(s.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)));
    }
    draw_legend(chart, what)
}

/// A 2-D point cloud with the same range on both axes, drawn on a square plotting area, as
/// small semi-transparent dots. Non-finite points are skipped; no point left is an error.
pub fn scatter(title: &str, x_label: &str, y_label: &str, points: &[(f64, f64)]) -> Result<String, ReportError> {
    let what = format!("scatter plot '{title}'");
    let kept: Vec<(f64, f64)> = points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    let Some((lo, hi)) = min_max(kept.iter().flat_map(|&(x, y)| [x, y])) else {
        return Err(ReportError::Empty(what));
    };
    let range = padded(lo, hi, 0.05);
    svg_document(&what, SIZE, |root| {
        let axes = Axes::numeric(x_label, y_label);
        // Side margins that make the plotting area square.
        let plot_h = SIZE.1 - TITLE_H - 2 * MARGIN - axes.x_area;
        let side = (SIZE.0 - 2 * MARGIN - axes.y_area).saturating_sub(plot_h) / 2;
        let area = root.margin(0, 0, side, side);
        let mut chart = chart_frame(&area, title, &axes, range.clone(), range)?;
        let dot = colour(0).mix(0.35).filled();
        chart.draw_series(kept.iter().map(|&p| Circle::new(p, 2, dot))).map_err(draw_err(&what))?;
        Ok(())
    })
}

/// A bar chart, one bar per `(label, value, error)`, with optional error bars (value ± err)
/// and the value written above each bar. Bars with a non-finite value are left out.
pub fn bar_chart(title: &str, y_label: &str, bars: &[(String, f64, Option<f64>)]) -> Result<String, ReportError> {
    let what = format!("bar chart '{title}'");
    let err = |e: Option<f64>| e.filter(|e| e.is_finite()).map_or(0.0, f64::abs);
    let finite = || bars.iter().filter(|b| b.1.is_finite());
    let ends = finite().flat_map(|b| [b.1 - err(b.2), b.1 + err(b.2), 0.0]);
    let (Some((lo, hi)), true) = (min_max(ends), finite().next().is_some()) else {
        return Err(ReportError::Empty(what));
    };
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
    let y = (lo - if lo < 0.0 { 0.1 * (hi - lo) } else { 0.0 })..hi + 0.12 * (hi - lo);
    svg_document(&what, SIZE, |root| {
        let label_of = |v: &SegmentValue<usize>| match v {
            SegmentValue::CenterOf(i) => bars.get(*i).map(|b| b.0.clone()).unwrap_or_default(),
            _ => String::new(),
        };
        let axes = Axes { x_labels: bars.len(), ..Axes::new("", y_label, &label_of, &fmt_tick) };
        // An integer range includes its end: 0..n-1 gives n segments.
        let x = (0..bars.len() - 1).into_segmented();
        let mut chart = chart_frame(root, title, &axes, x, y)?;
        let font = ("sans-serif", 13).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Bottom));
        for (i, (_, v, e)) in bars.iter().enumerate().filter(|b| b.1.1.is_finite()) {
            let (v, e) = (*v, err(*e));
            let (a, b) = (SegmentValue::Exact(i), SegmentValue::Exact(i + 1));
            let mut bar = Rectangle::new([(a, 0.0), (b, v)], colour(i).mix(0.85).filled());
            bar.set_margin(0, 0, 14, 14);
            chart.draw_series([bar]).map_err(draw_err(&what))?;
            let at = |y: f64| (SegmentValue::CenterOf(i), y);
            if e > 0.0 {
                let style = BLACK.stroke_width(2);
                let cap = |y| EmptyElement::at(at(y)) + PathElement::new([(-7, 0), (7, 0)], style);
                chart.draw_series([PathElement::new([at(v - e), at(v + e)], style)]).map_err(draw_err(&what))?;
                chart.draw_series([cap(v - e), cap(v + e)]).map_err(draw_err(&what))?;
            }
            let text = Text::new(fmt_num(v), (0, -4), font.clone());
            chart.draw_series([EmptyElement::at(at(v.max(0.0) + e)) + text]).map_err(draw_err(&what))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::testing::{assert_svg_with, save_example};

    #[test]
    fn line_chart_has_title_legend_and_handles_log() {
        let curve = |k: f64| (0..200).map(|i| (i as f64, (-(i as f64) / k).exp() + 1e-4)).collect();
        let series = [
            Series { name: "teacher 5R".into(), points: curve(30.0) },
            Series { name: "student 4R".into(), points: curve(60.0) },
        ];
        let svg = line_chart("Training loss", "epoch", "loss", &series, true).unwrap();
        assert_svg_with(&svg, &["Training loss", "teacher 5R", "student 4R", "epoch", "loss"]);
        save_example("line_chart.svg", &svg);
        let lin = line_chart("Linear", "x", "y", &series[..1], false).unwrap();
        assert_svg_with(&lin, &["Linear", "teacher 5R"]);
        let bad = [Series { name: "neg".into(), points: vec![(0.0, -1.0), (1.0, 0.0)] }];
        assert!(matches!(line_chart("t", "x", "y", &bad, true), Err(ReportError::Empty(_))));
        assert!(line_chart("t", "x", "y", &[], false).is_err());
        let one = [Series { name: "dot".into(), points: vec![(1.0, 2.0)] }];
        assert_svg_with(&line_chart("One", "x", "y", &one, false).unwrap(), &["One", "dot"]);
    }

    #[test]
    fn scatter_has_title_and_dots() {
        let points: Vec<(f64, f64)> =
            (0..300).map(|i| ((i as f64 * 0.37).sin() * (i as f64 / 300.0), (i as f64 * 0.37).cos() * 0.5)).collect();
        let svg = scatter("Latent code z", "z1", "z2", &points).unwrap();
        assert_svg_with(&svg, &["Latent code z", "z1", "z2"]);
        assert_eq!(svg.matches("<circle").count(), 300);
        save_example("scatter.svg", &svg);
        assert!(scatter("t", "x", "y", &[]).is_err());
        assert!(scatter("t", "x", "y", &[(f64::NAN, 1.0)]).is_err());
    }

    #[test]
    fn side_by_side_places_each_chart_after_the_last() {
        let one = bar_chart("Left", "y", &[("a".into(), 1.0, None)]).unwrap();
        let two = bar_chart("Right", "y", &[("b".into(), 2.0, None)]).unwrap();
        let both = side_by_side(&[one, two]).unwrap();
        assert!(both.starts_with("<svg width=\"1280\" height=\"420\""), "{}", &both[..80]);
        assert!(both.contains("<svg x=\"0\" width=\"640\"") && both.contains("<svg x=\"640\" width=\"640\""));
        assert_eq!(both.matches("<svg").count(), 3);
        assert_eq!(both.matches("</svg>").count(), 3);
        assert_svg_with(&both, &["Left", "Right"]);
        assert!(side_by_side(&[]).is_err());
        assert!(side_by_side(&["<g></g>".to_string()]).is_err());
    }

    #[test]
    fn bar_chart_has_labels_and_error_bars() {
        let bars = vec![
            ("direct".to_string(), 0.031, Some(0.004)),
            ("transfer".to_string(), 0.012, Some(0.002)),
            ("retrained".to_string(), 0.009, None),
        ];
        let svg = bar_chart("Mean effector error", "error [m]", &bars).unwrap();
        assert_svg_with(&svg, &["Mean effector error", "direct", "transfer", "retrained", "error [m]"]);
        save_example("bar_chart.svg", &svg);
        assert!(bar_chart("t", "y", &[]).is_err());
        assert!(bar_chart("t", "y", &[("nan".into(), f64::NAN, None)]).is_err());
        let neg = bar_chart("Signed", "v", &[("a".into(), -2.0, Some(1.0)), ("b".into(), 3.0, None)]).unwrap();
        assert_svg_with(&neg, &["Signed", "a", "b"]);
        let one = bar_chart("Single", "v", &[("only".into(), 1.5, None)]).unwrap();
        assert_svg_with(&one, &["Single", "only"]);
    }
}
