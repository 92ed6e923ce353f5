//! One drawn game of the Tennis task: a planar arm whose last link is a bat bounces a ball
//! against a vertical wall, aiming each wall impact at a target height.
//!
//! The game is drawn in world coordinates with equal aspect on the common chart frame
//! (`frame.rs`), with a legend strip and a caption ("N wall impacts") under it. Polylines are
//! clipped to the world window as in [`tsl_report::arms`].

use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use tsl_report::arms::clip_polyline;
use tsl_report::error::{ReportError, draw_err};
use tsl_report::frame::{
    Area, Axes, Chart, MARGIN, TITLE_H, chart_frame, colour, fmt_num, min_max, padded, svg_document,
};

/// One game of the Tennis task in world coordinates (y up), for [`tennis_game`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TennisDrawing {
    /// A few sampled arm poses, each the joint points from the base to the effector; the last
    /// segment of a pose is the bat. Earlier poses are drawn faded, the last one solid.
    pub arm_poses: Vec<Vec<[f64; 2]>>,
    /// The ball's centre over the game, drawn as a thin line.
    pub ball_path: Vec<[f64; 2]>,
    /// The ball is drawn as a circle of this radius at the last point of `ball_path`.
    pub ball_radius: f64,
    /// The wall is the vertical line `x = wall_x`.
    pub wall_x: f64,
    /// The target height of the wall impacts, marked on the wall.
    pub target: f64,
    /// Heights of the wall impacts, marked on the wall.
    pub impacts: Vec<f64>,
    /// The fail height (the game ends when the ball falls below it), drawn dashed.
    pub floor: Option<f64>,
    /// World window `[x0, x1, y0, y1]`; `None` fits every point with a margin.
    pub window: Option<[f64; 4]>,
}

const ARM: usize = 0;
const BALL: usize = 1;
const BAT: usize = 2;
const TARGET: usize = 3;
const IMPACT: usize = 4;
const WALL: RGBColor = RGBColor(105, 105, 105);
/// Largest plotting area (width, height) in pixels; the window's aspect decides which binds.
const MAX_PLOT: (f64, f64) = (560.0, 440.0);
const MIN_WIDTH: u32 = 480;
const ROW_H: u32 = 24;
const FONT: f64 = 15.0;

/// A legend sample: a line of some width, a dashed line or a square marker.
#[derive(Clone, Copy)]
enum Swatch {
    Line(RGBColor, u32),
    Dashed,
    Square(RGBColor),
}

/// One game as an SVG document: the arm poses (bat drawn thicker in its own colour), the
/// ball's path and the ball, the wall with the target and the impacts marked on it, and the
/// fail height. Non-finite points and values are skipped; no arm point and no ball point left
/// is [`ReportError::Empty`], an empty or non-finite `window` is [`ReportError::Invalid`].
pub fn tennis_game(title: &str, game: &TennisDrawing) -> Result<String, ReportError> {
    let what = format!("tennis game '{title}'");
    let finite = |p: &&[f64; 2]| p[0].is_finite() && p[1].is_finite();
    let to_points = |ps: &[[f64; 2]]| -> Vec<(f64, f64)> { ps.iter().filter(finite).map(|p| (p[0], p[1])).collect() };
    let poses: Vec<Vec<(f64, f64)>> = game.arm_poses.iter().map(|p| to_points(p)).filter(|p| !p.is_empty()).collect();
    let path = to_points(&game.ball_path);
    if poses.is_empty() && path.is_empty() {
        return Err(ReportError::Empty(format!("{what}: no arm pose and no ball point")));
    }
    let scene = Scene {
        wall: game.wall_x.is_finite().then_some(game.wall_x),
        target: game.target.is_finite().then_some(game.target),
        impacts: game.impacts.iter().copied().filter(|v| v.is_finite()).collect(),
        floor: game.floor.filter(|f| f.is_finite()),
        ball: path.last().copied().zip((game.ball_radius.is_finite()).then_some(game.ball_radius.abs())),
        poses,
        path,
    };
    let window = match game.window {
        Some(w) if w.iter().all(|v| v.is_finite()) && w[1] > w[0] && w[3] > w[2] => w,
        Some(w) => return Err(ReportError::Invalid(format!("{what}: window {w:?}"))),
        None => scene.fit(),
    };
    let [x0, x1, y0, y1] = window;
    let aspect = (y1 - y0) / (x1 - x0);
    let plot_w = MAX_PLOT.0.min(MAX_PLOT.1 / aspect);
    let (plot_w, plot_h) = (plot_w.round().max(1.0) as u32, (plot_w * aspect).round().max(1.0) as u32);
    let axes = Axes::numeric("x", "y");
    let frame = (plot_w + axes.y_area + 2 * MARGIN, TITLE_H + plot_h + axes.x_area + 2 * MARGIN);
    let width = frame.0.max(MIN_WIDTH);
    let entries = scene.legend();
    let rows = layout(&entries, width).last().map_or(0, |e| e.1 + 1) as u32 + 1;
    let height = frame.1 + ROW_H * rows + 8;

    svg_document(&what, (width, height), |root| {
        let (top, strip) = root.split_vertically(frame.1);
        let left = (width - frame.0) / 2;
        let top = top.margin(0, 0, left, width - frame.0 - left);
        let mut chart = chart_frame(&top, title, &axes, x0..x1, y0..y1)?;
        scene.draw(&mut chart, window, f64::from(plot_w) / (x1 - x0), &what)?;
        draw_strip(&strip, &entries, &scene.caption(), width, &what)
    })
}

