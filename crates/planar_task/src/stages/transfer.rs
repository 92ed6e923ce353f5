//! `tsl transfer --student NAME`: distil the frozen teacher decoder into a student with the TSL.

use std::time::Instant;

use anyhow::Result;
use burn::module::Module;
use tsl_arm_task::transfer::train_phases;
use tsl_arm_task::vae::save_student;
use tsl_models::{Decoder, DenseMlp};

use super::seconds;
use crate::records::{Context, TransferCurves, TransferRecord};
use crate::settings::PlanarSettings;
use crate::transfer::{DISTANCE_RATIO, PlanarTransfer};

/// Loads the teacher's decoder, refusing a checkpoint of another robot or task.
pub(crate) fn load_teacher<C: PlanarSettings>(ctx: &Context<C>, device: &burn::tensor::Device) -> Result<Decoder> {
    tsl_arm_task::vae::load_teacher(ctx, &ctx.settings().teacher_arm()?, device)
}

/// The planar transfer from the config's teacher to its student `name`.
pub(crate) fn planar_transfer<C: PlanarSettings>(cfg: &C, name: &str) -> Result<PlanarTransfer<C::Region>> {
    Ok(PlanarTransfer::new(cfg.region().clone(), cfg.teacher_arm()?, cfg.student_arm(name)?, cfg.pool().clone()))
}

pub fn transfer<C: PlanarSettings>(ctx: &Context<C>, name: &str) -> Result<TransferRecord> {
    let cfg = ctx.settings();
    let task = planar_transfer(cfg, name)?;
    let start = Instant::now();
    let device = ctx.device()?.autodiff();
    let teacher = DenseMlp::from_mlp(load_teacher(ctx, &device)?.mlp());
    let steering = cfg.steering_training();
    let trained = train_phases(ctx, &task, &teacher, cfg.transfer(), steering, &device)?;
    let seconds = seconds(start);
    save_student(ctx, &task.student, &trained.student.valid())?;
    let curves = TransferCurves { distance_ratio: trained.history.iter().map(|r| r.part(DISTANCE_RATIO)).collect() };
    let phase = steering.map(|t| (t.steps, t.horizon));
    let times = (seconds, trained.pool_seconds);
    let record = TransferRecord::new(name, times, cfg.transfer(), phase, &trained.history, curves);
    ctx.save_record(&format!("transfer_{name}"), &record)?;
    Ok(record)
}
