//! Box plots grouped by category (Fig. 13 of the paper: the contacts per game of each agent,
//! grouped by the player it met): one box per series side by side within each group.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::boxes::{BOX_FILL, draw_box, legend_entry};
use crate::error::{ReportError, draw_err};
use crate::frame::{Axes, MARGIN, SIZE, TITLE_H, chart_frame, colour, draw_legend, min_max, svg_document};
use crate::stats::mean;

/// One category of a [`grouped_box_plot`] (for instance a player) with the values of each
/// series in it (for instance the contacts per game of each agent against that player).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BoxGroup {
    pub label: String,
    pub series: Vec<(String, Vec<f64>)>,
}

/// Share of a group's unit width taken by its boxes; the rest separates the groups.
const GROUP_W: f64 = 0.8;
/// Share of a series slot taken by its box; the rest separates the boxes of a group.
const BOX_W: f64 = 0.76;
/// The outline of the mean marker (a diamond), in pixels around the mean.
const DIAMOND: [(i32, i32); 5] = [(0, -5), (5, 0), (0, 5), (-5, 0), (0, -5)];

/// The x axis of the groups: group `g` is centred on `x = g`, and the tick marks (with the
/// group labels) are at the centres only. plotters' own `WithKeyPoints` would do, but it does
/// not take a tick label formatter, which the chart frame needs.
struct GroupAxis {
    inner: RangedCoordf64,
    groups: usize,
}

impl GroupAxis {
    fn new(groups: usize) -> Self {
        GroupAxis { inner: (-0.5..groups as f64 - 0.5).into(), groups }
    }
}

impl Ranged for GroupAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        // Light points (between the bold ones) would fall inside the groups.
        if hint.weight().allow_light_points() { Vec::new() } else { (0..self.groups).map(|g| g as f64).collect() }
    }
}

/// One non-empty box: where it goes and its finite values, sorted ascending.
struct GroupBox {
    group: usize,
    series: usize,
    values: Vec<f64>,
}

/// The series names in order of first appearance among the non-empty boxes, and those boxes.
/// A series name given twice in one group has its values pooled into one box.
fn collect_boxes(groups: &[BoxGroup]) -> (Vec<&str>, Vec<GroupBox>) {
    let (mut names, mut boxes): (Vec<&str>, Vec<GroupBox>) = (Vec::new(), Vec::new());
    for (group, g) in groups.iter().enumerate() {
        for (name, values) in &g.series {
            let values: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
            if values.is_empty() {
                continue;
            }
            let series = names.iter().position(|n| n == name).unwrap_or_else(|| {
                names.push(name);
                names.len() - 1
            });
            match boxes.iter_mut().find(|b| b.group == group && b.series == series) {
                Some(b) => b.values.extend(values),
                None => boxes.push(GroupBox { group, series, values }),
            }
        }
    }
    for b in &mut boxes {
        b.values.sort_by(f64::total_cmp);
    }
    (names, boxes)
}

