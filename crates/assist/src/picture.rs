//! What a live scene looks like, in world coordinates: lines, points, discs and labels in layers,
//! and the window they are seen through. The terminal of `tsl play` draws it; the scene never
//! meets a terminal. The web page of `tsl play --web` draws the same picture from its JSON.

use serde::Serialize;

/// The colours a picture uses (the terminal's named ones).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Colour {
    Yellow,
    Red,
    Green,
    Magenta,
    Cyan,
    White,
    Gray,
    DarkGray,
    LightRed,
    LightGreen,
    LightYellow,
}

/// One thing drawn.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Shape {
    /// A polyline through the points.
    Line { points: Vec<[f64; 2]>, colour: Colour },
    /// Single points.
    Points { points: Vec<[f64; 2]>, colour: Colour },
    /// A round outline.
    Disc { centre: [f64; 2], radius: f64, colour: Colour },
    /// Text whose left end is at `at`.
    Label { at: [f64; 2], text: String, colour: Colour },
    /// What follows is drawn over what came before.
    Layer,
}

/// Which part of the world the window shows: its height (world units) and either its centre or,
/// for scenes with a wall at one side, its right edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Window {
    Centred { centre: [f64; 2], height: f64 },
    RightEdge { right: f64, centre_y: f64, height: f64 },
}

impl Window {
    /// The world bounds (x, y) of the window on a canvas `aspect` times as wide as high.
    pub fn bounds(self, aspect: f64) -> ([f64; 2], [f64; 2]) {
        let (centre, height) = match self {
            Window::Centred { centre, height } => (centre, height),
            Window::RightEdge { right, centre_y, height } => ([right - height * aspect / 2.0, centre_y], height),
        };
        let width = height * aspect;
        ([centre[0] - width / 2.0, centre[0] + width / 2.0], [centre[1] - height / 2.0, centre[1] + height / 2.0])
    }
}

/// A scene's frame: title, shapes, and the keys that move z (for the help line).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Picture {
    pub title: String,
    pub shapes: Vec<Shape>,
    pub keys: &'static str,
}

impl Picture {
    /// An arm: its links as a polyline through `joints`, the joints as points.
    pub fn arm(shapes: &mut Vec<Shape>, joints: &[[f64; 2]], link: Colour, joint: Colour) {
        shapes.push(Shape::Line { points: joints.to_vec(), colour: link });
        shapes.push(Shape::Points { points: joints.to_vec(), colour: joint });
    }
}

/// One thing drawn in 3-D (world, m).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SolidShape {
    /// A polyline through the points.
    Line { points: Vec<[f64; 3]>, colour: Colour },
    /// Single points.
    Points { points: Vec<[f64; 3]>, colour: Colour },
}

/// A scene in 3-D for a viewer whose camera turns about `centre` and sees a ball of `radius`
/// (m) around it, z up. The web page of `tsl play --web` draws it; the terminal, which cannot,
/// draws the scene's [`Picture`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solid {
    pub shapes: Vec<SolidShape>,
    pub centre: [f64; 3],
    pub radius: f64,
}

impl Solid {
    /// An arm: its links as a polyline through `joints`, the joints as points.
    pub fn arm(&mut self, joints: &[[f64; 3]], link: Colour, joint: Colour) {
        self.shapes.push(SolidShape::Line { points: joints.to_vec(), colour: link });
        self.shapes.push(SolidShape::Points { points: joints.to_vec(), colour: joint });
    }
}
