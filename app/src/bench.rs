//! `tsl bench`: the hot loops of both tasks timed on the chosen device, medians after warm-up.
//!
//! (a) one teacher cVAE optimiser step at batch 4096 (10 -> 64 -> heads 64 -> 2, decoder
//! 2 + 5 -> 64 -> 64 -> 5), (b) one 1-step TSL step at batch 4096 (4R student decoder and FK; the
//! frozen 5R teacher's path comes precomputed with the start pool), both through the real training loop; (c) one forward of a
//! 9 -> 64 -> 64 -> 4 policy at batch 64 on the device, and the same with the plain-Rust forward;
//! (d) PPO end to end on the Tennis task with the settings of `configs/tennis.toml` (64 4R games,
//! 128-step rollouts, 4 epochs of 4 minibatches, 64-64 networks): rollout plus update, per update,
//! and the update alone; (e) the Panda's batched spatial FK forward and backward at batch 4096
//! (module `spatial`). `scripts/bench_torch.py` does the same work in PyTorch.

mod spatial;

pub use spatial::FkCheck;

use std::time::Instant;

use anyhow::Result;
use burn::tensor::Device;
use serde::Serialize;
use tsl_circle::env::CircleTask;
use tsl_circle::transfer::{CircleTransfer, PoolConfig};
use tsl_envs::Arm;
use tsl_envs::VecEnv;
use tsl_kinematics::PlanarChain;
use tsl_models::{
    CvaeShape, Decoder, DenseMlp, DeviceKind, Mlp, MlpShape, OptimConfig, PairData, Progress, VaeTrainingConfig,
    matrix, train_vae,
};
use tsl_ppo::{Ppo, PpoConfig};
use tsl_tennis::env::{TennisConfig, TennisEnv};
use tsl_transfer::{TransferConfig, TransferTask, train_student};

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub device: String,
    /// Threads of one cVAE, TSL or PPO minibatch step (`OptimConfig::threads`, `PpoConfig::threads`).
    pub threads: usize,
    pub cvae_step_ms: f64,
    pub tsl_step_ms: f64,
    pub infer64_us: f64,
    pub infer64_dense_us: f64,
    /// Env steps per second of PPO on Tennis (rollout and update), from the median update time.
    pub ppo_tennis_env_steps_per_s: f64,
    /// Share of that PPO time spent collecting rollouts (the rest: minibatch updates).
    pub ppo_rollout_share: f64,
    /// The update of one rollout (4 epochs of 4 minibatches of 2048), mean over every update.
    pub ppo_update_ms: f64,
    /// One forward and backward of the Panda's spatial FK at batch 4096 (on `threads` parts).
    pub spatial_fk_ms: f64,
    /// The FK's pose and gradient at a few fixed configurations, to check against PyTorch's.
    pub spatial_fk_check: FkCheck,
    pub steps: usize,
}

/// Records when each training step ends.
struct StepClock {
    ends: Vec<Instant>,
}

impl Progress for StepClock {
    fn begin(&mut self, _: &str, _: usize) {
        self.ends.push(Instant::now());
    }
    fn step(&mut self, _: usize, _: f64) {
        self.ends.push(Instant::now());
    }
    fn end(&mut self) {}
}

/// Median duration (ms) of the steps after `warmup`.
fn median_step_ms(clock: &StepClock, warmup: usize) -> f64 {
    let ms: Vec<f64> = clock.ends.windows(2).skip(warmup).map(|w| (w[1] - w[0]).as_secs_f64() * 1e3).collect();
    tsl_report::median(&ms)
}

/// Steps of each loop before the timed ones.
const WARMUP: usize = 5;
/// The batch of the cVAE and TSL steps.
const BATCH: usize = 4096;

pub fn run(kind: DeviceKind, steps: usize, threads: usize) -> Result<BenchResult> {
    let device = kind.device()?;
    let ad = device.clone().autodiff();
    let mut rng = tsl_rng::Rng::seed_from(7);
    let optim = OptimConfig { lr: 1e-3, weight_decay: 1e-3, lr_final_ratio: 1.0, grad_clip_norm: None, threads };
    let cvae_step_ms = cvae_step(&ad, &mut rng, &optim, steps)?;
    let tsl_step_ms = tsl_step(&device, &ad, &mut rng, &optim, steps)?;
    let (infer64_us, infer64_dense_us) = inference(&device, &mut rng);
    let (ppo_tennis_env_steps_per_s, ppo_rollout_share, ppo_update_ms) = ppo_tennis(&ad, steps, threads)?;
    let spatial_fk_ms = spatial::fk_step(&ad, steps, threads)?;
    let spatial_fk_check = spatial::check(&ad)?;
    Ok(BenchResult {
        device: kind.to_string(),
        threads,
        cvae_step_ms,
        tsl_step_ms,
        infer64_us,
        infer64_dense_us,
        ppo_tennis_env_steps_per_s,
        ppo_rollout_share,
        ppo_update_ms,
        spatial_fk_ms,
        spatial_fk_check,
        steps,
    })
}

