//! The live scene of `tsl play` on a Circle run: `teacher`, every trained student (`4r`, `3r`)
//! and `random-NAME` (a decoder of the student's shape, initialised as the evaluation's baseline
//! is), with the teacher as a ghost on request.

use anyhow::{Result, anyhow, bail};
use tsl_models::{Decoder, DenseMlp, Expectation, MlpShape, load_decoder};
use tsl_pipeline::{PlaySetup, SceneRequest, require, unknown_agent};

use crate::live::{CircleAgent, CircleLive};
use crate::records::Context;
use crate::stages::transfer::load_teacher;

/// The scene with `request.agent` in control, and its recording's header.
pub(crate) fn play_setup(ctx: &Context, request: SceneRequest) -> Result<PlaySetup> {
    if request.player.is_some() {
        bail!("--player: only Tennis games are saved for the study (use a Tennis config)");
    }
    if request.teacher.is_some() {
        bail!("{}: --teacher: the Circle task has one teacher", ctx.config.path.display());
    }
    let scene = circle_scene(ctx, request.agent, request.ghost)?;
    Ok(PlaySetup::new(ctx, scene, request.ghost))
}

fn circle_scene(ctx: &Context, agent: &str, ghost: bool) -> Result<CircleLive> {
    let cfg = ctx.settings();
    let students: Vec<&String> = cfg.students.keys().collect();
    let wanted = agent.strip_prefix("random-").unwrap_or(agent);
    if agent != "teacher" && !cfg.students.contains_key(wanted) {
        return Err(unknown_agent(&ctx.config.path, agent, &students));
    }
    let device = ctx.device()?;
    let teacher_decoder = load_teacher(ctx, &device)?;
    let teacher_mlp = DenseMlp::from_mlp(teacher_decoder.mlp());
    let latent = teacher_mlp.input_dim() - cfg.teacher.links.len();
    let teacher = CircleAgent::new("teacher", cfg.teacher_arm()?, teacher_mlp).map_err(anyhow::Error::msg)?;
    let mut others = Vec::new();
    for name in cfg.students.keys() {
        let arm = cfg.student_arm(name)?;
        let path = ctx.dir.student(name);
        if name == agent {
            require(&path, &format!("transfer --config {} --student {name}", ctx.config.path.display()))?;
        }
        if path.exists() {
            let expect = Expectation { task: Some(&cfg.task), robot: Some(name), links: Some(arm.chain.links()) };
            let (decoder, _) = load_decoder(&path, &expect, &device)?;
            others.push(
                CircleAgent::new(name, arm.clone(), DenseMlp::from_mlp(decoder.mlp())).map_err(anyhow::Error::msg)?,
            );
        }
        // The evaluation's random baseline: the same seed, the same shape.
        device.seed(ctx.seed_for(&format!("random init {name}")));
        let random = Decoder::new(&MlpShape::new(latent + arm.dof(), &cfg.transfer.hidden, arm.dof()), &device);
        others.push(
            CircleAgent::new(&format!("random-{name}"), arm, DenseMlp::from_mlp(random.mlp()))
                .map_err(anyhow::Error::msg)?,
        );
    }
    CircleLive::new(cfg.circle.clone(), teacher, others, agent, ghost, ctx.seed_for("play"))
        .map_err(|e| anyhow!("{}: {e}", ctx.config.path.display()))
}
