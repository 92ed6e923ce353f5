//! The IK expert's dataset and the conditional VAEs trained on it: the teacher's (Sect. 4.1) and,
//! for the comparison of Sect. 6.3, a student arm's own.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::module::Module;
use tsl_envs::Dataset;
use tsl_models::{Architecture, CheckpointMeta, CvaeShape, PairData, save_checkpoint, train_vae};

use super::seconds;
use crate::arm::SpatialArm;
use crate::records::{ExpertRecord, Run, VaeRecord};

fn make_dataset(run: &Run, arm: &SpatialArm) -> Result<(Dataset, usize)> {
    let (ctx, cfg) = (&run.ctx, &run.ctx.config.config);
    let bar = ctx.bars.task(&format!("expert {}", arm.name), 1);
    let seed = ctx.seed_for(&format!("expert {}", arm.name));
    let (data, (velocity, position)) = cfg.expert.dataset(&cfg.region, arm, seed, &ctx.config.hash)?;
    bar.finish_and_clear();
    Ok((data, velocity + position))
}

/// `tsl gen-expert`: the teacher's IK expert dataset.
pub fn gen_expert(run: &Run) -> Result<ExpertRecord> {
    let arm = &run.arms.teacher;
    let start = Instant::now();
    let (data, limit_events) = make_dataset(run, arm)?;
    data.save(&run.ctx.dir.dataset(&arm.name))?;
    let record = ExpertRecord {
        robot: arm.name.clone(),
        samples: data.len(),
        seconds: seconds(start),
        limit_events,
        ready: arm.ready.clone(),
        found_ready: arm.found_ready.clone(),
    };
    run.ctx.save_record("expert", &record)?;
    Ok(record)
}

/// Trains a VAE on `data` for `arm`, saves it at `path`, and records its losses.
fn fit_vae(run: &Run, arm: &SpatialArm, data: &Dataset, path: &Path, trained_by: &str) -> Result<VaeRecord> {
    let (ctx, cfg) = (&run.ctx, &run.ctx.config.config);
    let training = cfg.teacher_training.clone();
    let start = Instant::now();
    let device = ctx.device()?.autodiff();
    let n = arm.dof();
    let shape = CvaeShape::paper(n, n, training.latent_dim);
    let pairs = PairData { states: &data.states, actions: &data.actions, state_dim: n, action_dim: n };
    let label = format!("{trained_by} {}", arm.name);
    let seed = ctx.seed_for(&label);
    let (vae, epochs) = train_vae(&pairs, &shape, &training, &device, seed, &label, &mut ctx.bars.clone())?;
    let seconds = seconds(start);
    let meta = CheckpointMeta {
        task: cfg.task.clone(),
        robot: arm.name.clone(),
        links: arm.body(),
        latent_dim: training.latent_dim,
        architecture: Architecture::Cvae(shape),
        config_hash: ctx.config.hash.clone(),
        trained_by: trained_by.to_string(),
        weights_file: String::new(),
        weights_hash: String::new(),
    };
    save_checkpoint(&vae.valid(), path, meta)?;
    Ok(VaeRecord {
        robot: arm.name.clone(),
        seconds,
        expert_seconds: 0.0,
        final_reconstruction_loss: *epochs.reconstruction.last().unwrap_or(&f64::NAN),
        final_kl: *epochs.kl.last().unwrap_or(&f64::NAN),
        epochs,
    })
}

/// `tsl train-teacher`: the teacher VAE on the expert dataset.
pub fn train_teacher(run: &Run) -> Result<VaeRecord> {
    let arm = &run.arms.teacher;
    let path = run.ctx.dir.dataset(&arm.name);
    let data = Dataset::load(&path, &arm.name, &arm.body()).context("run `tsl gen-expert` first")?;
    let record = fit_vae(run, arm, &data, &run.ctx.dir.teacher(), "teacher")?;
    run.ctx.save_record("teacher", &record)?;
    Ok(record)
}

/// The "no transfer" route for student `name`: its own IK expert data and its own VAE, timed
/// together.
pub fn direct_vae(run: &Run, name: &str) -> Result<VaeRecord> {
    let arm = run.arms.student(name)?;
    let start = Instant::now();
    let (data, _) = make_dataset(run, arm)?;
    let expert_seconds = seconds(start);
    let mut record = fit_vae(run, arm, &data, &run.ctx.dir.direct(name), "direct")?;
    record.expert_seconds = expert_seconds;
    record.seconds += expert_seconds;
    run.ctx.save_record(&format!("direct_{name}"), &record)?;
    Ok(record)
}