/// The finite content of a [`TennisDrawing`].
struct Scene {
    poses: Vec<Vec<(f64, f64)>>,
    path: Vec<(f64, f64)>,
    /// Centre and radius.
    ball: Option<((f64, f64), f64)>,
    wall: Option<f64>,
    target: Option<f64>,
    impacts: Vec<f64>,
    floor: Option<f64>,
}

impl Scene {
    /// A window around every point, padded by 8 % of its span on each side.
    fn fit(&self) -> [f64; 4] {
        let points = || self.poses.iter().flatten().chain(&self.path);
        let ball = self.ball.map(|((x, y), r)| [(x - r, y - r), (x + r, y + r)]).into_iter().flatten();
        let xs = points().map(|p| p.0).chain(ball.clone().map(|p| p.0)).chain(self.wall);
        let on_wall = self.wall.map(|_| self.impacts.iter().copied().chain(self.target)).into_iter().flatten();
        let ys = points().map(|p| p.1).chain(ball.map(|p| p.1)).chain(on_wall).chain(self.floor);
        // Both are Some: there is at least one arm or ball point.
        let ((xa, xb), (ya, yb)) = (min_max(xs).unwrap_or((0.0, 1.0)), min_max(ys).unwrap_or((0.0, 1.0)));
        let (x, y) = (padded(xa, xb, 0.08), padded(ya, yb, 0.08));
        [x.start, x.end, y.start, y.end]
    }

    fn legend(&self) -> Vec<(&'static str, Swatch)> {
        let mut entries = vec![("arm", Swatch::Line(colour(ARM), 3)), ("bat", Swatch::Line(colour(BAT), 7))];
        if !self.path.is_empty() {
            entries.push(("ball", Swatch::Square(colour(BALL))));
        }
        if self.wall.is_some() {
            entries.push(("wall", Swatch::Line(WALL, 5)));
            if self.target.is_some() {
                entries.push(("target height", Swatch::Line(colour(TARGET), 4)));
            }
            if !self.impacts.is_empty() {
                entries.push(("wall impact", Swatch::Square(colour(IMPACT))));
            }
        }
        if self.floor.is_some() {
            entries.push(("fail height", Swatch::Dashed));
        }
        entries
    }

    /// "N wall impacts", and the mean distance of the impacts to the target.
    fn caption(&self) -> String {
        let n = self.impacts.len();
        let mut text = format!("{n} wall impact{}", if n == 1 { "" } else { "s" });
        if let (Some(t), true) = (self.target, n > 0) {
            let miss = self.impacts.iter().map(|y| (y - t).abs()).sum::<f64>() / n as f64;
            text += &format!(", mean |impact - target| = {}", fmt_num(miss));
        }
        text
    }

