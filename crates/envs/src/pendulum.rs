//! Pendulum-v1 with gymnasium's dynamics, as a [`VecEnv`] of N games: the standard smoke test
//! that a continuous-control learner (PPO) works before it meets a task.
//!
//! Swing a pendulum up and hold it: observation `[cos th, sin th, thdot]`, one action in [-1, 1]
//! scaled to a torque in [-2, 2], reward `-(angle_normalize(th)^2 + 0.1 thdot^2 + 0.001 u^2)`,
//! 200 steps per game, then truncated (never terminated).

use tsl_rng::Rng;

use crate::env::{StepOutput, VecEnv};

pub const MAX_SPEED: f64 = 8.0;
pub const MAX_TORQUE: f64 = 2.0;
pub const DT: f64 = 0.05;
pub const G: f64 = 10.0;
pub const M: f64 = 1.0;
pub const L: f64 = 1.0;
/// Steps per game before truncation (gymnasium's `TimeLimit`).
pub const MAX_STEPS: u32 = 200;
pub const OBS_DIM: usize = 3;

/// One game's state.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Game {
    th: f64,
    thdot: f64,
    steps: u32,
}

/// N independent Pendulum-v1 games; each has its own random stream, forked from the seed.
#[derive(Debug, Clone)]
pub struct Pendulum {
    games: Vec<Game>,
    rngs: Vec<Rng>,
}

/// `x` wrapped to [-pi, pi).
pub fn angle_normalize(x: f64) -> f64 {
    use std::f64::consts::PI;
    (x + PI).rem_euclid(2.0 * PI) - PI
}

/// The reward of torque `u` (already in [-2, 2]) applied in state (`th`, `thdot`).
pub fn reward(th: f64, thdot: f64, u: f64) -> f64 {
    -(angle_normalize(th).powi(2) + 0.1 * thdot * thdot + 0.001 * u * u)
}

/// One step of the dynamics: the next (th, thdot) under torque `u` in [-2, 2].
pub fn dynamics(th: f64, thdot: f64, u: f64) -> (f64, f64) {
    let newthdot = (thdot + (3.0 * G / (2.0 * L) * th.sin() + 3.0 / (M * L * L) * u) * DT).clamp(-MAX_SPEED, MAX_SPEED);
    (th + newthdot * DT, newthdot)
}

impl Pendulum {
    /// `num_envs` games; call [`VecEnv::reset`] before stepping.
    pub fn new(num_envs: usize) -> Self {
        assert!(num_envs > 0, "Pendulum needs at least one game");
        Self {
            games: vec![Game { th: 0.0, thdot: 0.0, steps: 0 }; num_envs],
            rngs: (0..num_envs as u64).map(|g| Rng::seed_from(0).fork(g)).collect(),
        }
    }

    /// (th, thdot) of game `i`.
    pub fn state(&self, i: usize) -> (f64, f64) {
        (self.games[i].th, self.games[i].thdot)
    }

    fn start(game: &mut Game, rng: &mut Rng) {
        game.th = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        game.thdot = rng.uniform(-1.0, 1.0);
        game.steps = 0;
    }

    fn write_obs(game: &Game, row: &mut [f32]) {
        row[0] = game.th.cos() as f32;
        row[1] = game.th.sin() as f32;
        row[2] = game.thdot as f32;
    }
}

impl VecEnv for Pendulum {
    fn num_envs(&self) -> usize {
        self.games.len()
    }

    fn obs_dim(&self) -> usize {
        OBS_DIM
    }

