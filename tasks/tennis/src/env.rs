//! The Tennis task (paper, Sect. 5.1 and 6.2): an nR planar arm whose last link is a bat keeps a
//! ball bouncing against a vertical wall, aiming each impact at a target height P_wall.
//!
//! The arm stands in the vertical plane with its base at the origin; the wall is the line
//! `x = wall_x`. Actions are joint speeds (the arm is kinematic: it moves as commanded whatever
//! the ball does); the ball flies under gravity and bounces off the wall and off the bat with
//! restitution, the bat's own point velocity included. See [`TennisConfig`] for every constant.
//!
//! Observation of an nR arm, n + 5 values: joint angles (n, not wrapped), ball position relative
//! to the base (2), ball velocity (2), target height (1).
//!
//! Speed: about 1.7 M game steps/s on one core for 4R (64 games, random actions, release,
//! ~115 ns per physics sub-step; see the ignored test `steps_per_second`).

mod config;
mod physics;
mod shots;
mod strike_reach;
#[cfg(test)]
mod tests;
mod whole_games;

pub use config::{TennisConfig, TennisReward, default_posture};
pub use physics::BatStrike;
pub use shots::{Balanced, Shot, balance_shots, height_bin, split_shots};
pub use strike_reach::{StrikePosture, StrikeReach, strike_postures, strike_reach};
pub use whole_games::{GameScore, Played, RecordedStep, play_games};

use physics::Ball;
use tsl_envs::{StepOutput, VecEnv};
use tsl_kinematics::PlanarChain;
use tsl_rng::Rng;

/// What happened in one game during the last step (for evaluation and the expert's dataset).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TennisStepInfo {
    /// Height of the ball's centre at a wall impact during the step (the first one, if several).
    pub wall_contact: Option<f64>,
    /// The bat struck the ball during the step.
    pub bat_contact: bool,
    /// Where and how the bat struck the ball (the first strike of the step, if several).
    pub bat_strike: Option<BatStrike>,
    /// The paper's reward of the step, whatever [`TennisEnv::set_training_reward`] says.
    pub paper_reward: f64,
    /// The training-only shaping of the step (counted in the env's reward only in training mode).
    pub shaping: f64,
}

/// The state of one game, for drawing, tests, evaluation scenarios and `tsl play` recordings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TennisState {
    pub q: Vec<f64>,
    pub ball: [f64; 2],
    pub ball_velocity: [f64; 2],
    pub target: f64,
    /// Control steps played in this game.
    pub steps: usize,
    /// Wall contacts in this game.
    pub bounces: usize,
}

impl TennisState {
    /// The state an observation row of an nR arm shows (at f32 precision), with the game's
    /// counters.
    pub fn from_obs(obs: &[f32], dof: usize, steps: usize, bounces: usize) -> Self {
        let f = |i: usize| f64::from(obs[i]);
        Self {
            q: obs[..dof].iter().map(|&v| f64::from(v)).collect(),
            ball: [f(dof), f(dof + 1)],
            ball_velocity: [f(dof + 2), f(dof + 3)],
            target: f(dof + 4),
            steps,
            bounces,
        }
    }
}

struct Game {
    ball: Ball,
    target: f64,
    steps: usize,
    bounces: usize,
    rng: Rng,
    /// Draws the actuator noise, apart from `rng` so that noise never moves the serves.
    noise_rng: Rng,
}

/// Gaussian noise on the commanded joint speeds (an imperfect actuator, or a student's small
/// errors): qdot = clamp(a, -1, 1) * max_joint_speed + N(0, std^2) per joint and step. The bat
/// tip's displacement that the noise causes is measured on every step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActionNoise {
    /// Standard deviation of each joint's speed noise, rad/s (0: none).
    pub std: f64,
    /// Sum of the per-step bat-tip displacements caused by the noise (m), and the steps counted.
    pub tip_displacement_sum: f64,
    pub steps: usize,
}

impl ActionNoise {
    /// The mean bat-tip displacement per step caused by the noise, in m (0 before any step).
    pub fn mean_tip_displacement(&self) -> f64 {
        if self.steps == 0 { 0.0 } else { self.tip_displacement_sum / self.steps as f64 }
    }
}

/// `num_envs` Tennis games of one arm, stepped together.
pub struct TennisEnv {
    links: Vec<f64>,
    config: TennisConfig,
    /// Joint angles, `[num_envs, dof]`.
    q: Vec<f64>,
    games: Vec<Game>,
    info: Vec<TennisStepInfo>,
    /// Scratch for one game's joint speeds, so `step` does not allocate.
    qd: Vec<f64>,
    training_reward: bool,
    noise: ActionNoise,
}