    fn draw(&self, chart: &mut Chart2, w: [f64; 4], px_per_unit: f64, what: &str) -> Result<(), ReportError> {
        let [x0, x1, y0, y1] = w;
        let inside = |(x, y): (f64, f64)| x0 <= x && x <= x1 && y0 <= y && y <= y1;
        let line = |chart: &mut Chart2, points: &[(f64, f64)], style: ShapeStyle| {
            let pieces = clip_polyline(points, w).into_iter().map(|piece| PathElement::new(piece, style));
            chart.draw_series(pieces).map(|_| ()).map_err(draw_err(what))
        };
        if let Some(f) = self.floor.filter(|f| (y0..=y1).contains(f)) {
            let style = BLACK.mix(0.55).stroke_width(2);
            chart.draw_series(DashedLineSeries::new([(x0, f), (x1, f)], 8, 5, style)).map_err(draw_err(what))?;
        }
        if let Some(wall) = self.wall.filter(|x| (x0..=x1).contains(x)) {
            // Hatching behind the wall, 12 px apart, then the wall itself.
            let h = 12.0 / px_per_unit;
            let n = ((y1 - y0) / h).ceil() as usize;
            for k in 0..=n {
                let y = y0 - h + k as f64 * h;
                line(chart, &[(wall, y), (wall + h, y + h)], WALL.mix(0.5).stroke_width(1))?;
            }
            chart
                .draw_series([PathElement::new([(wall, y0), (wall, y1)], WALL.stroke_width(5))])
                .map_err(draw_err(what))?;
        }
        line(chart, &self.path, colour(BALL).mix(0.7).stroke_width(1))?;
        let n = self.poses.len();
        for (i, pose) in self.poses.iter().enumerate() {
            let solid = i + 1 == n;
            let alpha = if solid { 1.0 } else { 0.15 + 0.3 * i as f64 / (n - 1) as f64 };
            let (link_w, bat_w) = if solid { (3, 7) } else { (2, 4) };
            let bat_from = pose.len().saturating_sub(2);
            if bat_from > 0 {
                line(chart, &pose[..=bat_from], colour(ARM).mix(alpha).stroke_width(link_w))?;
            }
            if pose.len() > 1 {
                line(chart, &pose[bat_from..], colour(BAT).mix(alpha).stroke_width(bat_w))?;
            }
        }
        if let Some(pose) = self.poses.last() {
            let base = pose.iter().take(1).copied().filter(|&p| inside(p));
            let base = base.map(|p| EmptyElement::at(p) + Rectangle::new([(-6, -6), (6, 6)], BLACK.mix(0.55).filled()));
            chart.draw_series(base).map_err(draw_err(what))?;
            let joints = pose[..pose.len().saturating_sub(1)].iter().skip(1).copied().filter(|&p| inside(p));
            chart.draw_series(joints.map(|p| Circle::new(p, 3, colour(ARM).filled()))).map_err(draw_err(what))?;
        }
        if let Some(wall) = self.wall.filter(|x| (x0..=x1).contains(x)) {
            let marks = self.impacts.iter().map(|&y| (wall, y)).filter(|&p| inside(p));
            chart.draw_series(marks.map(|p| Circle::new(p, 4, colour(IMPACT).filled()))).map_err(draw_err(what))?;
            if let Some(t) = self.target.filter(|t| (y0..=y1).contains(t)) {
                let c = colour(TARGET);
                let font = ("sans-serif", 14).into_font().color(&c).pos(Pos::new(HPos::Right, VPos::Center));
                let mark = EmptyElement::at((wall, t))
                    + PathElement::new([(-16, 0), (16, 0)], c.stroke_width(4))
                    + Text::new("target", (-20, 0), font);
                chart.draw_series([mark]).map_err(draw_err(what))?;
            }
        }
        if let Some((p, r)) = self.ball.filter(|b| inside(b.0)) {
            let px = (r * px_per_unit).max(2.0);
            chart.draw_series([Circle::new(p, px, colour(BALL).filled())]).map_err(draw_err(what))?;
        }
        Ok(())
    }
}