    fn action_dim(&self) -> usize {
        1
    }

    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        let root = Rng::seed_from(seed);
        for (i, (game, row)) in self.games.iter_mut().zip(obs.chunks_exact_mut(OBS_DIM)).enumerate() {
            self.rngs[i] = root.fork(i as u64);
            Self::start(game, &mut self.rngs[i]);
            Self::write_obs(game, row);
        }
    }

    fn step(&mut self, actions: &[f32], out: &mut StepOutput) {
        assert_eq!(actions.len(), self.games.len(), "one action per game");
        let rows = out.obs.chunks_exact_mut(OBS_DIM).zip(out.final_obs.chunks_exact_mut(OBS_DIM));
        for (i, ((game, &a), (row, final_row))) in self.games.iter_mut().zip(actions).zip(rows).enumerate() {
            let u = f64::from(a).clamp(-1.0, 1.0) * MAX_TORQUE;
            out.rewards[i] = reward(game.th, game.thdot, u) as f32;
            (game.th, game.thdot) = dynamics(game.th, game.thdot, u);
            game.steps += 1;
            Self::write_obs(game, final_row);
            out.terminated[i] = false;
            out.truncated[i] = game.steps >= MAX_STEPS;
            if out.truncated[i] {
                Self::start(game, &mut self.rngs[i]);
            }
            Self::write_obs(game, row);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_step_follows_the_hand_computed_dynamics() {
        let mut env = Pendulum::new(2);
        let mut obs = vec![0.0; 6];
        env.reset(7, &mut obs);
        let (th0, thdot0) = env.state(1);
        assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&th0) && (-1.0..1.0).contains(&thdot0));
        assert!((obs[3] - th0.cos() as f32).abs() < 1e-6 && (obs[5] - thdot0 as f32).abs() < 1e-6);
        let mut out = StepOutput::new(2, 3);
        env.step(&[0.0, 0.5], &mut out);
        // u = 0.5 * 2 = 1; thdot' = thdot + (15 sin th + 3 u) 0.05; th' = th + thdot' 0.05.
        let thdot1 = thdot0 + (15.0 * th0.sin() + 3.0) * 0.05;
        let th1 = th0 + thdot1 * 0.05;
        let (th, thdot) = env.state(1);
        assert!((th - th1).abs() < 1e-12 && (thdot - thdot1).abs() < 1e-12);
        assert!((out.obs[3] - th1.cos() as f32).abs() < 1e-6);
        assert!((out.obs[4] - th1.sin() as f32).abs() < 1e-6);
        assert!((out.obs[5] - thdot1 as f32).abs() < 1e-6);
        let r = -(angle_normalize(th0).powi(2) + 0.1 * thdot0 * thdot0 + 0.001);
        assert!((f64::from(out.rewards[1]) - r).abs() < 1e-5);
        // Out-of-range actions are clipped to the torque limit, speed to 8.
        let (_, fast) = dynamics(0.0, 7.99, 2.0);
        assert_eq!(fast, MAX_SPEED);
        assert_eq!(dynamics(0.3, 0.0, 2.0), dynamics(0.3, 0.0, 2.0_f64.clamp(-2.0, 2.0)));
    }

    #[test]
    fn reward_is_the_gymnasium_cost() {
        assert_eq!(reward(0.0, 0.0, 0.0), 0.0);
        assert!((reward(1.0, 2.0, -2.0) - -(1.0 + 0.4 + 0.004)).abs() < 1e-12);
        // The angle is wrapped: 2 pi + 0.5 costs as 0.5, and pi is the worst angle.
        assert!((reward(2.0 * std::f64::consts::PI + 0.5, 0.0, 0.0) - -0.25).abs() < 1e-12);
        assert!((reward(std::f64::consts::PI, 0.0, 0.0) + std::f64::consts::PI.powi(2)).abs() < 1e-9);
    }

    #[test]
    fn games_are_truncated_after_200_steps_with_the_final_observation() {
        let mut env = Pendulum::new(3);
        let mut obs = vec![0.0; 9];
        env.reset(1, &mut obs);
        let mut out = StepOutput::new(3, 3);
        for step in 1..=MAX_STEPS {
            env.step(&[1.0, -1.0, 0.2], &mut out);
            assert!(out.terminated.iter().all(|t| !t));
            let last = step == MAX_STEPS;
            assert!(out.truncated.iter().all(|&t| t == last), "step {step}");
            if !last {
                assert_eq!(out.obs, out.final_obs);
            }
        }
        // The final observation is the state before the reset, the observation a fresh game's.
        assert_ne!(out.obs, out.final_obs);
        for i in 0..3 {
            let (th, thdot) = env.state(i);
            assert_eq!(out.obs[i * 3 + 2], thdot as f32);
            assert_eq!(out.obs[i * 3], th.cos() as f32);
            assert!((-1.0..1.0).contains(&thdot));
        }
        env.step(&[0.0; 3], &mut out);
        assert!(out.truncated.iter().all(|t| !t));
    }

    #[test]
    fn seeds_reproduce_games() {
        let run = |seed: u64| {
            let mut env = Pendulum::new(4);
            let mut obs = vec![0.0; 12];
            env.reset(seed, &mut obs);
            let mut out = StepOutput::new(4, 3);
            let mut trace = obs.clone();
            for k in 0..450 {
                let a = [((k as f32) * 0.37).sin(), 0.5, -0.3, 1.0];
                env.step(&a, &mut out);
                trace.extend_from_slice(&out.obs);
                trace.extend_from_slice(&out.rewards);
            }
            trace
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
        // Games of one batch differ from each other.
        let mut env = Pendulum::new(2);
        let mut obs = vec![0.0; 6];
        env.reset(5, &mut obs);
        assert_ne!(obs[..3], obs[3..]);
    }
}