/// Box plots grouped by category: the groups along the x axis with their labels under it,
/// and within each group one box per series, side by side in a fixed slot per series (a
/// series missing from a group leaves a gap there). Each series keeps its colour in every
/// group and has a legend entry. A box spans p25 to p75 with a line at the median, whiskers
/// reach p10 and p90, a white diamond marks the mean, and the individual values are drawn
/// as small horizontally jittered dots. The y axis starts at 0 (or the minimum if negative)
/// and leaves room for the legend above the highest value.
///
/// Non-finite values are skipped, a box with no value left is skipped (its series keeps its
/// slot if it has a box elsewhere); no box at all is [`ReportError::Empty`].
pub fn grouped_box_plot(title: &str, y_label: &str, groups: &[BoxGroup]) -> Result<String, ReportError> {
    let what = format!("grouped box plot '{title}'");
    let (names, boxes) = collect_boxes(groups);
    let Some((lo, hi)) = min_max(boxes.iter().flat_map(|b| b.values.iter().copied())) else {
        return Err(ReportError::Empty(what));
    };
    let lo = lo.min(0.0);
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let span = hi - lo;
    let bottom = if lo < 0.0 { lo - 0.05 * span } else { lo };
    // Headroom above the highest whisker or dot, in pixels: the legend with one row per
    // series and one for the mean, as the histogram does.
    let axes = Axes::numeric("", y_label);
    let plot_h = f64::from(SIZE.1 - TITLE_H - 2 * MARGIN - axes.x_area);
    let legend_px = 22.0 + 19.0 * (names.len() + 1) as f64 + 6.0;
    let top = bottom + (hi + 0.05 * span - bottom) / (1.0 - (legend_px / plot_h).min(0.6));
    let slot = GROUP_W / names.len() as f64;
    let half = 0.5 * BOX_W * slot;
    svg_document(&what, SIZE, |root| {
        // Group `g` is centred on x = g; its label is the tick label there.
        let label_of = |v: &f64| {
            let i = v.round();
            let on_centre = i >= 0.0 && (v - i).abs() < 1e-6;
            if on_centre { groups.get(i as usize).map(|g| g.label.clone()).unwrap_or_default() } else { String::new() }
        };
        let axes = Axes { x_fmt: &label_of, ..axes };
        let mut chart = chart_frame(root, title, &axes, GroupAxis::new(groups.len()), bottom..top)?;
        for (s, name) in names.iter().enumerate() {
            let c = colour(s);
            let sample = move |(x, y): (i32, i32)| {
                EmptyElement::at((x, y))
                    + Rectangle::new([(2, -7), (18, 7)], c.mix(BOX_FILL).filled())
                    + Rectangle::new([(2, -7), (18, 7)], c.stroke_width(2))
                    + PathElement::new([(2, 0), (18, 0)], BLACK.mix(0.8).stroke_width(2))
            };
            legend_entry(&mut chart, name, sample, &what)?;
        }
        let mean_sample = |(x, y): (i32, i32)| {
            EmptyElement::at((x + 10, y))
                + Polygon::new(DIAMOND.to_vec(), WHITE.filled())
                + PathElement::new(DIAMOND.to_vec(), BLACK.stroke_width(2))
        };
        legend_entry(&mut chart, "mean", mean_sample, &what)?;
        for b in &boxes {
            let centre = b.group as f64 - 0.5 * GROUP_W + slot * (b.series as f64 + 0.5);
            draw_box(&mut chart, centre, half, &b.values, colour(b.series), &what)?;
            let marker = EmptyElement::at((centre, mean(&b.values)))
                + Polygon::new(DIAMOND.to_vec(), WHITE.filled())
                + PathElement::new(DIAMOND.to_vec(), BLACK.stroke_width(2));
            chart.draw_series([marker]).map_err(draw_err(&what))?;
        }
        draw_legend(&mut chart, &what)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::testing::{assert_svg_with, count, fill, save_example, texts};

    /// About 50 contact counts per game, deterministic, around `level`.
    fn contacts(level: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| (level + 0.3 * level * (i as f64 * 2.39).sin()).round().max(0.0)).collect()
    }

    fn fig13() -> Vec<BoxGroup> {
        let agents = ["teacher aim", "random init", "student"];
        let players = ["const", "tremor", "lookahead", "expert"];
        players
            .iter()
            .enumerate()
            .map(|(p, player)| {
                let series = agents
                    .iter()
                    .enumerate()
                    // The student never met the expert: a gap in that group.
                    .filter(|&(a, _)| !(p == 3 && a == 2))
                    .map(|(a, agent)| (agent.to_string(), contacts(8.0 + 4.0 * a as f64 - p as f64, 50)))
                    .collect();
                BoxGroup { label: player.to_string(), series }
            })
            .collect()
    }

    #[test]
    fn one_box_per_nonempty_pair_with_labels_and_legend() {
        let mut groups = fig13();
        groups[1].series[0].1[3] = f64::NAN;
        groups[1].series[0].1[4] = f64::INFINITY;
        // An agent whose only values are NaN draws nothing and gets no legend entry.
        groups[2].series.push(("broken".into(), vec![f64::NAN; 5]));
        let svg = grouped_box_plot("Contacts per game", "contacts", &groups).unwrap();
        save_example("grouped_box_plot.svg", &svg);
        let words = ["Contacts per game", "contacts", "teacher aim", "random init", "student", "mean"];
        assert_svg_with(&svg, &words);
        let texts = texts(&svg);
        for player in ["const", "tremor", "lookahead", "expert"] {
            assert_eq!(texts.iter().filter(|t| t.trim() == player).count(), 1, "label {player} in {texts:?}");
        }
        assert!(!texts.iter().any(|t| t.contains("broken")), "{texts:?}");
        assert!(!svg.contains("NaN"));
        // Boxes per agent: the fill, plus the legend swatch; the student misses one group.
        for (s, boxes) in [(0, 4), (1, 4), (2, 3)] {
            assert_eq!(count(&svg, "<rect", &fill(colour(s), "0.15")), boxes + 1, "agent {s}");
            let dots = 50 * boxes - if s == 0 { 2 } else { 0 };
            assert_eq!(count(&svg, "<circle", &fill(colour(s), "0.35")), dots, "agent {s}");
        }
        assert_eq!(count(&svg, "<rect", &fill(colour(3), "0.15")), 0, "the broken agent drew no box");
        assert_eq!(count(&svg, "<polygon", "fill=\"#FFFFFF\""), 11 + 1, "a mean per box and the legend's");
    }

    #[test]
    fn boxes_keep_their_slot_and_colour_across_groups() {
        // Series listed in another order in the second group keep their slots and colours.
        let groups = [
            BoxGroup { label: "a".into(), series: vec![("x".into(), vec![1.0, 2.0]), ("y".into(), vec![3.0])] },
            BoxGroup { label: "b".into(), series: vec![("y".into(), vec![4.0]), ("x".into(), vec![5.0])] },
        ];
        let svg = grouped_box_plot("Order", "n", &groups).unwrap();
        for s in 0..2 {
            assert_eq!(count(&svg, "<rect", &fill(colour(s), "0.15")), 3, "series {s}");
        }
        // The same box centres, drawn in the other order: the x positions of the dots of `y`
        // in group a and of `x` in group b are one group apart.
        let dot_x = |c: RGBColor| -> Vec<i32> {
            let f = fill(c, "0.35");
            svg.split("<circle")
                .skip(1)
                .filter(|t| t.split('>').next().unwrap().contains(&f))
                .map(|t| t.split("cx=\"").nth(1).unwrap().split('"').next().unwrap().parse().unwrap())
                .collect()
        };
        let (xs, ys) = (dot_x(colour(0)), dot_x(colour(1)));
        assert_eq!((xs.len(), ys.len()), (3, 2));
        assert!(xs[0] < ys[0] && ys[0] < xs[2] && xs[2] < ys[1], "x {xs:?}, y {ys:?}");
        assert!(((ys[1] - ys[0]) - (xs[2] - xs[0])).abs() <= 6, "x {xs:?}, y {ys:?}");
    }

    #[test]
    fn nothing_to_draw_is_an_error() {
        assert!(matches!(grouped_box_plot("t", "y", &[]), Err(ReportError::Empty(_))));
        let empty = [
            BoxGroup { label: "a".into(), series: vec![] },
            BoxGroup { label: "b".into(), series: vec![("x".into(), vec![]), ("y".into(), vec![f64::NAN])] },
        ];
        assert!(matches!(grouped_box_plot("t", "y", &empty), Err(ReportError::Empty(_))));
        let one = [BoxGroup { label: "only".into(), series: vec![("x".into(), vec![0.0])] }];
        let svg = grouped_box_plot("One", "n", &one).unwrap();
        assert_svg_with(&svg, &["One", "only", "x", "mean"]);
        assert_eq!(count(&svg, "<circle", &fill(colour(0), "0.35")), 1);
    }
}
