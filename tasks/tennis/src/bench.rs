//! Tennis's loop of `tsl bench`: PPO end to end with the settings of `configs/tennis.toml` (64
//! 4R games, 128-step rollouts, 4 epochs of 4 minibatches, 64-64 networks).

use anyhow::Result;
use burn::tensor::Device;
use tsl_envs::VecEnv;
use tsl_kinematics::PlanarChain;
use tsl_models::StepClock;
use tsl_ppo::{Ppo, PpoConfig};

use crate::env::{TennisConfig, TennisEnv};

/// Games of the benchmark's rollouts, and their steps.
const GAMES: usize = 64;
const ROLLOUT_STEPS: usize = 128;

/// What PPO's updates took.
pub struct PpoTiming {
    /// Each update's duration (ms), rollout included, after the warm-up ones.
    pub update_ms: Vec<f64>,
    /// Env steps of one update's rollout.
    pub env_steps_per_update: usize,
    /// The rollouts' share of the time (the rest: minibatch updates).
    pub rollout_share: f64,
    /// The minibatch updates of one rollout, mean over every update (ms).
    pub mean_update_only_ms: f64,
}

/// `warmup + steps` PPO updates on `threads` threads.
pub fn ppo_timing(ad: &Device, (warmup, steps): (usize, usize), threads: usize) -> Result<PpoTiming> {
    let ppo_cfg = PpoConfig {
        num_steps: ROLLOUT_STEPS,
        update_epochs: 4,
        num_minibatches: 4,
        init_log_std: -0.5,
        total_env_steps: (warmup + steps) * ROLLOUT_STEPS * GAMES,
        threads,
        ..PpoConfig::default()
    };
    let mut env = TennisEnv::new(PlanarChain::new(vec![0.25; 4])?, TennisConfig::default(), GAMES)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut ppo = Ppo::new(ppo_cfg, env.obs_dim(), env.action_dim(), GAMES, ad);
    let mut clock = StepClock::default();
    let summary = ppo.train(&mut env, None, &mut clock)?;
    Ok(PpoTiming {
        update_ms: clock.step_ms(warmup),
        env_steps_per_update: ROLLOUT_STEPS * GAMES,
        rollout_share: summary.rollout_seconds / (summary.rollout_seconds + summary.update_seconds),
        mean_update_only_ms: summary.update_seconds / (warmup + steps) as f64 * 1e3,
    })
}
