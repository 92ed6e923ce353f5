//! Overlaid histograms with labelled marker lines.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{ReportError, draw_err};
use crate::frame::{Axes, MARGIN, SIZE, TITLE_H, chart_frame, colour, draw_legend, fmt_num, min_max, svg_document};

/// One named set of values of a [`histogram`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HistogramSeries {
    pub name: String,
    pub values: Vec<f64>,
}

/// Counts of `values` in `bins` equal bins spanning [lo, hi]; a value equal to `hi` falls in
/// the last bin, values outside the span and non-finite values are not counted.
pub fn bin_counts(values: &[f64], bins: usize, lo: f64, hi: f64) -> Vec<usize> {
    let mut counts = vec![0; bins];
    if bins == 0 {
        return counts;
    }
    for &v in values {
        if !v.is_finite() || v < lo || v > hi {
            continue;
        }
        let i = if hi > lo { ((v - lo) / (hi - lo) * bins as f64) as usize } else { 0 };
        counts[i.min(bins - 1)] += 1;
    }
    counts
}

/// Overlaid histograms with `bins` equal bins from 0 (or the minimum if negative) to the
/// maximum of all values, y = count, plus labelled vertical dashed marker lines such as
/// `("p50", 0.004)`. Non-finite values are skipped; no value left, or `bins == 0`, is an error.
pub fn histogram(
    title: &str,
    x_label: &str,
    series: &[HistogramSeries],
    bins: usize,
    markers: &[(String, f64)],
) -> Result<String, ReportError> {
    let what = format!("histogram '{title}'");
    if bins == 0 {
        return Err(ReportError::Invalid(format!("{what}: zero bins")));
    }
    let finite = || series.iter().flat_map(|s| &s.values).copied().filter(|v| v.is_finite());
    let Some((min, max)) = min_max(finite()) else {
        return Err(ReportError::Empty(what));
    };
    let lo = min.min(0.0);
    let hi = if max > lo { max } else { lo + 1.0 };
    let counts: Vec<Vec<usize>> = series.iter().map(|s| bin_counts(&s.values, bins, lo, hi)).collect();
    let markers: Vec<&(String, f64)> = markers.iter().filter(|m| m.1.is_finite()).collect();
    let x_hi = markers.iter().map(|m| m.1).fold(hi, f64::max);
    let x_hi = x_hi + 0.02 * (x_hi - lo);
    // Headroom above the bars, in pixels: the legend band, then one row per marker label.
    let axes = Axes::numeric(x_label, "count");
    let plot_h = f64::from(SIZE.1 - TITLE_H - 2 * MARGIN - axes.x_area);
    let legend_px = 22.0 + 19.0 * series.len() as f64;
    let head_px = legend_px + 18.0 * markers.len() as f64 + 8.0;
    let peak = counts.iter().flatten().copied().max().unwrap_or(0).max(1) as f64;
    let top = peak / (1.0 - (head_px / plot_h).min(0.6));
    let width = (hi - lo) / bins as f64;
    let alpha = if series.len() > 1 { 0.5 } else { 0.8 };
    svg_document(&what, SIZE, |root| {
        let count_fmt = |v: &f64| {
            if v.fract() == 0.0 { fmt_num(*v) } else { String::new() }
        };
        let axes = Axes { y_fmt: &count_fmt, ..axes };
        let mut chart = chart_frame(root, title, &axes, lo..x_hi, 0.0..top)?;
        for (i, (s, counts)) in series.iter().zip(&counts).enumerate() {
            let fill = colour(i).mix(alpha).filled();
            let bars = counts.iter().enumerate().filter(|(_, n)| **n > 0).map(|(b, &n)| {
                let x0 = lo + b as f64 * width;
                Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], fill)
            });
            chart
                .draw_series(bars)
                .map_err(draw_err(&what))?
                .label(s.name.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], fill));
        }
        for (j, (label, at)) in markers.iter().map(|m| (&m.0, m.1)).enumerate() {
            let style = BLACK.mix(0.75).stroke_width(2);
            chart.draw_series(DashedLineSeries::new([(at, 0.0), (at, top)], 6, 4, style)).map_err(draw_err(&what))?;
            // Text beside the line, on the side with more room.
            let (h, dx) = if at > lo + 0.6 * (x_hi - lo) { (HPos::Right, -4) } else { (HPos::Left, 4) };
            let font = ("sans-serif", 14).into_font().color(&BLACK).pos(Pos::new(h, VPos::Top));
            let y = top * (1.0 - (legend_px + 18.0 * j as f64) / plot_h);
            let text = Text::new(format!("{label} = {}", fmt_num(at)), (dx, 0), font);
            chart.draw_series([EmptyElement::at((at, y)) + text]).map_err(draw_err(&what))?;
        }
        draw_legend(&mut chart, &what)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::testing::{assert_svg_with, save_example};

    #[test]
    fn bin_counts_of_known_values() {
        let values = [0.0, 0.1, 0.2, 0.25, 0.5, 0.99, 1.0, 2.0, f64::NAN];
        assert_eq!(bin_counts(&values, 4, 0.0, 1.0), vec![3, 1, 1, 2]);
        assert_eq!(bin_counts(&values, 0, 0.0, 1.0), Vec::<usize>::new());
        assert_eq!(bin_counts(&[3.0, 3.0], 2, 3.0, 3.0), vec![2, 0]);
    }

    #[test]
    fn histogram_draws_one_bar_per_nonempty_bin() {
        // Bins of width 1 over [0, 5]: counts [1, 0, 2, 1, 1] -> four bars.
        let a = HistogramSeries { name: "transfer error".into(), values: vec![0.5, 2.2, 2.7, 3.5, 5.0] };
        let markers = [("p50".to_string(), 2.7), ("p99".to_string(), 4.9)];
        let svg = histogram("Effector error", "error [m]", std::slice::from_ref(&a), 5, &markers).unwrap();
        assert_svg_with(&svg, &["Effector error", "transfer error", "p50", "p99", "error [m]"]);
        let bar_fill = format!("opacity=\"0.8\" fill=\"#{:02X}{:02X}{:02X}\"", 31, 119, 180);
        let bars = svg.split("<rect").skip(1).filter(|r| r.contains(&bar_fill)).count();
        assert_eq!(bars, 4 + 1, "four bars and the legend swatch, looked for {bar_fill}");
        let b = HistogramSeries { name: "baseline".into(), values: (0..400).map(|i| (i % 37) as f64 * 0.15).collect() };
        let big = histogram("Overlaid", "error [m]", &[a, b], 30, &markers).unwrap();
        assert_svg_with(&big, &["Overlaid", "transfer error", "baseline"]);
        save_example("histogram_overlaid.svg", &big);
        // A skewed error distribution with its percentiles, as the pipeline draws it.
        let errors: Vec<f64> = (1..=2000).map(|i| 0.002 * (-(i as f64 / 2001.0).ln()).powf(1.5)).collect();
        let p = crate::stats::percentiles(&errors).unwrap();
        let marks = [("p50".to_string(), p.p50), ("p90".to_string(), p.p90), ("p99".to_string(), p.p99)];
        let one = HistogramSeries { name: "student 4R".into(), values: errors };
        let svg = histogram("Transfer error", "effector error [m]", &[one], 40, &marks).unwrap();
        assert_svg_with(&svg, &["Transfer error", "student 4R", "p90"]);
        save_example("histogram.svg", &svg);
        assert!(histogram("t", "x", &[], 10, &[]).is_err());
        let empty = HistogramSeries { name: "e".into(), values: vec![] };
        assert!(histogram("t", "x", &[empty], 10, &[]).is_err());
        assert!(histogram("t", "x", &[HistogramSeries { name: "z".into(), values: vec![1.0] }], 0, &[]).is_err());
    }
}
