//! Drawings of planar robot arms (Fig. 10 of the paper: teacher and student configurations).
//!
//! A figure is a grid of panels sharing one world window drawn with equal aspect, each panel
//! built on the common chart frame (`frame.rs`), with a legend strip at the bottom.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{ReportError, draw_err};
use crate::frame::{Area, Axes, Chart, MARGIN, TITLE_H, chart_frame, colour, svg_document};

mod geometry;
mod legend;
pub use geometry::clip_polyline;
use geometry::validate;
use legend::{LEGEND_ROW_H, draw_legend_strip, layout_legend, legend_entries};

/// One panel of an [`arm_grid`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ArmPanel {
    pub title: String,
    pub arms: Vec<ArmDrawing>,
    /// Optional extra polylines (e.g. effector paths), each with a colour index.
    pub paths: Vec<(Vec<[f64; 2]>, usize)>,
}

/// One arm pose: joint points from the base (first) to the effector (last).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ArmDrawing {
    pub joints: Vec<[f64; 2]>,
    /// Palette index, shared with the legend.
    pub colour: usize,
    /// Drawn light and thin with hollow joints (the start pose); otherwise solid (the end pose).
    pub faded: bool,
    /// Written next to the effector.
    pub label: Option<String>,
}

/// A circle arc in the background of every panel (e.g. the border of the task region);
/// angles in radians, counter-clockwise from `from` to `to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    pub centre: [f64; 2],
    pub radius: f64,
    pub from: f64,
    pub to: f64,
}

const FIG_TITLE_H: u32 = 38;
const PANEL_X_AREA: u32 = 30;
const PANEL_Y_AREA: u32 = 44;

/// A grid of panels (`cols` columns) that all show the world window `[x0, x1, y0, y1]` with
/// equal aspect, and a legend mapping colour indices to names.
pub fn arm_grid(
    title: &str,
    panels: &[ArmPanel],
    cols: usize,
    window: [f64; 4],
    legend: &[(usize, String)],
) -> Result<String, ReportError> {
    arm_grid_with_arcs(title, panels, cols, window, legend, &[])
}

/// [`arm_grid`] with circle arcs drawn in the background of every panel.
pub fn arm_grid_with_arcs(
    title: &str,
    panels: &[ArmPanel],
    cols: usize,
    window: [f64; 4],
    legend: &[(usize, String)],
    arcs: &[Arc],
) -> Result<String, ReportError> {
    let what = format!("arm drawing '{title}'");
    validate(&what, panels, cols, window, arcs)?;
    let cols = cols.min(panels.len());
    let rows = panels.len().div_ceil(cols);
    let [x0, x1, y0, y1] = window;
    // Plotting area of a panel: equal aspect, at most 260 px wide and 420 px high.
    let aspect = (y1 - y0) / (x1 - x0);
    let plot_w = 260.0_f64.min(420.0 / aspect);
    let (plot_w, plot_h) = (plot_w.round() as u32, (plot_w * aspect).round().max(1.0) as u32);
    let cell = (plot_w + PANEL_Y_AREA + 2 * MARGIN, TITLE_H + plot_h + PANEL_X_AREA + 2 * MARGIN);
    let width = (cell.0 * cols as u32).max(360);
    let entries = legend_entries(legend);
    let legend_rows = layout_legend(&entries, width).last().map_or(1, |e| e.1 + 1);
    let height = FIG_TITLE_H + cell.1 * rows as u32 + LEGEND_ROW_H * legend_rows as u32 + 8;

    svg_document(&what, (width, height), |root| {
        let (top, rest) = root.split_vertically(FIG_TITLE_H);
        let (grid, legend_area) = rest.split_vertically(cell.1 * rows as u32);
        let font = ("sans-serif", 22, FontStyle::Bold).into_text_style(&top);
        let at = ((width / 2) as i32, (FIG_TITLE_H / 2) as i32);
        top.draw(&Text::new(title.to_string(), at, font.pos(Pos::new(HPos::Center, VPos::Center))))
            .map_err(draw_err(&what))?;
        let grid = grid.margin(0, 0, 0, width - cell.0 * cols as u32);
        let cells = grid.split_evenly((rows, cols));
        for (panel, area) in panels.iter().zip(&cells) {
            draw_panel(area, panel, window, arcs, &what)?;
        }
        draw_legend_strip(&legend_area, &entries, width, &what)
    })
}