impl TennisEnv {
    /// Games of `chain` under `config` (validated for the chain's dof); seeded with 0 until
    /// [`VecEnv::reset`] is called.
    pub fn new(chain: PlanarChain, mut config: TennisConfig, num_envs: usize) -> Result<Self, String> {
        let dof = chain.dof();
        config.validate(dof)?;
        if config.start_posture.is_empty() {
            config.start_posture = default_posture(dof);
        }
        if num_envs == 0 {
            return Err("num_envs: expected at least 1 game".into());
        }
        let ball = Ball { p: [0.0; 2], v: [0.0; 2], local: [0.0; 2] };
        let games = (0..num_envs)
            .map(|_| Game {
                ball,
                target: 0.0,
                steps: 0,
                bounces: 0,
                rng: Rng::seed_from(0),
                noise_rng: Rng::seed_from(0),
            })
            .collect();
        let mut env = Self {
            links: chain.links().to_vec(),
            config,
            q: vec![0.0; num_envs * dof],
            games,
            info: vec![TennisStepInfo::default(); num_envs],
            qd: vec![0.0; dof],
            training_reward: true,
            noise: ActionNoise::default(),
        };
        let mut obs = vec![0.0; num_envs * env.obs_dim()];
        env.reset(0, &mut obs);
        Ok(env)
    }

    pub fn config(&self) -> &TennisConfig {
        &self.config
    }

    pub fn dof(&self) -> usize {
        self.links.len()
    }

    /// The arm's link lengths, base first (the last link is the bat).
    pub fn links(&self) -> &[f64] {
        &self.links
    }

    /// One entry per game, of the last step.
    pub fn info(&self) -> &[TennisStepInfo] {
        &self.info
    }

    pub fn state(&self, game: usize) -> TennisState {
        let n = self.dof();
        let g = &self.games[game];
        TennisState {
            q: self.q[game * n..(game + 1) * n].to_vec(),
            ball: g.ball.p,
            ball_velocity: g.ball.v,
            target: g.target,
            steps: g.steps,
            bounces: g.bounces,
        }
    }

    /// Overwrites one game (its random stream is kept). Panics on a wrong number of joint angles.
    pub fn set_state(&mut self, game: usize, state: &TennisState) {
        let n = self.dof();
        assert_eq!(state.q.len(), n, "set_state: expected {n} joint angles");
        self.q[game * n..(game + 1) * n].copy_from_slice(&state.q);
        let g = &mut self.games[game];
        g.ball.p = state.ball;
        g.ball.v = state.ball_velocity;
        g.target = state.target;
        g.steps = state.steps;
        g.bounces = state.bounces;
        self.update_local(game);
    }

    /// Draws the target heights of the next games from `range` (`[t, t]` aims every game at t).
    pub fn set_target_range(&mut self, range: [f64; 2]) {
        self.config.target_height = range;
    }

    /// Adds Gaussian noise of `std` rad/s to every commanded joint speed from now on (0 turns it
    /// off) and restarts the noise's tip-displacement count. The noise has its own random stream
    /// per game (re-seeded at [`VecEnv::reset`]), so the serves stay those of the seed.
    pub fn set_action_noise(&mut self, std: f64) {
        self.noise = ActionNoise { std, ..ActionNoise::default() };
    }

    /// The actuator noise and what it has done since it was set.
    pub fn action_noise(&self) -> ActionNoise {
        self.noise
    }

    /// On (the default): rewards include the training shaping. Off: the paper's reward only.
    pub fn set_training_reward(&mut self, on: bool) {
        self.training_reward = on;
    }

    /// The ball in the bat's frame now: the start of the next swept contact test.
    fn update_local(&mut self, game: usize) {
        let n = self.dof();
        self.qd.fill(0.0);
        let bat = physics::bat(&self.links, &self.q[game * n..(game + 1) * n], &self.qd);
        let g = &mut self.games[game];
        g.ball.local = physics::local_of(&bat, g.ball.p);
    }

    /// A new game from the game's own random stream.
    fn serve(&mut self, game: usize) {
        let n = self.dof();
        let c = &self.config;
        self.q[game * n..(game + 1) * n].copy_from_slice(&c.start_posture);
        let g = &mut self.games[game];
        let x = g.rng.uniform(c.serve_x[0], c.serve_x[1]);
        let y = g.rng.uniform(c.serve_y[0], c.serve_y[1]);
        let vx = g.rng.uniform(c.serve_vx[0], c.serve_vx[1]);
        let vy = g.rng.uniform(c.serve_vy[0], c.serve_vy[1]);
        g.target = g.rng.uniform(c.target_height[0], c.target_height[1]);
        g.ball.p = [x, y];
        g.ball.v = [vx, vy];
        g.steps = 0;
        g.bounces = 0;
        self.update_local(game);
    }

    /// Game `game`'s observation row, as a step's output holds it.
    pub fn observation(&self, game: usize) -> Vec<f32> {
        let mut row = vec![0.0; self.obs_dim()];
        self.write_obs(game, &mut row);
        row
    }

