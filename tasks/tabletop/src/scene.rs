//! The live scene of `tsl play` on a tabletop run: `teacher`, every trained student (`ur5e`,
//! `gen3`) and `random-NAME`, as every arm task's ([`tsl_arm_task::scene`]).

use anyhow::Result;
use tsl_arm_task::scene::{SceneArms, play_setup as arm_play_setup};
use tsl_pipeline::{PlaySetup, SceneRequest};

use crate::stages::{Run, load_teacher};

/// The scene with `request.agent` in control, and its recording's header.
pub(crate) fn play_setup(run: &Run, request: SceneRequest) -> Result<PlaySetup> {
    let students = run.arms.students.iter().map(|(name, arm)| (name.clone(), arm.clone())).collect();
    let arms = SceneArms { teacher: run.arms.teacher.clone(), students };
    arm_play_setup(&run.ctx, request, run.ctx.settings().region.clone(), arms, |device| load_teacher(run, device))
}
