//! The IK expert's dataset and the conditional VAEs trained on it: the teacher's (Sect. 4.1) and,
//! for the comparison of Sect. 6.3, a student robot's own.

use std::time::Instant;

use anyhow::Result;
use tsl_arm_task::vae::{direct_vae as direct_vae_of, train_teacher as train_teacher_of};
use tsl_envs::{Arm, Dataset};

use super::seconds;
use crate::records::{Context, ExpertRecord, VaeRecord};
use crate::settings::PlanarSettings;

fn make_dataset<C: PlanarSettings>(ctx: &Context<C>, arm: &Arm) -> Result<Dataset> {
    let cfg = ctx.settings();
    let bar = ctx.bars.task(&format!("expert {}", arm.name), 1);
    let data = cfg.expert_dataset(arm, ctx.seed_for(&format!("expert {}", arm.name)), &ctx.config.hash)?;
    bar.finish_and_clear();
    Ok(data)
}

/// `tsl gen-expert`: the teacher's IK expert dataset.
pub fn gen_expert<C: PlanarSettings>(ctx: &Context<C>) -> Result<ExpertRecord> {
    let arm = ctx.settings().teacher_arm()?;
    let start = Instant::now();
    let data = make_dataset(ctx, &arm)?;
    data.save(&ctx.dir.dataset(&arm.name))?;
    let record = ExpertRecord { robot: arm.name.clone(), samples: data.len(), seconds: seconds(start) };
    ctx.save_record("expert", &record)?;
    Ok(record)
}

/// `tsl train-teacher`: the teacher VAE on the expert dataset.
pub fn train_teacher<C: PlanarSettings>(ctx: &Context<C>) -> Result<VaeRecord> {
    train_teacher_of(ctx, &ctx.settings().teacher_arm()?)
}

/// The "no transfer" route for student `name`: its own IK expert data and its own VAE, timed
/// together (the expert generation is cheap for IK, but it is part of the route).
pub fn direct_vae<C: PlanarSettings>(ctx: &Context<C>, name: &str) -> Result<VaeRecord> {
    let arm = ctx.settings().student_arm(name)?;
    direct_vae_of(ctx, &arm, || make_dataset(ctx, &arm))
}
