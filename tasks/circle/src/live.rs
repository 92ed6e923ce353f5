//! The Circle task live: a decoder D(z, q) moves an arm, q' = q + dt D(z, q), while a person
//! holds a 2-D z; the teacher can follow as a ghost from the same effector with the same z.

use serde::{Deserialize, Serialize};
use tsl_assist::{Colour, LiveInput, LiveScene, Picture, Shape, Window, agent_index, start_rng, tagged_state};
use tsl_envs::Arm;
use tsl_models::DenseMlp;

use crate::env::CircleTask;

/// Effector positions kept for the drawn trace.
pub const TRACE_LEN: usize = 400;

/// A Circle decoder and the arm it moves.
#[derive(Debug, Clone)]
pub struct CircleAgent {
    /// `teacher`, the student's robot name (`4r`) or `random-4r`.
    pub name: String,
    pub arm: Arm,
    pub decoder: DenseMlp,
}

impl CircleAgent {
    /// Refuses a decoder whose widths do not fit the arm (z first, then the joint angles).
    pub fn new(name: &str, arm: Arm, decoder: DenseMlp) -> Result<Self, String> {
        let n = arm.dof();
        if decoder.output_dim() != n || decoder.input_dim() <= n {
            return Err(format!(
                "agent `{name}`: the decoder takes {} inputs and gives {}; the {n}-joint arm needs z + {n} and {n}",
                decoder.input_dim(),
                decoder.output_dim()
            ));
        }
        Ok(Self { name: name.to_string(), arm, decoder })
    }

    fn latent_dim(&self) -> usize {
        self.decoder.input_dim() - self.arm.dof()
    }

    /// q' = q + dt D(z, q).
    fn step(&self, q: &mut [f64], z: &[f64], dt: f64) {
        let input: Vec<f32> = z.iter().chain(q.iter()).map(|&v| v as f32).collect();
        for (q, a) in q.iter_mut().zip(self.decoder.forward(&input)) {
            *q += dt * f64::from(a);
        }
    }
}

/// What a recording stores of the Circle scene after each input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CircleState {
    pub agent: String,
    pub q: Vec<f64>,
    /// The teacher ghost's joints, when it is shown.
    pub ghost_q: Option<Vec<f64>>,
}

#[derive(Debug, Clone)]
pub struct CircleLive {
    region: CircleTask,
    /// The teacher first; starts are drawn for its arm.
    agents: Vec<CircleAgent>,
    active: usize,
    ghost: bool,
    seed: u64,
    resets: u64,
    steps: usize,
    q: Vec<f64>,
    ghost_q: Vec<f64>,
    trace: Vec<[f64; 2]>,
    ghost_trace: Vec<[f64; 2]>,
}

impl CircleLive {
    /// A scene of `teacher` and `others` with `first` in control, the teacher's ghost beside it
    /// when `ghost`; starts are seeded with `seed`. Every decoder must take the same z.
    pub fn new(
        region: CircleTask,
        teacher: CircleAgent,
        others: Vec<CircleAgent>,
        first: &str,
        ghost: bool,
        seed: u64,
    ) -> Result<Self, String> {
        let mut agents = vec![teacher];
        agents.extend(others);
        let latent = agents[0].latent_dim();
        if let Some(a) = agents.iter().find(|a| a.latent_dim() != latent) {
            return Err(format!("agent `{}` takes a {}-D z, the teacher a {latent}-D one", a.name, a.latent_dim()));
        }
        let active = agent_index(&agents.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), first)?;
        let mut scene = Self {
            region,
            agents,
            active,
            ghost,
            seed,
            resets: 0,
            steps: 0,
            q: Vec::new(),
            ghost_q: Vec::new(),
            trace: Vec::new(),
            ghost_trace: Vec::new(),
        };
        scene.start()?;
        Ok(scene)
    }

    pub fn latent_dim(&self) -> usize {
        self.agents[0].latent_dim()
    }

    pub fn dt(&self) -> f64 {
        self.region.dt
    }

    pub fn region(&self) -> &CircleTask {
        &self.region
    }

    pub fn agents(&self) -> Vec<String> {
        self.agents.iter().map(|a| a.name.clone()).collect()
    }

    pub fn agent(&self) -> &str {
        &self.agents[self.active].name
    }

    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The base, every joint and the effector of the arm in control.
    pub fn joints(&self) -> Vec<[f64; 2]> {
        self.agents[self.active].arm.chain.joint_positions(&self.q)
    }

    /// The teacher ghost's arm and joints, when shown.
    pub fn ghost(&self) -> Option<(&Arm, &[f64])> {
        self.ghost.then(|| (&self.agents[0].arm, self.ghost_q.as_slice()))
    }

    /// Effector paths since the last start or switch, oldest first: the agent's and the ghost's.
    pub fn traces(&self) -> (&[[f64; 2]], &[[f64; 2]]) {
        (&self.trace, &self.ghost_trace)
    }

    /// The distance between the two effectors / the teacher's length L, when the ghost is shown.
    pub fn ghost_distance(&self) -> Option<f64> {
        let (arm, q) = self.ghost()?;
        let (a, b) = (self.agents[self.active].arm.chain.effector(&self.q), arm.chain.effector(q));
        Some((a[0] - b[0]).hypot(a[1] - b[1]) / arm.total_length())
    }

    pub fn apply(&mut self, input: &LiveInput) -> Result<(), String> {
        match input {
            LiveInput::Step { z } => {
                let dt = self.region.dt;
                self.agents[self.active].step(&mut self.q, z, dt);
                let effector = self.agents[self.active].arm.chain.effector(&self.q);
                push(&mut self.trace, effector);
                if self.ghost {
                    self.agents[0].step(&mut self.ghost_q, z, dt);
                    let effector = self.agents[0].arm.chain.effector(&self.ghost_q);
                    push(&mut self.ghost_trace, effector);
                }
                self.steps += 1;
                Ok(())
            }
            LiveInput::Reset => {
                self.resets += 1;
                self.start()
            }
            LiveInput::Switch { agent } => {
                let names: Vec<&str> = self.agents.iter().map(|a| a.name.as_str()).collect();
                let at = agent_index(&names, agent)?;
                let point = self.agents[self.active].arm.chain.effector(&self.q);
                self.active = at;
                self.attach(point)
            }
        }
    }

    pub fn state(&self) -> CircleState {
        CircleState {
            agent: self.agent().to_string(),
            q: self.q.clone(),
            ghost_q: self.ghost.then(|| self.ghost_q.clone()),
        }
    }

    /// A start of the teacher in the task region (its own start distribution), the agent in
    /// control reaching the same effector point.
    fn start(&mut self) -> Result<(), String> {
        let mut rng = start_rng(self.seed, self.resets);
        let q = self.region.sample_start(&self.agents[0].arm, &mut rng).map_err(|e| e.to_string())?;
        let point = self.agents[0].arm.chain.effector(&q);
        self.attach(point)
    }

    /// The agent in control and the ghost reach `point` by IK with their posture terms; the traces
    /// start there.
    fn attach(&mut self, point: [f64; 2]) -> Result<(), String> {
        self.q = self.agents[self.active].arm.reach(point).map_err(|e| e.to_string())?;
        self.ghost_q = self.agents[0].arm.reach(point).map_err(|e| e.to_string())?;
        self.trace = vec![point];
        self.ghost_trace = vec![point];
        Ok(())
    }
}