/// (a) The median cVAE optimiser step (ms) on random pairs.
fn cvae_step(ad: &Device, rng: &mut tsl_rng::Rng, optim: &OptimConfig, steps: usize) -> Result<f64> {
    let batch = BATCH;
    let states: Vec<f32> = (0..batch * 5).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
    let actions: Vec<f32> = (0..batch * 5).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
    let data = PairData { states: &states, actions: &actions, state_dim: 5, action_dim: 5 };
    let vae_cfg =
        VaeTrainingConfig { epochs: WARMUP + steps, batch, kl_weight: 0.1, latent_dim: 2, optim: optim.clone() };
    let mut clock = StepClock { ends: Vec::new() };
    train_vae(&data, &CvaeShape::paper(5, 5, 2), &vae_cfg, ad, 1, "bench cvae", &mut clock)?;
    Ok(median_step_ms(&clock, WARMUP))
}

/// (b) The median TSL step (ms): an untrained 5R teacher, a 4R student, a pool of one batch.
fn tsl_step(device: &Device, ad: &Device, rng: &mut tsl_rng::Rng, optim: &OptimConfig, steps: usize) -> Result<f64> {
    let batch = BATCH;
    let task = CircleTask::paper();
    let teacher_arm = Arm::new("5r", vec![0.2; 5], None, task.middle_radius(), 1.0)?;
    let student_arm = Arm::new("4r", vec![0.25; 4], None, task.middle_radius(), 1.0)?;
    device.seed(2);
    let teacher = Decoder::new(&MlpShape::new(7, &[64, 64], 5), ad);
    let pool_cfg = PoolConfig { size: batch, burn_in_steps: 0, posture_noise: 0.0, steering: None };
    let transfer = CircleTransfer::new(task, teacher_arm, student_arm, pool_cfg);
    let pool = transfer.start_pairs(&DenseMlp::from_mlp(teacher.mlp()), 1, rng)?;
    let tsl_cfg = TransferConfig {
        steps: WARMUP + steps,
        batch,
        horizon: 1,
        alpha_task: 10.0,
        hidden: vec![64, 64],
        optim: optim.clone(),
        gradient: Default::default(),
    };
    let mut clock = StepClock { ends: Vec::new() };
    train_student(&transfer, &pool, &tsl_cfg, ad, 3, &mut clock)?;
    Ok(median_step_ms(&clock, WARMUP))
}

/// (c) Policy inference at batch 64 (us): on the device, and with the plain-Rust forward.
fn inference(device: &Device, rng: &mut tsl_rng::Rng) -> (f64, f64) {
    let policy = Mlp::new(&MlpShape::new(9, &[64, 64], 4), device);
    let input: Vec<f32> = (0..64 * 9).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
    let time_us = |f: &mut dyn FnMut()| {
        let mut us = Vec::new();
        for i in 0..(WARMUP + 200) {
            let t = Instant::now();
            f();
            if i >= WARMUP {
                us.push(t.elapsed().as_secs_f64() * 1e6);
            }
        }
        tsl_report::median(&us)
    };
    let infer64_us = time_us(&mut || {
        let out = policy.forward(matrix(input.clone(), 64, 9, device));
        std::hint::black_box(tsl_models::to_vec(out));
    });
    let dense = DenseMlp::from_mlp(&policy);
    let infer64_dense_us = time_us(&mut || {
        std::hint::black_box(dense.forward(&input));
    });
    (infer64_us, infer64_dense_us)
}

/// (d) PPO on Tennis, `steps` updates after the warm-up ones: env steps per second, the rollouts'
/// share of the time, and the update's mean (ms).
fn ppo_tennis(ad: &Device, steps: usize, threads: usize) -> Result<(f64, f64, f64)> {
    let games = 64;
    let ppo_cfg = PpoConfig {
        num_steps: 128,
        update_epochs: 4,
        num_minibatches: 4,
        init_log_std: -0.5,
        total_env_steps: (WARMUP + steps) * 128 * games,
        threads,
        ..PpoConfig::default()
    };
    let mut env = TennisEnv::new(PlanarChain::new(vec![0.25; 4])?, TennisConfig::default(), games)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut ppo = Ppo::new(ppo_cfg, env.obs_dim(), env.action_dim(), games, ad);
    let mut clock = StepClock { ends: Vec::new() };
    let summary = ppo.train(&mut env, None, &mut clock)?;
    let ppo_tennis_env_steps_per_s = (128 * games) as f64 / (median_step_ms(&clock, WARMUP) / 1e3);
    let ppo_rollout_share = summary.rollout_seconds / (summary.rollout_seconds + summary.update_seconds);
    let ppo_update_ms = summary.update_seconds / (WARMUP + steps) as f64 * 1e3;
    Ok((ppo_tennis_env_steps_per_s, ppo_rollout_share, ppo_update_ms))
}