fn draw_panel(area: &Area, panel: &ArmPanel, window: [f64; 4], arcs: &[Arc], what: &str) -> Result<(), ReportError> {
    let [x0, x1, y0, y1] = window;
    let axes = Axes { x_labels: 5, y_labels: 5, x_area: PANEL_X_AREA, y_area: PANEL_Y_AREA, ..Axes::numeric("", "") };
    let mut chart = chart_frame(area, &panel.title, &axes, x0..x1, y0..y1)?;
    // Plotters does not clip to the plotting area: clip every polyline to the window.
    let mut draw = |points: Vec<(f64, f64)>, style: ShapeStyle| {
        let pieces = clip_polyline(&points, window).into_iter().map(|piece| PathElement::new(piece, style));
        chart.draw_series(pieces).map(|_| ()).map_err(draw_err(what))
    };
    for arc in arcs {
        let n = ((arc.to - arc.from).abs() / std::f64::consts::TAU * 180.0).ceil().max(8.0) as usize;
        let point = |k: usize| {
            let t = arc.from + (arc.to - arc.from) * k as f64 / n as f64;
            (arc.centre[0] + arc.radius * t.cos(), arc.centre[1] + arc.radius * t.sin())
        };
        draw((0..=n).map(point).collect(), BLACK.mix(0.35).stroke_width(1))?;
    }
    for (path, c) in &panel.paths {
        draw(path.iter().map(|p| (p[0], p[1])).collect(), colour(*c).mix(0.6).stroke_width(1))?;
    }
    // Start poses first so that the end poses lie on top.
    for arm in panel.arms.iter().filter(|a| a.faded).chain(panel.arms.iter().filter(|a| !a.faded)) {
        draw_arm(&mut chart, arm, window, what)?;
    }
    Ok(())
}

