//! A session's film: what the scene looked like, a frame every few control steps, for
//! `report.html` to play back (`tsl_report::Report::replay`). A recorded or replayed session
//! writes one; the same inputs give the same film, byte for byte.
//!
//! A frame is the scene's 3-D [`Solid`](tsl_assist::Solid) where it has one, else its flat
//! [`Picture`](tsl_assist::Picture) in the window of a 16:10 canvas, with the title, the agent
//! and the panel's numbers; coordinates are rounded to 1e-4 (0.1 mm on the arms). At most
//! [`MAX_FRAMES`] are kept: past that, every other one goes and the stride doubles. Written, each
//! shape that is the same as in the frame before is `{"keep": 1}`, and a line that only lost
//! points at its start and gained some at its end (a trace) is `{"drop": D, "append": [...]}`,
//! so a film of minutes holds the arms and little more.

use serde_json::{Value, json};
use tsl_assist::LiveScene;

/// Frames kept at most: a 2-minute Tabletop session (20 Hz) at 10 frames per second, about
/// 1.6 MB of film.
pub const MAX_FRAMES: usize = 1200;
/// The canvas a flat picture is framed for: width over height.
pub const ASPECT: f64 = 1.6;

/// The frames of one session, as they are captured.
#[derive(Debug, Clone)]
pub struct Film {
    task: &'static str,
    dt: f64,
    /// Inputs applied so far; a frame is kept every `stride` of them.
    ticks: usize,
    stride: usize,
    /// Each kept frame as compact JSON text (tick, frame).
    frames: Vec<(usize, String)>,
}

impl Film {
    /// A film of `scene`, whose first frame is the scene before any input.
    pub fn new(scene: &dyn LiveScene) -> Self {
        let mut film = Self { task: scene.task(), dt: scene.dt(), ticks: 0, stride: 1, frames: Vec::new() };
        film.frames.push((0, frame(scene, &vec![0.0; scene.latent_dim()]).to_string()));
        film
    }

    /// Keeps the frame after an input when it falls on the stride; `z` is the code held.
    pub fn capture(&mut self, scene: &dyn LiveScene, z: &[f64]) {
        self.ticks += 1;
        if !self.ticks.is_multiple_of(self.stride) {
            return;
        }
        if self.frames.len() == MAX_FRAMES {
            self.stride *= 2;
            self.frames.retain(|(tick, _)| tick.is_multiple_of(self.stride));
            if !self.ticks.is_multiple_of(self.stride) {
                return;
            }
        }
        self.frames.push((self.ticks, frame(scene, z).to_string()));
    }

    /// The film as JSON text: the task, the time between frames (s) and the frames, each
    /// shape written against the frame before.
    pub fn to_json(&self) -> String {
        let frames: Vec<Value> =
            self.frames.iter().map(|(_, f)| serde_json::from_str(f).expect("written here")).collect();
        let mut written = Vec::with_capacity(frames.len());
        for (i, f) in frames.iter().enumerate() {
            let mut f = f.clone();
            if i > 0 {
                for key in ["shapes", "solid"] {
                    let (now, before) = (shapes_mut(&mut f, key), shapes_of(&frames[i - 1], key));
                    if let (Some(now), Some(before)) = (now, before) {
                        for (k, shape) in now.iter_mut().enumerate() {
                            if let Some(b) = before.get(k) {
                                *shape = against(shape, b);
                            }
                        }
                    }
                }
            }
            written.push(f);
        }
        json!({ "tsl_film": 1, "task": self.task, "frame_s": self.dt * self.stride as f64, "frames": written })
            .to_string()
    }
}

/// The scene now, with `z` held, as a film frame (rounded).
fn frame(scene: &dyn LiveScene, z: &[f64]) -> Value {
    let (x, y) = scene.window().bounds(ASPECT);
    let picture = scene.picture(x, y);
    let mut frame = json!({
        "step": scene.steps(),
        "agent": scene.agent(),
        "title": picture.title,
        "numbers": scene.numbers(z, None),
    });
    match scene.solid() {
        Some(solid) => frame["solid"] = json!(solid),
        None => {
            frame["x"] = json!(x);
            frame["y"] = json!(y);
            frame["shapes"] = json!(picture.shapes);
        }
    }
    round(&mut frame);
    frame
}

fn round(value: &mut Value) {
    match value {
        Value::Number(n) if n.is_f64() => {
            let v = n.as_f64().unwrap_or(0.0);
            *value = json!((v * 1e4).round() / 1e4);
        }
        Value::Array(items) => items.iter_mut().for_each(round),
        Value::Object(map) => map.values_mut().for_each(round),
        _ => {}
    }
}

/// A frame's shape list: its flat `shapes`, or its solid's.
fn shapes_of<'a>(frame: &'a Value, key: &str) -> Option<&'a Vec<Value>> {
    match key {
        "solid" => frame.get("solid")?.get("shapes")?.as_array(),
        _ => frame.get(key)?.as_array(),
    }
}

fn shapes_mut<'a>(frame: &'a mut Value, key: &str) -> Option<&'a mut Vec<Value>> {
    match key {
        "solid" => frame.get_mut("solid")?.get_mut("shapes")?.as_array_mut(),
        _ => frame.get_mut(key)?.as_array_mut(),
    }
}

/// `shape` as written after `before`: kept, a line's points shifted, or whole.
fn against(shape: &Value, before: &Value) -> Value {
    if shape == before {
        return json!({ "keep": 1 });
    }
    let same_kind = |key: &str| shape.get(key) == before.get(key);
    if !(same_kind("kind") && same_kind("colour")) {
        return shape.clone();
    }
    let (Some(now), Some(old)) = (shape["points"].as_array(), before["points"].as_array()) else {
        return shape.clone();
    };
    // The fewest points dropped from the old line's start for what is left to begin the new one.
    for drop in 0..=old.len() {
        let kept = &old[drop..];
        if kept.len() <= now.len() && now[..kept.len()] == *kept {
            return json!({ "drop": drop, "append": now[kept.len()..] });
        }
    }
    shape.clone()
}

/// Rebuilds a written shape list against the one before (what the report's player does).
#[cfg(test)]
fn rebuild(written: &[Value], before: &[Value]) -> Vec<Value> {
    written
        .iter()
        .enumerate()
        .map(|(k, w)| {
            if w.get("keep").is_some() {
                return before[k].clone();
            }
            match (w.get("drop"), w.get("append")) {
                (Some(drop), Some(append)) => {
                    let mut shape = before[k].clone();
                    let old = shape["points"].as_array().unwrap();
                    let mut points: Vec<Value> = old[drop.as_u64().unwrap() as usize..].to_vec();
                    points.extend(append.as_array().unwrap().iter().cloned());
                    shape["points"] = Value::Array(points);
                    shape
                }
                _ => w.clone(),
            }
        })
        .collect()
}

#[cfg(test)]
#[path = "film_tests.rs"]
mod tests;