    fn write_obs(&self, game: usize, row: &mut [f32]) {
        let n = self.dof();
        let g = &self.games[game];
        for (o, &q) in row[..n].iter_mut().zip(&self.q[game * n..(game + 1) * n]) {
            *o = q as f32;
        }
        // The base is at the origin, so the ball's position is already relative to it.
        row[n] = g.ball.p[0] as f32;
        row[n + 1] = g.ball.p[1] as f32;
        row[n + 2] = g.ball.v[0] as f32;
        row[n + 3] = g.ball.v[1] as f32;
        row[n + 4] = g.target as f32;
    }
}

impl VecEnv for TennisEnv {
    fn num_envs(&self) -> usize {
        self.games.len()
    }

    fn obs_dim(&self) -> usize {
        self.dof() + 5
    }

    fn action_dim(&self) -> usize {
        self.dof()
    }

    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        let od = self.obs_dim();
        assert_eq!(obs.len(), self.num_envs() * od, "reset: wrong observation buffer length");
        let root = Rng::seed_from(seed);
        for game in 0..self.num_envs() {
            self.games[game].rng = root.fork(game as u64);
            self.games[game].noise_rng = root.fork((1 << 32) | game as u64);
            self.serve(game);
            self.info[game] = TennisStepInfo::default();
            self.write_obs(game, &mut obs[game * od..(game + 1) * od]);
        }
    }

    /// `final_obs` holds, for every game, the observation reached by this step before any reset
    /// (so for a game that goes on it equals its row of `obs`).
    fn step(&mut self, actions: &[f32], out: &mut StepOutput) {
        let (n, od, ne) = (self.dof(), self.obs_dim(), self.num_envs());
        assert_eq!(actions.len(), ne * n, "step: wrong action buffer length");
        assert_eq!(out.obs.len(), ne * od, "step: wrong StepOutput size");
        let h = self.config.dt / self.config.substeps as f64;
        for game in 0..ne {
            let speed = self.config.max_joint_speed;
            for (d, &a) in self.qd.iter_mut().zip(&actions[game * n..(game + 1) * n]) {
                // NaN actions count as 0 rather than poisoning the game.
                let a = if a.is_nan() { 0.0 } else { a.clamp(-1.0, 1.0) };
                *d = a as f64 * speed;
            }
            let cfg = &self.config;
            let q = &mut self.q[game * n..(game + 1) * n];
            let g = &mut self.games[game];
            if self.noise.std > 0.0 {
                // The tip moves by the noise's share of the step: compare the end poses reached
                // with and without it (the joints integrate qdot exactly over the step).
                let before = physics::tip(&self.links, q, &self.qd, cfg.dt);
                for d in self.qd.iter_mut() {
                    *d += g.noise_rng.normal() * self.noise.std;
                }
                let after = physics::tip(&self.links, q, &self.qd, cfg.dt);
                self.noise.tip_displacement_sum += (after[0] - before[0]).hypot(after[1] - before[1]);
                self.noise.steps += 1;
            }
            let mut info = TennisStepInfo::default();
            let mut towards_wall = false;
            for k in 0..cfg.substeps {
                let mut ev = physics::substep(cfg, &self.links, q, &self.qd, &mut g.ball, h);
                if let Some(strike) = &mut ev.strike {
                    strike.time = (k + 1) as f64 * h;
                }
                // At most one wall contact counts per step (c is a per-step flag).
                if info.wall_contact.is_none() {
                    info.wall_contact = ev.wall;
                }
                info.bat_contact |= ev.bat;
                info.bat_strike = info.bat_strike.or(ev.strike);
                towards_wall |= ev.bat_towards_wall;
            }
            g.steps += 1;
            let rw = &cfg.reward;
            let up = g.ball.p[1] >= cfg.fail_height;
            let mut paper = if up { rw.alpha } else { 0.0 };
            if let Some(y) = info.wall_contact {
                g.bounces += 1;
                paper += rw.beta + rw.gamma * (-(y - g.target).abs() / rw.sigma).exp();
            }
            info.paper_reward = paper;
            info.shaping = if towards_wall { rw.hit_bonus } else { 0.0 };
            let terminated = !up || g.ball.p[0] < cfg.court_x[0] || g.ball.p[0] > cfg.court_x[1];
            let truncated = !terminated && g.steps >= cfg.max_steps;
            let reward = if self.training_reward { paper + info.shaping } else { paper };
            self.info[game] = info;
            out.rewards[game] = reward as f32;
            out.terminated[game] = terminated;
            out.truncated[game] = truncated;
            let row = game * od..(game + 1) * od;
            self.write_obs(game, &mut out.final_obs[row.clone()]);
            if terminated || truncated {
                self.serve(game);
                self.write_obs(game, &mut out.obs[row]);
            } else {
                out.obs[row.clone()].copy_from_slice(&out.final_obs[row]);
            }
        }
    }
}
