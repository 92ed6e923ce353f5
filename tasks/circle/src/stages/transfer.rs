//! `tsl transfer --student NAME`: distil the frozen teacher decoder into a student with the TSL.

use std::time::Instant;

use anyhow::Result;
use burn::module::Module;
use tsl_arm_task::vae::save_student;
use tsl_models::{Decoder, DenseMlp, Expectation, load_decoder};
use tsl_pipeline::require;
use tsl_transfer::{TransferTask, refine_student, train_student};

use super::seconds;
use crate::config::Config;
use crate::records::{Context, TransferRecord};
use crate::transfer::{CircleTransfer, DISTANCE_RATIO};

/// Loads the teacher's decoder, refusing a checkpoint of another robot or task.
pub(crate) fn load_teacher(ctx: &Context, device: &burn::tensor::Device) -> Result<Decoder> {
    let cfg = &ctx.config.config;
    let path = ctx.dir.teacher();
    require(&path, &format!("train-teacher --config {}", ctx.config.path.display()))?;
    let expect =
        Expectation { task: Some(&cfg.task), robot: Some(&cfg.teacher.robot), links: Some(&cfg.teacher.links) };
    Ok(load_decoder(&path, &expect, device)?.0)
}

/// The Circle transfer from the config's teacher to its student `name`.
pub(crate) fn circle_transfer(cfg: &Config, name: &str) -> Result<CircleTransfer> {
    Ok(CircleTransfer::new(cfg.circle.clone(), cfg.teacher_arm()?, cfg.student_arm(name)?, cfg.pool.clone()))
}

pub fn transfer(ctx: &Context, name: &str) -> Result<TransferRecord> {
    let cfg = &ctx.config.config;
    let task = circle_transfer(cfg, name)?;
    let start = Instant::now();
    let device = ctx.device()?.autodiff();
    let teacher = DenseMlp::from_mlp(load_teacher(ctx, &device)?.mlp());
    let pool = task.start_pairs(
        &teacher,
        cfg.transfer.horizon,
        &mut tsl_rng::Rng::seed_from(ctx.seed_for(&format!("pool {name}"))),
    )?;
    let mut pool_seconds = seconds(start);
    let (mut student, mut history) = train_student(
        &task,
        &pool,
        &cfg.transfer,
        &device,
        ctx.seed_for(&format!("tsl {name}")),
        &mut ctx.bars.clone(),
    )?;
    if let Some(phase) = &cfg.steering_training {
        let (training, pool_config) = phase.phase(&cfg.transfer, &cfg.pool);
        let steered = CircleTransfer { pool: pool_config, ..task.clone() };
        let pool_start = Instant::now();
        let pool = steered.start_pairs(
            &teacher,
            training.horizon,
            &mut tsl_rng::Rng::seed_from(ctx.seed_for(&format!("steering pool {name}"))),
        )?;
        pool_seconds += seconds(pool_start);
        let seed = ctx.seed_for(&format!("steering tsl {name}"));
        let (refined, more) =
            refine_student(&steered, &pool, &training, student, &device, seed, &mut ctx.bars.clone())?;
        student = refined;
        history.extend(more);
    }
    let seconds = seconds(start);
    save_student(ctx, &task.student, &student.valid())?;
    let record = TransferRecord {
        student: name.to_string(),
        seconds,
        pool_seconds,
        steps: cfg.transfer.steps,
        horizon: cfg.transfer.horizon,
        steering_phase: cfg.steering_training.as_ref().map(|t| (t.steps, t.horizon)),
        final_loss: history.last().map(|r| r.loss).unwrap_or(f64::NAN),
        loss: history.iter().map(|r| r.loss).collect(),
        distance_ratio: history.iter().map(|r| r.part(DISTANCE_RATIO)).collect(),
    };
    ctx.save_record(&format!("transfer_{name}"), &record)?;
    Ok(record)
}
