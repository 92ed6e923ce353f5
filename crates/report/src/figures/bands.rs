//! Curves with a translucent band around each, such as the mean impact height of each agent
//! against the latent code z with its p25-p75 band.

use plotters::prelude::*;

use crate::error::{ReportError, draw_err};
use crate::frame::{Axes, MARGIN, SIZE, TITLE_H, chart_frame, colour, draw_legend, min_max, padded, svg_document};

/// One named curve of [`curves_with_bands`]: points `(x, mean, low, high)`, the band running
/// from `low` to `high` around the line through `(x, mean)`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Band {
    pub name: String,
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// Opacity of the bands: several of them may overlap and the lines must show through.
const BAND: f64 = 0.2;

/// A kept point: `x`, the mean and, if both ends are finite, the band's (low, high).
type Kept = (f64, f64, Option<(f64, f64)>);

/// The points of a curve with a finite x and mean, sorted by x (a band is drawn along x).
fn kept_points(band: &Band) -> Vec<Kept> {
    let mut kept: Vec<Kept> = band
        .points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|&(x, m, lo, hi)| (x, m, (lo.is_finite() && hi.is_finite()).then(|| (lo.min(hi), lo.max(hi)))))
        .collect();
    kept.sort_by(|a, b| a.0.total_cmp(&b.0));
    kept
}

/// The runs of consecutive points that have a band: `(x, low, high)` each.
fn band_runs(kept: &[Kept]) -> Vec<Vec<(f64, f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64, f64)>> = Vec::new();
    let mut open = false;
    for &(x, _, band) in kept {
        match band {
            Some((lo, hi)) if open => runs.last_mut().expect("an open run").push((x, lo, hi)),
            Some((lo, hi)) => runs.push(vec![(x, lo, hi)]),
            None => {}
        }
        open = band.is_some();
    }
    runs
}

