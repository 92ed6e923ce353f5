//! The IK expert's dataset and the conditional VAEs trained on it: the teacher's (Sect. 4.1) and,
//! for the comparison of Sect. 6.3, a student robot's own.

use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::module::Module;
use tsl_envs::{Arm, Dataset};
use tsl_models::{
    Architecture, CheckpointMeta, ConditionalVae, CvaeShape, PairData, save_checkpoint, to_vec, train_vae,
};

use super::seconds;
use crate::records::{Context, ExpertRecord, VaeRecord};

fn make_dataset(ctx: &Context, arm: &Arm) -> Result<Dataset> {
    let cfg = &ctx.config.config;
    let bar = ctx.bars.task(&format!("expert {}", arm.name), 1);
    let data = cfg.expert.dataset(&cfg.circle, arm, ctx.seed_for(&format!("expert {}", arm.name)), &ctx.config.hash)?;
    bar.finish_and_clear();
    Ok(data)
}

/// `tsl gen-expert`: the teacher's IK expert dataset.
pub fn gen_expert(ctx: &Context) -> Result<ExpertRecord> {
    let arm = ctx.config.config.teacher_arm()?;
    let start = Instant::now();
    let data = make_dataset(ctx, &arm)?;
    data.save(&ctx.dir.dataset(&arm.name))?;
    let record = ExpertRecord { robot: arm.name.clone(), samples: data.len(), seconds: seconds(start) };
    ctx.save_record("expert", &record)?;
    Ok(record)
}

/// Trains a VAE on `data` for `arm`, saves it at `path`, and measures it.
fn fit_vae(ctx: &Context, arm: &Arm, data: &Dataset, path: &std::path::Path, trained_by: &str) -> Result<VaeRecord> {
    let cfg = &ctx.config.config;
    let training = cfg.teacher_training.clone();
    let start = Instant::now();
    let device = ctx.device()?.autodiff();
    let shape = CvaeShape::paper(arm.dof(), arm.dof(), training.latent_dim);
    let pairs = PairData { states: &data.states, actions: &data.actions, state_dim: arm.dof(), action_dim: arm.dof() };
    let label = format!("{trained_by} {}", arm.name);
    let seed = ctx.seed_for(&label);
    let (vae, epochs) = train_vae(&pairs, &shape, &training, &device, seed, &label, &mut ctx.bars.clone())?;
    let seconds = seconds(start);
    let meta = CheckpointMeta {
        task: cfg.task.clone(),
        robot: arm.name.clone(),
        links: arm.chain.links().to_vec(),
        latent_dim: training.latent_dim,
        architecture: Architecture::Cvae(shape),
        config_hash: ctx.config.hash.clone(),
        trained_by: trained_by.to_string(),
        weights_file: String::new(),
        weights_hash: String::new(),
    };
    let vae = vae.valid();
    save_checkpoint(&vae, path, meta)?;
    Ok(VaeRecord {
        robot: arm.name.clone(),
        seconds,
        expert_seconds: 0.0,
        final_reconstruction_loss: *epochs.reconstruction.last().unwrap_or(&f64::NAN),
        final_kl: *epochs.kl.last().unwrap_or(&f64::NAN),
        epochs,
        latent_means: latent_means(&vae, &pairs, training.batch, seed, &ctx.device()?),
    })
}

fn latent_means(
    vae: &ConditionalVae,
    data: &PairData,
    batch: usize,
    seed: u64,
    device: &burn::tensor::Device,
) -> Vec<Vec<f32>> {
    let mut rng = tsl_rng::Rng::seed_from(seed ^ 1);
    let rows: Vec<usize> = (0..batch.min(data.len())).map(|_| rng.below(data.len())).collect();
    let (s, a) = data.gather(&rows, device);
    let (mean, _) = vae.encode(s, a);
    let latent = mean.dims()[1];
    to_vec(mean).chunks(latent).map(<[f32]>::to_vec).collect()
}

/// `tsl train-teacher`: the teacher VAE on the expert dataset.
pub fn train_teacher(ctx: &Context) -> Result<VaeRecord> {
    let arm = ctx.config.config.teacher_arm()?;
    let path = ctx.dir.dataset(&arm.name);
    let data = Dataset::load(&path, &arm.name, arm.chain.links()).context("run `tsl gen-expert` first")?;
    let record = fit_vae(ctx, &arm, &data, &ctx.dir.teacher(), "teacher")?;
    ctx.save_record("teacher", &record)?;
    Ok(record)
}

/// The "no transfer" route for student `name`: its own IK expert data and its own VAE, timed
/// together (the expert generation is cheap for IK, but it is part of the route).
pub fn direct_vae(ctx: &Context, name: &str) -> Result<VaeRecord> {
    let arm = ctx.config.config.student_arm(name)?;
    let start = Instant::now();
    let data = make_dataset(ctx, &arm)?;
    let expert_seconds = seconds(start);
    let mut record = fit_vae(ctx, &arm, &data, &ctx.dir.direct(name), "direct")?;
    record.expert_seconds = expert_seconds;
    record.seconds += expert_seconds;
    ctx.save_record(&format!("direct_{name}"), &record)?;
    Ok(record)
}