fn push(trace: &mut Vec<[f64; 2]>, point: [f64; 2]) {
    if trace.len() == TRACE_LEN {
        trace.remove(0);
    }
    trace.push(point);
}

impl LiveScene for CircleLive {
    fn task(&self) -> &'static str {
        "circle"
    }
    fn latent_dim(&self) -> usize {
        CircleLive::latent_dim(self)
    }
    fn dt(&self) -> f64 {
        CircleLive::dt(self)
    }
    fn agents(&self) -> Vec<String> {
        CircleLive::agents(self)
    }
    fn agent(&self) -> &str {
        CircleLive::agent(self)
    }
    fn steps(&self) -> usize {
        CircleLive::steps(self)
    }
    fn apply_input(&mut self, input: &LiveInput) -> Result<(), String> {
        self.apply(input)
    }
    fn state_text(&self) -> String {
        tagged_state("circle", &self.state())
    }

    fn window(&self) -> Window {
        Window::Centred { centre: [0.45, 0.4], height: 1.25 }
    }

    /// The task region's outline, the teacher ghost and its trace (grey), the agent and its trace.
    fn picture(&self, _x: [f64; 2], _y: [f64; 2]) -> Picture {
        let r = self.region();
        let arc = |radius: f64| -> Vec<[f64; 2]> {
            (0..=48)
                .map(|i| {
                    let a = r.angle_min + (r.angle_max - r.angle_min) * f64::from(i) / 48.0;
                    [radius * a.cos(), radius * a.sin()]
                })
                .collect()
        };
        let mut shapes = Vec::new();
        for radius in [r.inner_radius, r.outer_radius] {
            shapes.push(Shape::Line { points: arc(radius), colour: Colour::Yellow });
        }
        for a in [r.angle_min, r.angle_max] {
            let (c, s) = (a.cos(), a.sin());
            let points = vec![[r.inner_radius * c, r.inner_radius * s], [r.outer_radius * c, r.outer_radius * s]];
            shapes.push(Shape::Line { points, colour: Colour::Yellow });
        }
        shapes.push(Shape::Layer);
        let (trace, ghost_trace) = self.traces();
        if let Some((arm, q)) = self.ghost() {
            shapes.push(Shape::Line { points: ghost_trace.to_vec(), colour: Colour::DarkGray });
            Picture::arm(&mut shapes, &arm.chain.joint_positions(q), Colour::DarkGray, Colour::Gray);
            shapes.push(Shape::Layer);
        }
        shapes.push(Shape::Line { points: trace.to_vec(), colour: Colour::Magenta });
        Picture::arm(&mut shapes, &self.joints(), Colour::Cyan, Colour::White);
        let title = match self.ghost_distance() {
            Some(_) => format!(" Circle: {} (grey: the teacher on the same z) ", CircleLive::agent(self)),
            None => format!(" Circle: {} ", CircleLive::agent(self)),
        };
        Picture { title, shapes, keys: "arrows/WASD z" }
    }

    fn numbers(&self, z: &[f64], _games_goal: Option<usize>) -> Vec<String> {
        let codes: Vec<String> = z.iter().map(|v| format!("{v:+.2}")).collect();
        let steps = CircleLive::steps(self);
        let mut lines = vec![
            format!("step {steps}  {:.1} s", steps as f64 * CircleLive::dt(self)),
            format!("z {}", codes.join(" ")),
        ];
        if let Some(d) = self.ghost_distance() {
            lines.push(format!("to teacher {:.2} % L", 100.0 * d));
        }
        lines
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
