//! The Tennis game live: a person holds the 1-D z of a decoder that plays, at the game's own 50 Hz;
//! each game that ends (the ball dropped, or the 30 s limit) is kept with its wall contacts.

use serde::{Deserialize, Serialize};
use tsl_assist::{Colour, LiveInput, LiveScene, Picture, Shape, Window, agent_index, start_rng, tagged_state};
use tsl_envs::{StepOutput, VecEnv};

use crate::assistive::agent::DecoderAgent;
use crate::env::{TennisConfig, TennisEnv, TennisState};

/// A decoder and the one-game simulation of its arm.
pub struct TennisSeat {
    /// The agent's name in the Tennis records, e.g. `teacher aim`, `student aim/3r`.
    pub name: String,
    pub agent: DecoderAgent,
    pub env: TennisEnv,
}

impl std::fmt::Debug for TennisSeat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TennisSeat").field("name", &self.name).field("links", &self.env.links()).finish()
    }
}

impl TennisSeat {
    /// Refuses an env of another arm or with more than one game.
    pub fn new(name: &str, agent: DecoderAgent, mut env: TennisEnv) -> Result<Self, String> {
        if env.num_envs() != 1 || env.dof() != agent.dof() {
            return Err(format!(
                "agent `{name}`: a {}R decoder needs one game of a {}R arm (got {} of a {}R)",
                agent.dof(),
                agent.dof(),
                env.num_envs(),
                env.dof()
            ));
        }
        env.set_training_reward(false);
        Ok(Self { name: name.to_string(), agent, env })
    }
}

/// A game that ended while someone played.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LiveGame {
    pub agent: String,
    /// Wall contacts.
    pub bounces: usize,
    /// Heights of the wall contacts (m), in order.
    pub impacts: Vec<f64>,
    /// Control steps (20 ms each).
    pub steps: usize,
    /// The game reached the time limit with the ball still in play.
    pub truncated: bool,
    pub target: f64,
}

/// What a recording stores of the Tennis scene after each input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TennisLiveState {
    pub agent: String,
    /// The game in play (its steps and wall contacts count from its serve).
    #[serde(flatten)]
    pub game: TennisState,
}

#[derive(Debug)]
pub struct TennisLive {
    seats: Vec<TennisSeat>,
    active: usize,
    seed: u64,
    resets: u64,
    steps: usize,
    obs: Vec<f32>,
    out: StepOutput,
    /// Steps and wall contacts of the game in play.
    game_steps: usize,
    impacts: Vec<f64>,
    finished: Vec<LiveGame>,
    abandoned: usize,
}

impl TennisLive {
    /// A scene of `seats` with `first` in control; serves are seeded with `seed`.
    pub fn new(seats: Vec<TennisSeat>, first: &str, seed: u64) -> Result<Self, String> {
        let names: Vec<&str> = seats.iter().map(|s| s.name.as_str()).collect();
        let active = agent_index(&names, first)?;
        if seats.iter().any(|s| s.agent.latent_dim() != 1) {
            return Err("every Tennis agent takes a 1-D z".into());
        }
        let od = seats[active].env.obs_dim();
        let mut scene = Self {
            seats,
            active,
            seed,
            resets: 0,
            steps: 0,
            obs: vec![0.0; od],
            out: StepOutput::new(1, od),
            game_steps: 0,
            impacts: Vec::new(),
            finished: Vec::new(),
            abandoned: 0,
        };
        scene.serve();
        Ok(scene)
    }

    pub fn latent_dim(&self) -> usize {
        1
    }

    pub fn dt(&self) -> f64 {
        self.config().dt
    }

    pub fn agents(&self) -> Vec<String> {
        self.seats.iter().map(|s| s.name.clone()).collect()
    }

    pub fn agent(&self) -> &str {
        &self.seats[self.active].name
    }

    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The game's constants (wall, court, ball) of the arm in control.
    pub fn config(&self) -> &TennisConfig {
        self.seats[self.active].env.config()
    }

    /// The arm's link lengths, base first (the last link is the bat).
    pub fn links(&self) -> &[f64] {
        self.seats[self.active].env.links()
    }

    /// The base, every joint and the bat's tip, in the world frame.
    pub fn joints(&self) -> Vec<[f64; 2]> {
        let chain = tsl_kinematics::PlanarChain::new(self.links().to_vec()).expect("a playing arm is a valid chain");
        chain.joint_positions(&self.seats[self.active].env.state(0).q)
    }

    /// The wall contacts of the game in play, in order.
    pub fn impacts(&self) -> &[f64] {
        &self.impacts
    }

    /// Every game that ended, in order.
    pub fn finished(&self) -> &[LiveGame] {
        &self.finished
    }

    /// Games cut short by a reset or a switch of agent (never counted as played).
    pub fn abandoned(&self) -> usize {
        self.abandoned
    }

    pub fn apply(&mut self, input: &LiveInput) -> Result<(), String> {
        match input {
            LiveInput::Step { z } => {
                self.step(z[0]);
                Ok(())
            }
            LiveInput::Reset => {
                self.abandon();
                self.serve();
                Ok(())
            }
            LiveInput::Switch { agent } => {
                let names: Vec<&str> = self.seats.iter().map(|s| s.name.as_str()).collect();
                let at = agent_index(&names, agent)?;
                self.abandon();
                self.active = at;
                let od = self.seats[at].env.obs_dim();
                (self.obs, self.out) = (vec![0.0; od], StepOutput::new(1, od));
                self.serve();
                Ok(())
            }
        }
    }

