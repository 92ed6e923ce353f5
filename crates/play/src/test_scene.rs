//! The play crate's tests' scene: a point that z moves, with a fixed border and a short trace.

use tsl_assist::{Colour, LiveInput, LiveScene, Picture, SessionHeader, Shape, Window, tagged_state};

/// A point at `p` that moves by `z dt` each step; two agents, the second twice as fast.
pub struct Toy {
    p: [f64; 2],
    /// The point's last positions (at most 5), a trace as the arm tasks draw theirs.
    trace: Vec<[f64; 2]>,
    agent: usize,
    steps: usize,
}

impl LiveScene for Toy {
    fn task(&self) -> &'static str {
        "toy"
    }
    fn latent_dim(&self) -> usize {
        2
    }
    fn dt(&self) -> f64 {
        0.01
    }
    fn agents(&self) -> Vec<String> {
        vec!["slow".into(), "fast".into()]
    }
    fn agent(&self) -> &str {
        ["slow", "fast"][self.agent]
    }
    fn steps(&self) -> usize {
        self.steps
    }
    fn apply_input(&mut self, input: &LiveInput) -> Result<(), String> {
        match input {
            LiveInput::Step { z } => {
                let gain = (self.agent + 1) as f64 * self.dt();
                self.p = [self.p[0] + gain * z[0], self.p[1] + gain * z[1]];
                self.steps += 1;
                if self.trace.len() == 5 {
                    self.trace.remove(0);
                }
                self.trace.push(self.p);
            }
            LiveInput::Reset => self.p = [0.0, 0.0],
            LiveInput::Switch { agent } => self.agent = usize::from(agent == "fast"),
        }
        Ok(())
    }
    fn state_text(&self) -> String {
        tagged_state("toy", &(self.p, self.agent))
    }
    fn window(&self) -> Window {
        Window::Centred { centre: [0.0, 0.0], height: 4.0 }
    }
    fn picture(&self, _x: [f64; 2], _y: [f64; 2]) -> Picture {
        let border = vec![[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, -1.0]];
        let shapes = vec![
            Shape::Points { points: vec![self.p], colour: Colour::Yellow },
            Shape::Line { points: border, colour: Colour::Gray },
            Shape::Line { points: self.trace.clone(), colour: Colour::Magenta },
        ];
        Picture { title: "toy".into(), shapes, keys: "arrows: z" }
    }
    fn numbers(&self, z: &[f64], _games_goal: Option<usize>) -> Vec<String> {
        vec![format!("z {z:?}")]
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

pub fn toy() -> Toy {
    Toy { p: [0.0, 0.0], trace: Vec::new(), agent: 0, steps: 0 }
}

pub fn header() -> SessionHeader {
    SessionHeader {
        tsl_play: tsl_assist::SESSION_FORMAT,
        task: "toy".into(),
        config_hash: "0".into(),
        seed: 0,
        agent: "slow".into(),
        ghost: false,
    }
}