type Chart2<'b> = Chart<'b, RangedCoordf64, RangedCoordf64>;

/// Width of a legend entry: a 28 px sample, a gap and the text (about 0.6 em a glyph).
fn entry_width(name: &str) -> u32 {
    (28.0 + 8.0 + 0.6 * FONT / 1.24 * name.chars().count() as f64 + 22.0).ceil() as u32
}

/// (x, row) of each legend entry, wrapping rows at `width`.
fn layout(entries: &[(&str, Swatch)], width: u32) -> Vec<(u32, usize)> {
    let (mut x, mut row) = (16, 0);
    entries
        .iter()
        .map(|e| {
            let w = entry_width(e.0);
            if x > 16 && x + w > width {
                (x, row) = (16, row + 1);
            }
            x += w;
            (x - w, row)
        })
        .collect()
}

/// The legend rows, then the caption row.
fn draw_strip(
    area: &Area,
    entries: &[(&str, Swatch)],
    caption: &str,
    width: u32,
    what: &str,
) -> Result<(), ReportError> {
    let font = ("sans-serif", FONT).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    let positions = layout(entries, width);
    for ((name, swatch), &(x, row)) in entries.iter().zip(&positions) {
        let (x, y) = (x as i32, (row as u32 * ROW_H + ROW_H / 2) as i32);
        match *swatch {
            Swatch::Line(c, w) => area.draw(&PathElement::new([(x, y), (x + 28, y)], c.stroke_width(w))),
            Swatch::Dashed => {
                let style = BLACK.mix(0.55).stroke_width(2);
                area.draw(&DashedPathElement::new([(x, y), (x + 28, y)], 8, 5, style))
            }
            Swatch::Square(c) => area.draw(&Rectangle::new([(x + 9, y - 5), (x + 19, y + 5)], c.filled())),
        }
        .map_err(draw_err(what))?;
        area.draw(&Text::new(name.to_string(), (x + 36, y), font.clone())).map_err(draw_err(what))?;
    }
    let rows = positions.last().map_or(0, |e| e.1 + 1) as u32;
    area.draw(&Text::new(caption.to_string(), (16, (rows * ROW_H + ROW_H / 2) as i32), font)).map_err(draw_err(what))
}

#[cfg(test)]
mod tests {
    use super::*;
    use tsl_report::frame::testing::{assert_svg_with, save_example, texts};

    /// Joint points of a planar serial arm with links of 0.25 and the given joint angles.
    fn arm(angles: &[f64]) -> Vec<[f64; 2]> {
        let (mut p, mut a) = ([0.0, 0.0], 0.0);
        let mut joints = vec![p];
        for q in angles {
            a += q;
            p = [p[0] + 0.25 * f64::cos(a), p[1] + 0.25 * f64::sin(a)];
            joints.push(p);
        }
        joints
    }

