//! One frame of `tsl play`: the scene (Circle or Tennis) on a Braille canvas, the z panel, the
//! numbers, and a help line. Everything fits 80x24.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::Line as TextLine;
use ratatui::widgets::canvas::{Canvas, Circle, Context, Line, Points};
use ratatui::widgets::{Block, Paragraph};
use tsl_assist::{CircleLive, LiveScene, TennisLive};

/// The smallest terminal on which the whole scene is drawn.
pub const MIN_SIZE: (u16, u16) = (80, 24);

/// What the loop tells the frame besides the scene.
pub struct View<'a> {
    pub z: &'a [f64],
    pub paused: bool,
    /// Frames per second over the last second.
    pub fps: f64,
    /// `keyboard`, `script` or `replay`.
    pub driver: &'a str,
    /// Tennis: the games asked for (`--games`).
    pub games_goal: Option<usize>,
}

pub fn frame(f: &mut Frame, scene: &LiveScene, view: &View) {
    let area = f.area();
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        let text = format!(
            "The terminal is {}x{}; `tsl play` needs at least {}x{}. Enlarge it, or press q to quit.",
            area.width, area.height, MIN_SIZE.0, MIN_SIZE.1
        );
        f.render_widget(Paragraph::new(text).wrap(ratatui::widgets::Wrap { trim: true }), area);
        return;
    }
    let [main, help] = Layout::vertical([Constraint::Min(0), Constraint::Length(1)]).areas(area);
    let [stage, panel] = Layout::horizontal([Constraint::Min(0), Constraint::Length(26)]).areas(main);
    let [z_area, numbers] = Layout::vertical([Constraint::Length(11), Constraint::Min(0)]).areas(panel);
    match scene {
        LiveScene::Circle(s) => circle(f, stage, s),
        LiveScene::Tennis(s) => tennis(f, stage, s),
    }
    z_panel(f, z_area, view.z);
    let lines = match scene {
        LiveScene::Circle(s) => circle_numbers(s, view),
        LiveScene::Tennis(s) => tennis_numbers(s, view),
    };
    let block = Block::bordered().title(format!(" {} ", scene.agent()));
    f.render_widget(Paragraph::new(lines).block(block), numbers);
    let keys = match scene {
        LiveScene::Circle(_) => "arrows/WASD z",
        LiveScene::Tennis(_) => "up/down (w/s) z",
    };
    let help_text = if view.driver == "keyboard" {
        format!(" {keys} | 0 centre | space pause | r reset | tab agent | q quit")
    } else {
        format!(" {} drives z | space pause | q quit", view.driver)
    };
    f.render_widget(Paragraph::new(help_text).style(Style::new().fg(Color::Black).bg(Color::Gray)), help);
}

/// World bounds around `center` that keep circles round: a terminal cell is twice as tall as wide.
fn bounds(area: Rect, center: [f64; 2], height: f64) -> ([f64; 2], [f64; 2]) {
    let inner = (f64::from(area.width.saturating_sub(2)).max(1.0), f64::from(area.height.saturating_sub(2)).max(1.0));
    let width = height * inner.0 / (2.0 * inner.1);
    ([center[0] - width / 2.0, center[0] + width / 2.0], [center[1] - height / 2.0, center[1] + height / 2.0])
}

fn polyline(ctx: &mut Context, points: &[[f64; 2]], color: Color) {
    for w in points.windows(2) {
        ctx.draw(&Line { x1: w[0][0], y1: w[0][1], x2: w[1][0], y2: w[1][1], color });
    }
}

fn arm(ctx: &mut Context, joints: &[[f64; 2]], link: Color, joint: Color) {
    polyline(ctx, joints, link);
    let coords: Vec<(f64, f64)> = joints.iter().map(|p| (p[0], p[1])).collect();
    ctx.draw(&Points { coords: &coords, color: joint });
}

fn circle(f: &mut Frame, area: Rect, s: &CircleLive) {
    let r = s.region();
    let (x, y) = bounds(area, [0.45, 0.4], 1.25);
    let arc = |radius: f64| -> Vec<[f64; 2]> {
        (0..=48)
            .map(|i| {
                let a = r.angle_min + (r.angle_max - r.angle_min) * f64::from(i) / 48.0;
                [radius * a.cos(), radius * a.sin()]
            })
            .collect()
    };
    let joints = s.joints();
    let ghost = s.ghost().map(|(a, q)| a.chain.joint_positions(q));
    let (trace, ghost_trace) = s.traces();
    let title = match s.ghost_distance() {
        Some(_) => format!(" Circle: {} (grey: the teacher on the same z) ", s.agent()),
        None => format!(" Circle: {} ", s.agent()),
    };
    let canvas =
        Canvas::default().block(Block::bordered().title(title)).marker(Marker::Braille).x_bounds(x).y_bounds(y).paint(
            move |ctx| {
                for radius in [r.inner_radius, r.outer_radius] {
                    polyline(ctx, &arc(radius), Color::Yellow);
                }
                for a in [r.angle_min, r.angle_max] {
                    let (c, sn) = (a.cos(), a.sin());
                    let line = [[r.inner_radius * c, r.inner_radius * sn], [r.outer_radius * c, r.outer_radius * sn]];
                    polyline(ctx, &line, Color::Yellow);
                }
                ctx.layer();
                if let Some(g) = &ghost {
                    polyline(ctx, ghost_trace, Color::DarkGray);
                    arm(ctx, g, Color::DarkGray, Color::Gray);
                    ctx.layer();
                }
                polyline(ctx, trace, Color::Magenta);
                arm(ctx, &joints, Color::Cyan, Color::White);
            },
        );
    f.render_widget(canvas, area);
}

