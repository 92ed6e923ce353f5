//! `tsl transfer --student NAME` for Tennis: every teacher kind's frozen decoder distilled into
//! the student with the TSL of Eq. 13 (bat tip, bat orientation, action magnitude).
//!
//! Start pairs come from the teacher and the simulation only: the frozen teacher plays
//! `pool.games` whole games, z ~ N(0, 1) held per game, and its visited states (with the next
//! `horizon` steps) become pairs whose student holds its bat as the teacher does (IK), with the
//! same ball. No expert data; the student never plays.

use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::module::Module;
use serde::{Deserialize, Serialize};
use tsl_assist::DecoderAgent;
use tsl_envs::tennis::play_games;
use tsl_models::{Architecture, CheckpointMeta, save_checkpoint};
use tsl_rng::Rng;
use tsl_transfer::{TeacherVisits, TransferTask, tennis_parts, train_student};

use super::tennis_eval::{load_agent, load_teacher_agent};
use super::{Context, seconds};
use crate::tennis_config::TennisRun;

/// What one Tennis transfer measured (`records/transfer_KIND_NAME.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisTransferRecord {
    pub teacher: String,
    pub student: String,
    /// Playing the teacher, building the pairs and training.
    pub seconds: f64,
    pub pool_seconds: f64,
    pub pairs: usize,
    /// Pairs whose bat pose the student could not take (IK residual above the tolerance).
    pub unreachable_pairs: usize,
    pub max_joint_speed: f64,
    pub steps: usize,
    pub horizon: usize,
    pub final_loss: f64,
    /// Per step: the loss and the mean bat-tip distance after the horizon / L.
    pub loss: Vec<f64>,
    pub distance_ratio: Vec<f64>,
}

/// The teacher's visits: `pool.games` whole games, one z ~ N(0, 1) held per game.
fn teacher_visits(ctx: &Context<TennisRun>, agent: &DecoderAgent, horizon: usize, seed: u64) -> Result<TeacherVisits> {
    let cfg = &ctx.config.config;
    let p = &cfg.pool;
    let dof = agent.dof();
    let mut env = cfg.teacher_env(p.games, cfg.tennis.max_steps)?;
    let codes: Vec<f32> = Rng::seed_from(seed).normals_f32(p.games);
    let all: Vec<usize> = (0..p.games).collect();
    let played = play_games(&mut env, seed, &all, |obs| {
        let games = obs.len() / (dof + 5);
        agent.act(&codes[..games], obs)
    });
    let mut visits =
        TeacherVisits { dof, latent_dim: 1, horizon, joints: vec![], balls: vec![], codes: vec![], follows: vec![] };
    for (game, steps) in played.records.iter().enumerate() {
        // The observation before step t + i is the state after step t + i - 1: a game of n
        // recorded steps shows n states, the last one before the game ended.
        for t in (0..steps.len().saturating_sub(horizon)).step_by(p.every) {
            for s in &steps[t..=t + horizon] {
                visits.joints.extend(s.obs[..dof].iter().map(|&v| f64::from(v)));
                visits.balls.extend(s.obs[dof..dof + 4].iter().map(|&v| f64::from(v)));
            }
            visits.codes.push(codes[game]);
            visits.follows.push(t > 0 && p.every == 1);
        }
    }
    Ok(visits)
}

/// Transfers every teacher kind to student `name`; returns the records in teacher order.
pub fn transfer_tennis(ctx: &Context<TennisRun>, name: &str) -> Result<Vec<TennisTransferRecord>> {
    let kinds: Vec<String> = ctx.config.config.teachers.keys().cloned().collect();
    kinds.iter().map(|kind| transfer_one(ctx, kind, name)).collect()
}

fn transfer_one(ctx: &Context<TennisRun>, kind: &str, name: &str) -> Result<TennisTransferRecord> {
    let cfg = &ctx.config.config;
    let task = cfg.transfer_task(name)?;
    let start = Instant::now();
    let device = ctx.device()?.autodiff();
    let (_, teacher) = load_teacher_agent(ctx, kind, &ctx.device()?)?;
    let horizon = cfg.transfer.horizon;
    let visits = teacher_visits(ctx, &teacher, horizon, ctx.seed_for(&format!("tennis visits {kind}")))?;
    let mut rng = Rng::seed_from(ctx.seed_for(&format!("tennis pool {kind} {name}")));
    let pool = task.start_pairs(&visits, horizon, &mut rng)?;
    let pool_seconds = seconds(start);
    let seed = ctx.seed_for(&format!("tennis tsl {kind} {name}"));
    let (student, history) = train_student(&task, &pool, &cfg.transfer, &device, seed, &mut ctx.bars.clone())
        .with_context(|| format!("transferring teacher `{kind}` to student `{name}`"))?;
    let seconds = seconds(start);
    let robot = cfg.student_robot(name)?;
    let meta = CheckpointMeta {
        task: "tennis".into(),
        robot: name.to_string(),
        links: robot.arm.chain.links().to_vec(),
        latent_dim: 1,
        architecture: Architecture::Decoder(student.shape()),
        config_hash: ctx.config.hash.clone(),
        trained_by: format!("tsl from teacher {kind}"),
        weights_file: String::new(),
        weights_hash: String::new(),
    };
    save_checkpoint(&student.valid(), &ctx.dir.tennis_student(kind, name), meta)?;
    let record = TennisTransferRecord {
        teacher: kind.to_string(),
        student: name.to_string(),
        seconds,
        pool_seconds,
        pairs: pool.len(),
        unreachable_pairs: pool.unreachable,
        max_joint_speed: robot.max_joint_speed,
        steps: cfg.transfer.steps,
        horizon,
        final_loss: history.last().map_or(f64::NAN, |r| r.loss),
        loss: history.iter().map(|r| r.loss).collect(),
        distance_ratio: history.iter().map(|r| r.part(tennis_parts::DISTANCE_RATIO)).collect(),
    };
    ctx.save_record(&format!("transfer_{kind}_{name}"), &record)?;
    Ok(record)
}

/// Student `name` of teacher `kind` as a Tennis agent, refusing a checkpoint of another robot.
pub(crate) fn load_student_agent(ctx: &Context<TennisRun>, kind: &str, name: &str) -> Result<DecoderAgent> {
    let robot = ctx.config.config.student_robot(name)?;
    let command = format!("transfer --config {} --student {name}", ctx.config.path.display());
    let path = ctx.dir.tennis_student(kind, name);
    Ok(load_agent(&path, &command, name, robot.arm.chain.links(), &ctx.device()?)?.1)
}