fn draw_arm(
    chart: &mut Chart<'_, RangedCoordf64, RangedCoordf64>,
    arm: &ArmDrawing,
    window: [f64; 4],
    what: &str,
) -> Result<(), ReportError> {
    let c = colour(arm.colour);
    let (line, width, fill) = if arm.faded { (c.mix(0.4), 2, WHITE.to_rgba()) } else { (c.to_rgba(), 3, c.to_rgba()) };
    let points: Vec<(f64, f64)> = arm.joints.iter().map(|p| (p[0], p[1])).collect();
    let inside = |p: &&(f64, f64)| window[0] <= p.0 && p.0 <= window[1] && window[2] <= p.1 && p.1 <= window[3];
    let base = points.iter().take(1).filter(inside);
    let base = base.map(|&p| EmptyElement::at(p) + Rectangle::new([(-6, -6), (6, 6)], BLACK.mix(0.55).filled()));
    chart.draw_series(base).map_err(draw_err(what))?;
    let links =
        clip_polyline(&points, window).into_iter().map(|piece| PathElement::new(piece, line.stroke_width(width)));
    chart.draw_series(links).map_err(draw_err(what))?;
    let joints = points.iter().filter(inside).map(|&p| {
        EmptyElement::at(p) + Circle::new((0, 0), 3, fill.filled()) + Circle::new((0, 0), 3, line.stroke_width(1))
    });
    chart.draw_series(joints).map_err(draw_err(what))?;
    if let Some(label) = &arm.label {
        let font = ("sans-serif", 13).into_font().color(&line).pos(Pos::new(HPos::Left, VPos::Bottom));
        let effector = points.iter().skip(points.len() - 1).filter(inside);
        let text = effector.map(|&p| EmptyElement::at(p) + Text::new(label.clone(), (6, -5), font.clone()));
        chart.draw_series(text).map_err(draw_err(what))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::testing::save_example;

    /// Joint points of a planar serial arm with the given link lengths and joint angles.
    fn arm(links: &[f64], angles: &[f64]) -> Vec<[f64; 2]> {
        let (mut p, mut phi) = ([0.0, 0.0], 0.0);
        let mut joints = vec![p];
        for (l, q) in links.iter().zip(angles) {
            phi += q;
            p = [p[0] + l * f64::cos(phi), p[1] + l * f64::sin(phi)];
            joints.push(p);
        }
        joints
    }

    fn panels() -> Vec<ArmPanel> {
        (0..4)
            .map(|k| {
                let t = k as f64 * 0.4;
                let teacher = |faded, a: f64| ArmDrawing {
                    joints: arm(&[0.3; 5], &[a, 0.3, 0.2, -0.4, 0.5]),
                    colour: 0,
                    faded,
                    label: None,
                };
                let student = |faded, a: f64| ArmDrawing {
                    joints: arm(&[0.4, 0.35, 0.4, 0.3], &[a + 0.5, -0.4, 0.6, 0.3]),
                    colour: 1,
                    faded,
                    label: (!faded).then(|| "S".to_string()),
                };
                let path = (0..20).map(|i| [1.0 + 0.02 * i as f64, 0.5 + t * 0.1 * i as f64 / 20.0]).collect();
                ArmPanel {
                    title: format!("trial {k}"),
                    arms: vec![teacher(true, t), student(true, t), teacher(false, t + 0.6), student(false, t + 0.6)],
                    paths: vec![(path, 2)],
                }
            })
            .collect()
    }

    fn legend() -> Vec<(usize, String)> {
        vec![(0, "teacher 5R".to_string()), (1, "student 4R".to_string())]
    }

    #[test]
    fn one_polyline_per_arm_and_legend_names() {
        let panels = panels();
        let arcs = [Arc { centre: [0.0, 0.0], radius: 1.5, from: -1.0, to: 2.5 }];
        let svg =
            arm_grid_with_arcs("Teacher and student", &panels, 2, [-1.0, 2.0, -0.6, 1.9], &legend(), &arcs).unwrap();
        save_example("arm_grid.svg", &svg);
        let bare: Vec<ArmPanel> = panels.iter().map(|p| ArmPanel { arms: vec![], ..p.clone() }).collect();
        let without =
            arm_grid_with_arcs("Teacher and student", &bare, 2, [-1.0, 2.0, -0.6, 1.9], &legend(), &arcs).unwrap();
        let n_arms: usize = panels.iter().map(|p| p.arms.len()).sum();
        assert_eq!(svg.matches("<polyline").count() - without.matches("<polyline").count(), n_arms);
        for word in ["Teacher and student", "teacher 5R", "student 4R", "trial 3", "start pose", "end pose", ">\nS\n<"]
        {
            assert!(svg.contains(word), "{word:?} missing");
        }
        assert!(svg.starts_with("<svg"));
    }

    /// The pixel points of the first polyline drawn in `stroke` colour.
    fn polyline_points(svg: &str, stroke: &str) -> Vec<(f64, f64)> {
        let tag = svg.split("<polyline").skip(1).find(|t| t.contains(stroke)).expect("polyline");
        let points = tag.split("points=\"").nth(1).unwrap().split('"').next().unwrap();
        points
            .split_whitespace()
            .map(|p| p.split_once(',').unwrap())
            .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
            .collect()
    }

    #[test]
    fn equal_aspect_in_a_wide_window() {
        let unit = |joints, colour| ArmDrawing { joints, colour, faded: false, label: None };
        let panel = ArmPanel {
            title: "p".into(),
            arms: vec![unit(vec![[0.0, 0.0], [1.0, 0.0]], 2), unit(vec![[0.0, 0.0], [0.0, 1.0]], 3)],
            paths: vec![],
        };
        let svg = arm_grid("Aspect", &[panel], 3, [-1.0, 3.0, -0.5, 1.5], &[]).unwrap();
        let h = polyline_points(&svg, "#2CA02C");
        let v = polyline_points(&svg, "#D62728");
        let (dx, dy) = ((h[1].0 - h[0].0).abs(), (v[1].1 - v[0].1).abs());
        assert!(dx > 50.0 && (dx - dy).abs() <= 2.0, "1 m is {dx} px across and {dy} px up");
    }

    #[test]
    fn bad_inputs_are_errors() {
        let panels = panels();
        assert!(matches!(arm_grid("t", &[], 2, [0.0, 1.0, 0.0, 1.0], &[]), Err(ReportError::Empty(_))));
        assert!(arm_grid("t", &panels, 0, [0.0, 1.0, 0.0, 1.0], &[]).is_err());
        assert!(arm_grid("t", &panels, 2, [1.0, 1.0, 0.0, 1.0], &[]).is_err());
        let empty_arm = ArmPanel { arms: vec![ArmDrawing::default()], ..ArmPanel::default() };
        assert!(arm_grid("t", &[empty_arm], 1, [0.0, 1.0, 0.0, 1.0], &[]).is_err());
        let nan_arm = ArmPanel {
            arms: vec![ArmDrawing { joints: vec![[f64::NAN, 0.0]], ..ArmDrawing::default() }],
            ..ArmPanel::default()
        };
        assert!(arm_grid("t", &[nan_arm], 1, [0.0, 1.0, 0.0, 1.0], &[]).is_err());
        // A panel with nothing in it is fine.
        assert!(arm_grid("t", &[ArmPanel::default()], 1, [0.0, 1.0, 0.0, 1.0], &[]).is_ok());
    }
}
