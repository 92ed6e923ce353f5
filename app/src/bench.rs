//! `tsl bench`: the hot loops of both tasks timed on the chosen device, medians after warm-up.
//!
//! (a) one teacher cVAE optimiser step at batch 4096 (10 -> 64 -> heads 64 -> 2, decoder
//! 2 + 5 -> 64 -> 64 -> 5), (b) one 1-step TSL step at batch 4096 (4R student decoder and FK; the
//! frozen 5R teacher's path comes precomputed with the start pool), both through the real training loop; (c) one forward of a
//! 9 -> 64 -> 64 -> 4 policy at batch 64 on the device, and the same with the plain-Rust forward;
//! (d) PPO end to end on the Tennis task with the settings of `configs/tennis.toml` (64 4R games,
//! 128-step rollouts, 4 epochs of 4 minibatches, 64-64 networks): rollout plus update, per update,
//! and the update alone; (e) the Panda's batched spatial FK forward and backward at batch 4096
//! (module `spatial`). `scripts/bench_torch.py` does the same work in PyTorch. The task loops,
//! (b) and (d), live in their tasks (`tsl_circle::bench`, `tsl_tennis::bench`).

mod spatial;

pub use spatial::FkCheck;

use std::time::Instant;

use anyhow::Result;
use burn::tensor::Device;
use serde::Serialize;
use tsl_models::{
    CvaeShape, DenseMlp, DeviceKind, Mlp, MlpShape, OptimConfig, PairData, StepClock, VaeFit, VaeTrainingConfig,
    matrix, train_vae,
};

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

/// Median duration (ms) of the steps after `warmup`.
fn median_step_ms(clock: &StepClock, warmup: usize) -> f64 {
    tsl_report::median(&clock.step_ms(warmup))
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
    let mut clock = StepClock::default();
    train_vae(
        &data,
        &CvaeShape::paper(5, 5, 2),
        VaeFit { config: &vae_cfg, device: ad, seed: 1, label: "bench cvae" },
        &mut clock,
    )?;
    Ok(median_step_ms(&clock, WARMUP))
}

/// (b) The median TSL step (ms): Circle's, an untrained 5R teacher and a 4R student.
fn tsl_step(device: &Device, ad: &Device, rng: &mut tsl_rng::Rng, optim: &OptimConfig, steps: usize) -> Result<f64> {
    Ok(tsl_report::median(&tsl_circle::bench::tsl_step_ms((device, ad), rng, optim, (BATCH, WARMUP, steps))?))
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
    let t = tsl_tennis::bench::ppo_timing(ad, (WARMUP, steps), threads)?;
    let env_steps_per_s = t.env_steps_per_update as f64 / (tsl_report::median(&t.update_ms) / 1e3);
    Ok((env_steps_per_s, t.rollout_share, t.mean_update_only_ms))
}
