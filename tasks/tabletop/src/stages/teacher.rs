//! The IK expert's dataset and the conditional VAEs trained on it: the teacher's (Sect. 4.1) and,
//! for the comparison of Sect. 6.3, a student arm's own.

use std::time::Instant;

use anyhow::Result;
use tsl_arm_task::vae::{direct_vae as direct_vae_of, train_teacher as train_teacher_of};
use tsl_envs::Dataset;

use super::seconds;
use crate::arm::SpatialArm;
use crate::records::{ExpertRecord, Run, VaeRecord};

fn make_dataset(run: &Run, arm: &SpatialArm) -> Result<(Dataset, usize)> {
    let (ctx, cfg) = (&run.ctx, run.ctx.settings());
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

/// `tsl train-teacher`: the teacher VAE on the expert dataset.
pub fn train_teacher(run: &Run) -> Result<VaeRecord> {
    train_teacher_of(&run.ctx, &run.arms.teacher)
}

/// The "no transfer" route for student `name`: its own IK expert data and its own VAE, timed
/// together.
pub fn direct_vae(run: &Run, name: &str) -> Result<VaeRecord> {
    let arm = run.arms.student(name)?;
    direct_vae_of(&run.ctx, arm, || Ok(make_dataset(run, arm)?.0))
}