fn tennis(f: &mut Frame, area: Rect, s: &TennisLive) {
    let c = s.config().clone();
    let state = s.state().game;
    let joints = s.joints();
    let last_impact = s.impacts().last().copied();
    // The wall just inside the right edge: the arm and the ball's whole flight on the left.
    let (x, y) = bounds(area, [0.0, 0.75], 2.6);
    let shift = c.wall_x + 0.15 - x[1];
    let x = [x[0] + shift, x[1] + shift];
    let title = format!(" Tennis: {} ", s.agent());
    let canvas = Canvas::default()
        .block(Block::bordered().title(title))
        .marker(Marker::Braille)
        .x_bounds(x)
        .y_bounds(y)
        .paint(move |ctx| {
            polyline(ctx, &[[c.wall_x, c.fail_height], [c.wall_x, y[1]]], Color::Yellow);
            polyline(ctx, &[[x[0], c.fail_height], [c.wall_x, c.fail_height]], Color::DarkGray);
            polyline(ctx, &[[c.wall_x - 0.12, state.target], [c.wall_x, state.target]], Color::Red);
            ctx.print(c.wall_x - 0.55, state.target, TextLine::styled("target", Style::new().fg(Color::Red)));
            if let Some(h) = last_impact {
                ctx.draw(&Points { coords: &[(c.wall_x, h)], color: Color::Green });
            }
            ctx.layer();
            let n = joints.len();
            arm(ctx, &joints[..n - 1], Color::Cyan, Color::White);
            polyline(ctx, &joints[n - 2..], Color::LightRed);
            ctx.draw(&Circle { x: state.ball[0], y: state.ball[1], radius: c.ball_radius, color: Color::LightGreen });
        });
    f.render_widget(canvas, area);
}

/// The z plane (Circle, 2-D) or the z slider (Tennis, 1-D), with the code as a marker.
fn z_panel(f: &mut Frame, area: Rect, z: &[f64]) {
    let title = match z {
        [a, b] => format!(" z ({a:+.1}, {b:+.1}) "),
        _ => format!(" z {:+.1} ", z[0]),
    };
    let (x, y) = bounds(area, [0.0, 0.0], 6.4);
    let point = match z {
        [a, b] => (*a, *b),
        _ => (0.0, z[0]),
    };
    let two_d = z.len() == 2;
    let canvas =
        Canvas::default().block(Block::bordered().title(title)).marker(Marker::Braille).x_bounds(x).y_bounds(y).paint(
            move |ctx| {
                if two_d {
                    polyline(ctx, &[[-3.0, 0.0], [3.0, 0.0]], Color::DarkGray);
                }
                polyline(ctx, &[[0.0, -3.0], [0.0, 3.0]], Color::DarkGray);
                ctx.layer();
                ctx.draw(&Circle { x: point.0, y: point.1, radius: 0.25, color: Color::LightYellow });
            },
        );
    f.render_widget(canvas, area);
}

fn status<'a>(view: &View) -> Vec<TextLine<'a>> {
    let mut lines = vec![TextLine::from(format!("{:.0} frames/s  {}", view.fps, view.driver))];
    if view.paused {
        lines.push(TextLine::styled("PAUSED", Style::new().fg(Color::LightRed)));
    }
    lines
}

fn circle_numbers<'a>(s: &CircleLive, view: &View) -> Vec<TextLine<'a>> {
    let mut lines = vec![
        TextLine::from(format!("step {}  {:.1} s", s.steps(), s.steps() as f64 * s.dt())),
        TextLine::from(format!("z {}", codes(view.z))),
    ];
    if let Some(d) = s.ghost_distance() {
        lines.push(TextLine::from(format!("to teacher {:.2} % L", 100.0 * d)));
    }
    lines.extend(status(view));
    lines
}

fn tennis_numbers<'a>(s: &TennisLive, view: &View) -> Vec<TextLine<'a>> {
    let state = s.state().game;
    let played = s.finished();
    let clock = state.steps as f64 * s.dt();
    let limit = s.config().max_steps as f64 * s.dt();
    let mut lines = vec![
        TextLine::from(format!("clock {clock:.1} / {limit:.0} s")),
        TextLine::from(format!("contacts {}", state.bounces)),
        TextLine::from(match s.impacts().last() {
            Some(h) => format!("last impact {h:.2} m"),
            None => "last impact -".to_string(),
        }),
        TextLine::from(format!("target {:.2} m", state.target)),
    ];
    let mean = if played.is_empty() {
        "-".to_string()
    } else {
        format!("{:.1}", played.iter().map(|g| g.bounces as f64).sum::<f64>() / played.len() as f64)
    };
    lines.push(TextLine::from(match view.games_goal {
        Some(goal) => format!("games {}/{goal} mean {mean}", played.len()),
        None => format!("games {} mean {mean}", played.len()),
    }));
    lines.extend(status(view));
    lines
}

fn codes(z: &[f64]) -> String {
    z.iter().map(|v| format!("{v:+.2}")).collect::<Vec<_>>().join(" ")
}
