//! One frame of `tsl play`: the scene's [`Picture`] on a Braille canvas, the z panel, the numbers,
//! and a help line. Everything fits 80x24.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::Line as TextLine;
use ratatui::widgets::canvas::{self, Canvas, Context, Line, Points};
use ratatui::widgets::{Block, Paragraph};
use tsl_assist::{Colour, LiveScene, Picture, Shape, Window};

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
    /// The games asked for (`--games`).
    pub games_goal: Option<usize>,
}

pub fn frame(f: &mut Frame, scene: &dyn LiveScene, view: &View) {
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
    let (x, y) = window(stage, scene.window());
    let picture = scene.picture(x, y);
    draw_picture(f, stage, &picture, x, y);
    z_panel(f, z_area, view.z);
    let mut lines: Vec<TextLine> = scene.numbers(view.z, view.games_goal).into_iter().map(TextLine::from).collect();
    lines.extend(status(view));
    let block = Block::bordered().title(format!(" {} ", scene.agent()));
    f.render_widget(Paragraph::new(lines).block(block), numbers);
    let help_text = if view.driver == "keyboard" {
        format!(" {} | 0 centre | space pause | r reset | tab agent | q quit", picture.keys)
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

fn color(c: Colour) -> Color {
    match c {
        Colour::Yellow => Color::Yellow,
        Colour::Red => Color::Red,
        Colour::Green => Color::Green,
        Colour::Magenta => Color::Magenta,
        Colour::Cyan => Color::Cyan,
        Colour::White => Color::White,
        Colour::Gray => Color::Gray,
        Colour::DarkGray => Color::DarkGray,
        Colour::LightRed => Color::LightRed,
        Colour::LightGreen => Color::LightGreen,
        Colour::LightYellow => Color::LightYellow,
    }
}

/// The world bounds of `window` in `area`.
fn window(area: Rect, window: Window) -> ([f64; 2], [f64; 2]) {
    match window {
        Window::Centred { centre, height } => bounds(area, centre, height),
        Window::RightEdge { right, centre_y, height } => {
            let (x, y) = bounds(area, [0.0, centre_y], height);
            let shift = right - x[1];
            ([x[0] + shift, x[1] + shift], y)
        }
    }
}

fn draw_picture(f: &mut Frame, area: Rect, picture: &Picture, x: [f64; 2], y: [f64; 2]) {
    let canvas = Canvas::default()
        .block(Block::bordered().title(picture.title.clone()))
        .marker(Marker::Braille)
        .x_bounds(x)
        .y_bounds(y)
        .paint(|ctx| {
            for shape in &picture.shapes {
                match shape {
                    Shape::Line { points, colour } => polyline(ctx, points, color(*colour)),
                    Shape::Points { points, colour } => {
                        let coords: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1])).collect();
                        ctx.draw(&Points { coords: &coords, color: color(*colour) });
                    }
                    Shape::Disc { centre, radius, colour } => {
                        ctx.draw(&canvas::Circle { x: centre[0], y: centre[1], radius: *radius, color: color(*colour) })
                    }
                    Shape::Label { at, text, colour } => {
                        ctx.print(at[0], at[1], TextLine::styled(text.clone(), Style::new().fg(color(*colour))))
                    }
                    Shape::Layer => ctx.layer(),
                }
            }
        });
    f.render_widget(canvas, area);
}

/// The z plane (a 2-D z) or the z slider (a 1-D z), with the code as a marker.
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
                ctx.draw(&canvas::Circle { x: point.0, y: point.1, radius: 0.25, color: Color::LightYellow });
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
