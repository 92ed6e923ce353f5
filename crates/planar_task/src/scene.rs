//! The live scene of `tsl play` on a planar run: `teacher`, every trained student (`4r`, `3r`)
//! and `random-NAME`, as every arm task's ([`tsl_arm_task::scene`]).

use anyhow::Result;
use tsl_arm_task::scene::{SceneArms, play_setup as arm_play_setup};
use tsl_pipeline::{PlaySetup, SceneRequest};

use crate::live::Planar;
use crate::records::Context;
use crate::settings::PlanarSettings;
use crate::stages::transfer::load_teacher;

/// The scene with `request.agent` in control, and its recording's header.
pub(crate) fn play_setup<C: PlanarSettings>(ctx: &Context<C>, request: SceneRequest) -> Result<PlaySetup> {
    let cfg = ctx.settings();
    let students =
        cfg.students().keys().map(|name| Ok((name.clone(), cfg.student_arm(name)?))).collect::<Result<_>>()?;
    let arms = SceneArms { teacher: cfg.teacher_arm()?, students };
    arm_play_setup(ctx, request, Planar(cfg.region().clone()), arms, |device| load_teacher(ctx, device))
}
