//! The live scene of `tsl play` on a tabletop run: `teacher`, every trained student (`ur5e`,
//! `gen3`) and `random-NAME` (a decoder of the student's shape, initialised as the evaluation's
//! baseline is), with the teacher as a ghost on request.

use anyhow::{Result, anyhow, bail};
use tsl_models::{Decoder, DenseMlp, Expectation, MlpShape, load_decoder};
use tsl_pipeline::{PlaySetup, SceneRequest, require, unknown_agent};

use crate::live::{TabletopAgent, TabletopLive};
use crate::stages::{Run, load_teacher};

/// The scene with `request.agent` in control, and its recording's header.
pub(crate) fn play_setup(run: &Run, request: SceneRequest) -> Result<PlaySetup> {
    let path = &run.ctx.config.path;
    if request.player.is_some() {
        bail!("--player: only Tennis games are saved for the study (use a Tennis config)");
    }
    if request.teacher.is_some() {
        bail!("{}: --teacher: the tabletop task has one teacher", path.display());
    }
    let scene = tabletop_scene(run, request.agent, request.ghost)?;
    Ok(PlaySetup::new(&run.ctx, scene, request.ghost))
}

fn tabletop_scene(run: &Run, agent: &str, ghost: bool) -> Result<TabletopLive> {
    let (ctx, cfg) = (&run.ctx, run.ctx.settings());
    let students: Vec<&String> = run.arms.students.keys().collect();
    let wanted = agent.strip_prefix("random-").unwrap_or(agent);
    if agent != "teacher" && !run.arms.students.contains_key(wanted) {
        return Err(unknown_agent(&ctx.config.path, agent, &students));
    }
    let device = ctx.device()?;
    let teacher_mlp = DenseMlp::from_mlp(load_teacher(run, &device)?.mlp());
    let latent = teacher_mlp.input_dim().saturating_sub(run.arms.teacher.dof());
    let teacher = TabletopAgent::new("teacher", run.arms.teacher.clone(), teacher_mlp).map_err(anyhow::Error::msg)?;
    let mut others = Vec::new();
    for (name, arm) in &run.arms.students {
        let path = ctx.dir.student(name);
        if name == agent {
            require(&path, &format!("transfer --config {} --student {name}", ctx.config.path.display()))?;
        }
        // The evaluation's random baseline has the trained student's shape and this seed.
        let mut shape = MlpShape::new(latent + arm.dof(), &cfg.transfer.hidden, arm.dof());
        if path.exists() {
            let body = arm.body();
            let expect = Expectation { task: Some(&cfg.task), robot: Some(name), links: Some(&body) };
            let (decoder, _) = load_decoder(&path, &expect, &device)?;
            shape = decoder.shape();
            let mlp = DenseMlp::from_mlp(decoder.mlp());
            others.push(TabletopAgent::new(name, arm.clone(), mlp).map_err(anyhow::Error::msg)?);
        }
        let seed = ctx.seed_for(&format!("random init {name}"));
        let random = tsl_models::seeded(&device, seed, |device| Decoder::new(&shape, device));
        let mlp = DenseMlp::from_mlp(random.mlp());
        others.push(TabletopAgent::new(&format!("random-{name}"), arm.clone(), mlp).map_err(anyhow::Error::msg)?);
    }
    TabletopLive::new(cfg.region.clone(), teacher, others, agent, ghost, ctx.seed_for("play"))
        .map_err(|e| anyhow!("{}: {e}", ctx.config.path.display()))
}
