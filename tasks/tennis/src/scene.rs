//! The live scene of `tsl play` on a Tennis run: one teacher kind's decoder (`teacher aim`), its
//! trained students (`student aim/3r`) and `random init NAME`, each in a one-game simulation of
//! its own arm, under the names the evaluation gives them.

use anyhow::{Result, anyhow, bail};
use tsl_pipeline::{PlaySetup, SceneRequest, unknown_agent};

use crate::agents::{load_student_agent, load_teacher_agent, random_student_agent};
use crate::assistive::agent::DecoderAgent;
use crate::live::{TennisLive, TennisSeat};
use crate::paths::TennisPaths;
use crate::records::{Context, agent_name, random_student_name, student_name};

/// The scene with `request.agent` in control, and its recording's header.
pub(crate) fn play_setup(ctx: &Context, request: SceneRequest) -> Result<PlaySetup> {
    if let Some(player) = request.player {
        crate::people::check_player(player)?;
    }
    if request.ghost {
        bail!("{}: --ghost: only the Circle scene draws a ghost", ctx.config.path.display());
    }
    let scene = tennis_scene(ctx, request.agent, request.teacher)?;
    Ok(PlaySetup::new(ctx, scene, false))
}

fn tennis_scene(ctx: &Context, agent: &str, teacher_kind: Option<&str>) -> Result<TennisLive> {
    let cfg = ctx.settings();
    let path = &ctx.config.path;
    let kind = match teacher_kind {
        Some(k) if cfg.teachers.contains_key(k) => k.to_string(),
        Some(k) => {
            let kinds: Vec<&str> = cfg.teachers.keys().map(String::as_str).collect();
            bail!("{}: --teacher {k}: no such teacher kind (the config has {})", path.display(), kinds.join(", "))
        }
        None => cfg.teachers.keys().next().cloned().ok_or_else(|| anyhow!("{}: [teachers]: none", path.display()))?,
    };
    let students: Vec<&String> = cfg.students.keys().collect();
    let first = match agent.strip_prefix("random-") {
        _ if agent == "teacher" => agent_name(&kind),
        Some(name) if cfg.students.contains_key(name) => random_student_name(name),
        None if cfg.students.contains_key(agent) => student_name(&kind, agent),
        _ => return Err(unknown_agent(path, agent, &students)),
    };
    let device = ctx.device()?;
    let max_steps = cfg.tennis.max_steps;
    let seat = |name: String, agent: DecoderAgent, env| TennisSeat::new(&name, agent, env).map_err(anyhow::Error::msg);
    let (_, teacher) = load_teacher_agent(ctx, &kind, &device)?;
    let mut seats = vec![seat(agent_name(&kind), teacher, cfg.teacher_env(1, max_steps)?)?];
    for name in cfg.students.keys() {
        if name == agent || ctx.dir.tennis_student(&kind, name).exists() {
            let env = cfg.student_env(name, 1, max_steps)?.0;
            seats.push(seat(student_name(&kind, name), load_student_agent(ctx, &kind, name)?, env)?);
        }
        let env = cfg.student_env(name, 1, max_steps)?.0;
        seats.push(seat(random_student_name(name), random_student_agent(ctx, name, &device)?, env)?);
    }
    TennisLive::new(seats, &first, ctx.seed_for("play")).map_err(|e| anyhow!("{}: {e}", path.display()))
}