    fn hex(c: RGBColor) -> String {
        format!("\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2)
    }

    /// The `<tag` elements whose attributes contain `attr`.
    fn tags<'s>(svg: &'s str, tag: &str, attr: &str) -> Vec<&'s str> {
        svg.split(tag).skip(1).map(|t| t.split('>').next().unwrap()).filter(|t| t.contains(attr)).collect()
    }

    fn attr(tag: &str, name: &str) -> f64 {
        tag.split(&format!(" {name}=\"")).nth(1).unwrap().split('"').next().unwrap().parse().unwrap()
    }

    fn rally() -> TennisDrawing {
        // A ball served from the right, bouncing off the wall at x = 1.5 three times.
        let mut path: Vec<[f64; 2]> = (0..120)
            .map(|i| i as f64 * 0.025)
            .map(|t| [1.5 - (1.2 * t - 1.0).abs() * 0.5, 1.0 + (0.9 * t).sin() * 0.4])
            .collect();
        path[40] = [f64::NAN, 1.0];
        TennisDrawing {
            arm_poses: vec![arm(&[1.2, -0.4, -0.3, -0.2]), arm(&[0.9, -0.2, -0.3, 0.1]), arm(&[0.6, 0.1, -0.2, 0.3])],
            ball_path: path,
            ball_radius: 0.05,
            wall_x: 1.5,
            target: 1.0,
            impacts: vec![0.9, f64::NAN, 1.1, 1.0],
            floor: Some(0.1),
            window: None,
        }
    }

    #[test]
    fn a_game_marks_the_impacts_the_target_and_every_bat() {
        let svg = tennis_game("Rally", &rally()).unwrap();
        save_example("tennis_game.svg", &svg);
        assert_svg_with(
            &svg,
            &["Rally", "3 wall impacts, mean |impact - target| = 0.06667", "wall impact", "fail height"],
        );
        assert_eq!(texts(&svg).iter().filter(|t| t.trim() == "target").count(), 1);
        assert!(!svg.contains("NaN"));
        // One impact marker per finite impact, one ball.
        assert_eq!(tags(&svg, "<circle", &format!("fill={}", hex(colour(IMPACT)))).len(), 3);
        assert_eq!(tags(&svg, "<circle", &format!("fill={}", hex(colour(BALL)))).len(), 1);
        // One bat per pose, plus the legend sample.
        assert_eq!(tags(&svg, "<polyline", &format!("stroke={}", hex(colour(BAT)))).len(), 3 + 1);
    }

    #[test]
    fn a_given_window_is_drawn_with_equal_aspect() {
        // 2.5 x 2.0 world units on 550 x 440 px: 220 px a unit on both axes.
        let game = TennisDrawing { window: Some([-0.5, 2.0, -0.2, 1.8]), ..rally() };
        let svg = tennis_game("Window", &game).unwrap();
        let ball = tags(&svg, "<circle", &format!("fill={}", hex(colour(BALL))));
        assert_eq!(attr(ball[0], "r"), 11.0, "{ball:?}");
        let marks = tags(&svg, "<circle", &format!("fill={}", hex(colour(IMPACT))));
        let ys: Vec<f64> = marks.iter().map(|m| attr(m, "cy")).collect();
        assert!((ys[0] - ys[1] - 44.0).abs() <= 1.0, "impacts 0.9 and 1.1 at {ys:?}");
        // A window that leaves out the wall: no impact marker, no target.
        let left = TennisDrawing { window: Some([-0.5, 1.0, -0.2, 1.8]), ..rally() };
        let svg = tennis_game("Left", &left).unwrap();
        assert!(tags(&svg, "<circle", &format!("fill={}", hex(colour(IMPACT)))).is_empty());
        assert!(!texts(&svg).iter().any(|t| t.trim() == "target"));
        assert_svg_with(&svg, &["3 wall impacts"]);
    }

    #[test]
    fn bad_games_are_errors() {
        assert!(matches!(tennis_game("t", &TennisDrawing::default()), Err(ReportError::Empty(_))));
        let nan = TennisDrawing {
            arm_poses: vec![vec![[f64::NAN, 0.0]]],
            ball_path: vec![[0.0, f64::INFINITY]],
            ..TennisDrawing::default()
        };
        assert!(matches!(tennis_game("t", &nan), Err(ReportError::Empty(_))));
        let flat = TennisDrawing { window: Some([0.0, 1.0, 1.0, 1.0]), ..rally() };
        assert!(matches!(tennis_game("t", &flat), Err(ReportError::Invalid(_))));
        // A ball alone, with no wall and no target, is drawn.
        let ball =
            TennisDrawing { ball_path: vec![[0.5, 0.5]], wall_x: f64::NAN, target: f64::NAN, ..Default::default() };
        let svg = tennis_game("Ball", &ball).unwrap();
        assert_svg_with(&svg, &["Ball", "0 wall impacts"]);
        assert_eq!(tags(&svg, "<circle", &format!("fill={}", hex(colour(BALL)))).len(), 1);
    }
}