    pub fn state(&self) -> TennisLiveState {
        TennisLiveState { agent: self.agent().to_string(), game: self.seats[self.active].env.state(0) }
    }

    fn step(&mut self, z: f64) {
        let seat = &mut self.seats[self.active];
        let action = seat.agent.act(&[z as f32], &self.obs);
        // The env serves the next game inside the step that ends one: read the target first.
        let target = seat.env.state(0).target;
        seat.env.step(&action, &mut self.out);
        self.game_steps += 1;
        if let Some(y) = seat.env.info()[0].wall_contact {
            self.impacts.push(y);
        }
        if self.out.terminated[0] || self.out.truncated[0] {
            self.finished.push(LiveGame {
                agent: seat.name.clone(),
                bounces: self.impacts.len(),
                impacts: std::mem::take(&mut self.impacts),
                steps: self.game_steps,
                truncated: self.out.truncated[0] && !self.out.terminated[0],
                target,
            });
            self.game_steps = 0;
        }
        self.obs.copy_from_slice(&self.out.obs);
        self.steps += 1;
    }

    /// A new serve of the agent in control, from the session's seeded stream.
    fn serve(&mut self) {
        let seed = start_rng(self.seed, self.resets).next_u64();
        self.resets += 1;
        self.seats[self.active].env.reset(seed, &mut self.obs);
        self.impacts.clear();
        self.game_steps = 0;
    }

    /// The game in play is dropped unless nothing happened in it yet.
    fn abandon(&mut self) {
        if self.game_steps > 0 {
            self.abandoned += 1;
        }
    }
}

impl LiveScene for TennisLive {
    fn task(&self) -> &'static str {
        "tennis"
    }
    fn latent_dim(&self) -> usize {
        TennisLive::latent_dim(self)
    }
    fn dt(&self) -> f64 {
        TennisLive::dt(self)
    }
    fn agents(&self) -> Vec<String> {
        TennisLive::agents(self)
    }
    fn agent(&self) -> &str {
        TennisLive::agent(self)
    }
    fn steps(&self) -> usize {
        TennisLive::steps(self)
    }
    fn apply_input(&mut self, input: &LiveInput) -> Result<(), String> {
        self.apply(input)
    }
    fn state_text(&self) -> String {
        tagged_state("tennis", &self.state())
    }

    /// The wall just inside the right edge: the arm and the ball's whole flight on the left.
    fn window(&self) -> Window {
        Window::RightEdge { right: self.config().wall_x + 0.15, centre_y: 0.75, height: 2.6 }
    }

    fn picture(&self, x: [f64; 2], y: [f64; 2]) -> Picture {
        let c = self.config();
        let state = self.state().game;
        let joints = self.joints();
        let mut shapes = vec![
            Shape::Line { points: vec![[c.wall_x, c.fail_height], [c.wall_x, y[1]]], colour: Colour::Yellow },
            Shape::Line { points: vec![[x[0], c.fail_height], [c.wall_x, c.fail_height]], colour: Colour::DarkGray },
            Shape::Line {
                points: vec![[c.wall_x - 0.12, state.target], [c.wall_x, state.target]],
                colour: Colour::Red,
            },
            Shape::Label { at: [c.wall_x - 0.55, state.target], text: "target".into(), colour: Colour::Red },
        ];
        if let Some(&h) = self.impacts().last() {
            shapes.push(Shape::Points { points: vec![[c.wall_x, h]], colour: Colour::Green });
        }
        shapes.push(Shape::Layer);
        let n = joints.len();
        Picture::arm(&mut shapes, &joints[..n - 1], Colour::Cyan, Colour::White);
        shapes.push(Shape::Line { points: joints[n - 2..].to_vec(), colour: Colour::LightRed });
        shapes.push(Shape::Disc { centre: state.ball, radius: c.ball_radius, colour: Colour::LightGreen });
        Picture { title: format!(" Tennis: {} ", TennisLive::agent(self)), shapes, keys: "up/down (w/s) z" }
    }

    fn numbers(&self, _z: &[f64], games_goal: Option<usize>) -> Vec<String> {
        let state = self.state().game;
        let played = self.finished();
        let clock = state.steps as f64 * TennisLive::dt(self);
        let limit = self.config().max_steps as f64 * TennisLive::dt(self);
        let mean = if played.is_empty() {
            "-".to_string()
        } else {
            format!("{:.1}", played.iter().map(|g| g.bounces as f64).sum::<f64>() / played.len() as f64)
        };
        vec![
            format!("clock {clock:.1} / {limit:.0} s"),
            format!("contacts {}", state.bounces),
            match self.impacts().last() {
                Some(h) => format!("last impact {h:.2} m"),
                None => "last impact -".to_string(),
            },
            format!("target {:.2} m", state.target),
            match games_goal {
                Some(goal) => format!("games {}/{goal} mean {mean}", played.len()),
                None => format!("games {} mean {mean}", played.len()),
            },
        ]
    }

    fn games_ended(&self) -> Option<usize> {
        Some(self.finished().len())
    }

    fn closing_line(&self) -> Option<String> {
        let contacts: Vec<String> = self.finished().iter().map(|g| g.bounces.to_string()).collect();
        Some(format!(
            "games: {} ended (wall contacts {}), {} abandoned",
            contacts.len(),
            contacts.join(" "),
            self.abandoned()
        ))
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
