//! PPO's speed on the Tennis task (ignored: it trains for a minute).

use std::time::Instant;

use tsl_envs::VecEnv;
use tsl_models::{DeviceKind, Printed};
use tsl_ppo::{Ppo, PpoConfig};
use tsl_tennis::env::{TennisConfig, TennisEnv};

fn device() -> burn::tensor::Device {
    DeviceKind::Flex.device().unwrap().autodiff()
}

/// Throughput of PPO on the Tennis task with the calibration note's settings (64 games,
/// 128-step rollouts, 4 epochs of 4 minibatches): the figure the Tennis expert's budget rests on.
#[test]
#[ignore = "trains for a minute; run with --ignored --nocapture"]
fn ppo_tennis_throughput() {
    let num_envs = 64;
    let config = PpoConfig {
        // TSL_TENNIS_STEPS runs it longer (`tsl train-expert` is the real training).
        total_env_steps: std::env::var("TSL_TENNIS_STEPS").ok().and_then(|v| v.parse().ok()).unwrap_or(64 * 128 * 60),
        num_steps: 128,
        lr: 3e-4,
        gamma: 0.99,
        gae_lambda: 0.95,
        update_epochs: 4,
        num_minibatches: 4,
        init_log_std: -0.5,
        ..Default::default()
    };
    let chain = tsl_kinematics::PlanarChain::new(vec![0.25; 4]).unwrap();
    let mut env = TennisEnv::new(chain, TennisConfig::default(), num_envs).unwrap();
    let mut ppo = Ppo::new(config, env.obs_dim(), env.action_dim(), num_envs, &device());
    let start = Instant::now();
    let summary = ppo.train(&mut env, None, &mut Printed).unwrap();
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "tennis 4R: {} env steps in {seconds:.1} s = {:.0} env steps/s; training return {:.2}, episode length {:.0}",
        summary.env_steps,
        summary.env_steps as f64 / seconds,
        summary.mean_return,
        summary.mean_length
    );
    assert!(summary.mean_return.is_finite());
}
