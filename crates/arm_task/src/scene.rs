//! The live scene of `tsl play` on an arm task's run: `teacher`, every trained student and
//! `random-NAME` (a decoder of the student's shape, initialised as the evaluation's baseline is,
//! [`crate::vae::random_init`]), with the teacher as a ghost on request.

use anyhow::{Result, anyhow, bail};
use burn::tensor::Device;
use tsl_models::{Decoder, DenseMlp, MlpShape};
use tsl_pipeline::{Context, PlaySetup, SceneRequest, require, unknown_agent};

use crate::live::{ArmAgent, ArmLive, LiveArmTask};
use crate::settings::{ArmBody, ArmSettings};
use crate::vae::{load_arm_decoder, random_init};

/// The arms a scene is made of: the teacher's, and each student's by name in the config's order.
pub struct SceneArms<A> {
    pub teacher: A,
    pub students: Vec<(String, A)>,
}

/// The scene of `task` on run `ctx` with `request.agent` in control, and its recording's header.
/// `load_teacher` gives the teacher's decoder, asked for once the agent is known to the config.
pub fn play_setup<C: ArmSettings, T: LiveArmTask>(
    ctx: &Context<C>,
    request: SceneRequest,
    task: T,
    arms: SceneArms<T::Arm>,
    load_teacher: impl FnOnce(&Device) -> Result<Decoder>,
) -> Result<PlaySetup> {
    let path = &ctx.config.path;
    if request.player.is_some() {
        bail!("--player: only Tennis games are saved for the study (use a Tennis config)");
    }
    if request.teacher.is_some() {
        bail!("{}: --teacher: the {} task has one teacher", path.display(), T::NAME);
    }
    let (agent, ghost) = (request.agent, request.ghost);
    let wanted = agent.strip_prefix("random-").unwrap_or(agent);
    if agent != "teacher" && !arms.students.iter().any(|(name, _)| name == wanted) {
        let names: Vec<&String> = arms.students.iter().map(|(name, _)| name).collect();
        return Err(unknown_agent(path, agent, &names));
    }
    let device = ctx.device()?;
    let teacher_mlp = DenseMlp::from_mlp(load_teacher(&device)?.mlp());
    let latent = teacher_mlp.input_dim().saturating_sub(arms.teacher.dof());
    let teacher = ArmAgent::new("teacher", arms.teacher, teacher_mlp).map_err(anyhow::Error::msg)?;
    let mut others = Vec::new();
    for (name, arm) in arms.students {
        let student = ctx.dir.student(&name);
        if name == agent {
            require(&student, &format!("transfer --config {} --student {name}", path.display()))?;
        }
        // The evaluation's random baseline has the trained student's shape.
        let mut shape = MlpShape::new(latent + arm.dof(), &ctx.settings().transfer().hidden, arm.dof());
        if student.exists() {
            let decoder = load_arm_decoder(ctx, &student, &arm, &device)?;
            shape = decoder.shape();
            let mlp = DenseMlp::from_mlp(decoder.mlp());
            others.push(ArmAgent::new(&name, arm.clone(), mlp).map_err(anyhow::Error::msg)?);
        }
        let mlp = DenseMlp::from_mlp(random_init(ctx, &arm, &shape, &device).mlp());
        others.push(ArmAgent::new(&format!("random-{name}"), arm, mlp).map_err(anyhow::Error::msg)?);
    }
    let scene = ArmLive::new(task, teacher, others, agent, ghost, ctx.seed_for("play"))
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok(PlaySetup::new(ctx, scene, ghost))
}