/// Curves with bands: for each curve a line with markers through its `(x, mean)` points and
/// a translucent band of the same colour between `low` and `high`, one colour per curve (by
/// its position in `curves`) and a legend. Points are drawn in the order of x. Points with a
/// non-finite x or mean are skipped; a point with a non-finite low or high has no band, so
/// the band breaks there (a band point with no band neighbour is drawn as a short bar).
/// Curves with no point left are left out; none left is [`ReportError::Empty`].
pub fn curves_with_bands(title: &str, x_label: &str, y_label: &str, curves: &[Band]) -> Result<String, ReportError> {
    let what = format!("band chart '{title}'");
    let kept: Vec<Vec<Kept>> = curves.iter().map(kept_points).collect();
    let all = || kept.iter().flatten();
    let ys = all().flat_map(|&(_, m, b)| [m].into_iter().chain(b.into_iter().flat_map(|(lo, hi)| [lo, hi])));
    let (Some((x0, x1)), Some((y0, y1))) = (min_max(all().map(|p| p.0)), min_max(ys)) else {
        return Err(ReportError::Empty(what));
    };
    // Room for the end markers at both ends of x, and for the legend above the curves.
    let x = padded(x0, x1, 0.03);
    let y = padded(y0, y1, 0.05);
    let axes = Axes::numeric(x_label, y_label);
    let plot_h = f64::from(SIZE.1 - TITLE_H - 2 * MARGIN - axes.x_area);
    let shown = kept.iter().filter(|k| !k.is_empty()).count();
    let legend_px = 22.0 + 19.0 * shown as f64 + 6.0;
    let top = y.start + (y.end - y.start) / (1.0 - (legend_px / plot_h).min(0.6));
    svg_document(&what, SIZE, |root| {
        let mut chart = chart_frame(root, title, &axes, x, y.start..top)?;
        // All the bands first, so that no band covers another curve's line.
        for (i, points) in kept.iter().enumerate() {
            let fill = colour(i).mix(BAND);
            for run in band_runs(points) {
                if let [(x, lo, hi)] = run[..] {
                    let bar = PathElement::new([(x, lo), (x, hi)], fill.stroke_width(8));
                    chart.draw_series([bar]).map_err(draw_err(&what))?;
                    continue;
                }
                let outline: Vec<(f64, f64)> =
                    run.iter().map(|p| (p.0, p.1)).chain(run.iter().rev().map(|p| (p.0, p.2))).collect();
                chart.draw_series([Polygon::new(outline, fill.filled())]).map_err(draw_err(&what))?;
            }
        }
        for (i, (curve, points)) in curves.iter().zip(&kept).enumerate().filter(|(_, (_, k))| !k.is_empty()) {
            let c = colour(i);
            let line = points.iter().map(|p| (p.0, p.1));
            let sample = move |(x, y): (i32, i32)| {
                EmptyElement::at((x, y))
                    + Rectangle::new([(0, -6), (20, 6)], c.mix(BAND).filled())
                    + PathElement::new([(0, 0), (20, 0)], c.stroke_width(2))
                    + Circle::new((10, 0), 3, c.filled())
            };
            chart
                .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))
                .map_err(draw_err(&what))?
                .label(curve.name.clone())
                .legend(sample);
            chart.draw_series(line.map(|p| Circle::new(p, 3, c.filled()))).map_err(draw_err(&what))?;
        }
        draw_legend(&mut chart, &what)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::testing::{assert_svg_with, save_example};

    fn count(svg: &str, tag: &str, attrs: &str) -> usize {
        svg.split(tag).skip(1).filter(|t| t.split('>').next().unwrap().contains(attrs)).count()
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    /// Mean impact height against z, with a p25-p75 band widening with z.
    fn agent(name: &str, gain: f64, n: usize) -> Band {
        let points = (0..n)
            .map(|i| {
                let z = -1.0 + 2.0 * i as f64 / (n - 1) as f64;
                let m = 1.0 + gain * z;
                (z, m, m - 0.05 - 0.05 * (z + 1.0), m + 0.05 + 0.04 * (z + 1.0))
            })
            .collect();
        Band { name: name.into(), points }
    }

    #[test]
    fn one_line_markers_and_band_per_curve() {
        let curves = [agent("teacher aim", 0.4, 9), agent("random init", 0.1, 9)];
        let svg = curves_with_bands("Impact height against z", "z", "impact height (L)", &curves).unwrap();
        save_example("curves_with_bands.svg", &svg);
        assert_svg_with(&svg, &["Impact height against z", "teacher aim", "random init", "z", "impact height (L)"]);
        for i in 0..2 {
            let c = hex(colour(i));
            assert_eq!(count(&svg, "<polygon", &format!("opacity=\"0.2\" fill=\"{c}\"")), 1, "curve {i}");
            // Nine markers and the legend's.
            assert_eq!(count(&svg, "<circle", &format!("opacity=\"1\" fill=\"{c}\"")), 9 + 1, "curve {i}");
        }
    }

    #[test]
    fn bands_break_where_low_or_high_is_not_finite() {
        let mut curve = agent("student", 0.3, 10);
        curve.points[3].2 = f64::NAN; // breaks the band: runs 0..=2 and 4..
        curve.points[5].3 = f64::INFINITY; // breaks again: 4 alone (a bar), then 6..=9
        curve.points[8].1 = f64::NAN; // no point at all, and no break in the band
        curve.points.swap(0, 9); // the order of the input does not matter
        let svg = curves_with_bands("Broken", "z", "h", std::slice::from_ref(&curve)).unwrap();
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let c = hex(colour(0));
        assert_eq!(count(&svg, "<polygon", &format!("fill=\"{c}\"")), 2, "two bands");
        let bars = count(&svg, "<polyline", &format!("opacity=\"0.2\" stroke=\"{c}\""));
        assert_eq!(bars, 1, "one bar for the lone band point");
        assert_eq!(count(&svg, "<circle", &format!("opacity=\"1\" fill=\"{c}\"")), 9 + 1);
        // The band runs themselves.
        let runs = band_runs(&kept_points(&curve));
        assert_eq!(runs.iter().map(Vec::len).collect::<Vec<_>>(), [3, 1, 3]);
        assert!(runs.iter().flatten().all(|p| p.1 <= p.2));
    }

    #[test]
    fn curves_without_points_are_left_out() {
        let none = Band { name: "none".into(), points: vec![(f64::NAN, 1.0, 0.0, 2.0), (0.0, f64::NAN, 0.0, 1.0)] };
        assert!(matches!(curves_with_bands("t", "x", "y", &[]), Err(ReportError::Empty(_))));
        assert!(matches!(curves_with_bands("t", "x", "y", std::slice::from_ref(&none)), Err(ReportError::Empty(_))));
        // Without any band, the line and markers remain; the empty curve keeps its colour slot.
        let bare = Band { name: "bare".into(), points: vec![(0.0, 1.0, f64::NAN, 2.0), (1.0, 2.0, 1.0, f64::NAN)] };
        let svg = curves_with_bands("Bare", "x", "y", &[none, bare]).unwrap();
        assert_svg_with(&svg, &["Bare", "bare"]);
        assert!(!crate::frame::testing::texts(&svg).iter().any(|t| t.contains("none")));
        assert_eq!(svg.matches("<polygon").count(), 0);
        assert_eq!(count(&svg, "<circle", &format!("opacity=\"1\" fill=\"{}\"", hex(colour(1)))), 2 + 1);
        assert_eq!(count(&svg, "<circle", &format!("fill=\"{}\"", hex(colour(0)))), 0);
    }
}
