//! The live scenes of `tsl play`, built from a run's trained models: the agents one can steer
//! and switch between, under the names the evaluation gives them. No terminal code here.
//!
//! - Circle: `teacher`, every trained student (`4r`, `3r`) and `random-NAME` (a decoder of the
//!   student's shape, initialised as the evaluation's baseline is).
//! - Tennis: one teacher kind's decoder (`teacher aim`), its trained students
//!   (`student aim/3r`) and `random init NAME`, each in a one-game simulation of its own arm.

use anyhow::{Result, anyhow, bail};
use tsl_assist::{
    CircleAgent, CircleLive, DecoderAgent, LiveScene, SESSION_FORMAT, SessionHeader, TennisLive, TennisSeat,
};
use tsl_models::{Decoder, DenseMlp, Expectation, MlpShape, load_decoder};

use crate::stages::tennis_eval::{load_teacher_agent, random_student_agent};
use crate::stages::tennis_transfer::load_student_agent;
use crate::stages::transfer::{load_teacher, require};
use crate::stages::{Context, agent_name, random_student_name, student_name};
use crate::task::TaskRun;
use crate::tennis_config::TennisRun;

/// A scene ready to play, and the header its recording carries.
pub struct PlaySetup {
    pub scene: LiveScene,
    pub header: SessionHeader,
}

impl TaskRun {
    /// The scene with `agent` in control: `teacher`, a student's name, or `random-NAME`;
    /// `ghost` draws the teacher beside it (Circle); `teacher_kind` picks the Tennis teacher
    /// (default: the config's first).
    pub fn live_scene(&self, agent: &str, ghost: bool, teacher_kind: Option<&str>) -> Result<PlaySetup> {
        let (scene, hash, seed) = match self {
            Self::Circle(ctx) => {
                if teacher_kind.is_some() {
                    bail!("{}: --teacher: the Circle task has one teacher", ctx.config.path.display());
                }
                (LiveScene::Circle(circle_scene(ctx, agent, ghost)?), &ctx.config.hash, ctx.seed_for("play"))
            }
            Self::Tennis(ctx) => {
                if ghost {
                    bail!("{}: --ghost: only the Circle scene draws a ghost", ctx.config.path.display());
                }
                (LiveScene::Tennis(tennis_scene(ctx, agent, teacher_kind)?), &ctx.config.hash, ctx.seed_for("play"))
            }
        };
        let header = SessionHeader {
            tsl_play: SESSION_FORMAT,
            task: scene.task().to_string(),
            config_hash: hash.clone(),
            seed,
            agent: scene.agent().to_string(),
            ghost,
        };
        Ok(PlaySetup { scene, header })
    }
}

impl TaskRun {
    /// Saves the Tennis games that ended in `scene` as `player`'s (`people/NAME.json`).
    pub fn save_played(&self, player: &str, scene: &LiveScene, driver: &str) -> Result<std::path::PathBuf> {
        match (self, scene) {
            (Self::Tennis(ctx), LiveScene::Tennis(t)) => crate::people::save_games(ctx, player, t.finished(), driver),
            _ => bail!("--player: only Tennis games are saved for the study (use a Tennis config)"),
        }
    }
}

fn unknown_agent(path: &std::path::Path, agent: &str, students: Vec<&String>) -> anyhow::Error {
    let names: Vec<String> = students.iter().flat_map(|s| [s.to_string(), format!("random-{s}")]).collect();
    anyhow!("{}: --agent {agent}: not an agent of this config (it has teacher, {})", path.display(), names.join(", "))
}

fn circle_scene(ctx: &Context, agent: &str, ghost: bool) -> Result<CircleLive> {
    let cfg = &ctx.config.config;
    let students: Vec<&String> = cfg.students.keys().collect();
    let wanted = agent.strip_prefix("random-").unwrap_or(agent);
    if agent != "teacher" && !cfg.students.contains_key(wanted) {
        return Err(unknown_agent(&ctx.config.path, agent, students));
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

fn tennis_scene(ctx: &Context<TennisRun>, agent: &str, teacher_kind: Option<&str>) -> Result<TennisLive> {
    let cfg = &ctx.config.config;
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
        _ => return Err(unknown_agent(path, agent, students)),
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
