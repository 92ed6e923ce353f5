//! `tsl train-expert`: the Tennis task's RL expert, a PPO policy for the 4R teacher (Sect. 6.2).
//! Checkpoints land in `expert/policy.json` every few updates; a run that stopped resumes from
//! its last checkpoint when started again with the same training settings. With
//! `[expert_training.selection]` the stage trains several runs and keeps the best policy of the
//! best run ([`runs`]).

mod runs;

use std::path::Path;

use anyhow::{Context as _, Result, bail};
use serde::{Deserialize, Serialize};
use tsl_envs::VecEnv;
use tsl_ppo::{Agent, Ppo, PpoCheckpointMeta, load_policy};

pub use runs::ExpertRun;

use crate::paths::TennisPaths;
use crate::records::Context;
use tsl_pipeline::seconds;

/// What `train-expert` measured (also in `records/expert_training.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExpertTrainingRecord {
    pub robot: String,
    pub env_steps: usize,
    pub updates: usize,
    /// Wall-clock training seconds, summed over resumed sessions.
    pub train_s: f64,
    pub env_steps_per_s: f64,
    /// Mean training return (paper reward plus the training-only hit bonus, games cut at
    /// `episode_steps`) and length of the last 100 training games.
    pub final_training_return: Option<f64>,
    pub final_training_length: Option<f64>,
    /// With a selection: every run, and the index of the one whose best policy is the expert
    /// (`env_steps`, `updates` and `train_s` above are that policy's).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub runs: Vec<ExpertRun>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kept_run: Option<usize>,
    /// Wall-clock seconds of this call of the stage.
    #[serde(default)]
    pub stage_s: f64,
}

/// The fingerprint of what shapes the policy: the task, the body and the training settings.
/// Left out, so that changing them keeps a checkpoint usable: the evaluation and dataset
/// settings, the training budget (a larger `total_env_steps` resumes and trains on; the
/// learning-rate annealing then follows the new total), the checkpoint interval and the threads of
/// a minibatch step (they change only the order of sums).
pub fn training_label(ctx: &Context) -> Result<String> {
    let c = ctx.settings();
    let mut training = c.expert_training.clone();
    training.ppo = training.ppo.policy_shaping();
    let what = serde_json::to_string(&(&c.tennis, &c.teacher, &training, ctx.seed))?;
    Ok(format!("tennis/{}/{}", c.teacher.robot, tsl_artifacts::content_hash(what.as_bytes())))
}

/// Trains (or resumes training of) the expert; `restart` ignores an existing checkpoint.
pub fn train_expert(ctx: &Context, restart: bool) -> Result<ExpertTrainingRecord> {
    let start = std::time::Instant::now();
    let label = training_label(ctx)?;
    let (runs, kept_run) = match &ctx.settings().expert_training.selection {
        Some(selection) => {
            let (runs, kept) = runs::train_runs(ctx, selection, &label, restart)?;
            (runs, Some(kept))
        }
        None => {
            train_one(ctx, &label, restart)?;
            (Vec::new(), None)
        }
    };
    let (_, meta) = load_policy(&ctx.dir.expert_policy(), &ctx.device()?)?;
    let last = meta.history.last();
    let record = ExpertTrainingRecord {
        robot: ctx.settings().teacher.robot.clone(),
        env_steps: meta.env_steps,
        updates: meta.updates,
        train_s: meta.train_seconds,
        env_steps_per_s: meta.env_steps as f64 / meta.train_seconds.max(1e-9),
        final_training_return: last.and_then(|r| r.mean_return),
        final_training_length: last.and_then(|r| r.mean_length),
        runs,
        kept_run,
        stage_s: seconds(start),
    };
    ctx.save_record("expert_training", &record)?;
    Ok(record)
}

/// One run trained into `expert/policy.json`, its last policy the expert.
fn train_one(ctx: &Context, label: &str, restart: bool) -> Result<()> {
    let cfg = ctx.settings();
    let training = &cfg.expert_training;
    let mut env = cfg.teacher_env(training.num_envs, training.episode_steps)?;
    let path = ctx.dir.expert_policy();
    let mut ppo = open_learner(ctx, &path, label, restart, ctx.seed_for("expert ppo"))?;
    let mut bars = ctx.bars.clone();
    ppo.train(&mut env, Some(&path), &mut bars).with_context(|| format!("training the expert ({})", path.display()))?;
    Ok(())
}

/// The learner of the checkpoint at `path`, resumed (checked against `label`, its budget the
/// config's), or new with PPO seed `seed` when there is none or `restart`.
fn open_learner(ctx: &Context, path: &Path, label: &str, restart: bool, seed: u64) -> Result<Ppo> {
    let training = &ctx.settings().expert_training;
    let device = ctx.device()?.autodiff();
    if !restart && path.exists() {
        let mut ppo = Ppo::resume(path, &device).with_context(|| format!("{}: cannot resume", path.display()))?;
        if ppo.label != label {
            bail!(
                "{}: field `label`: the checkpoint was trained with other settings ({} vs {label}); \
                 pass --restart to train anew",
                path.display(),
                ppo.label
            );
        }
        ppo.config.total_env_steps = training.ppo.total_env_steps;
        ppo.config.checkpoint_every = training.ppo.checkpoint_every;
        ctx.bars.note(&format!("resuming {} at {} env steps", path.display(), ppo.env_steps));
        return Ok(ppo);
    }
    let env = ctx.settings().teacher_env(1, training.episode_steps)?;
    let config = tsl_ppo::PpoConfig { seed, ..training.ppo.clone() };
    let mut ppo = Ppo::new(config, env.obs_dim(), env.action_dim(), training.num_envs, &device);
    // Burn draws a parameter when it is first read, from the device's one random stream: draw
    // them now, so that runs started one after the other never draw on two threads at once.
    let _ = ppo.policy().dense();
    ppo.label = label.to_string();
    Ok(ppo)
}

/// The trained expert, checked against the run's teacher and training settings.
pub fn load_expert(ctx: &Context) -> Result<(Agent, PpoCheckpointMeta)> {
    let path = ctx.dir.expert_policy();
    if !path.exists() {
        bail!(
            "{}: no expert policy; run `tsl train-expert --config {}` first",
            path.display(),
            ctx.config.path.display()
        );
    }
    let device = ctx.device()?;
    let (policy, meta) = load_policy(&path, &device).with_context(|| format!("{}", path.display()))?;
    check_expert(&path, &meta, &training_label(ctx)?, ctx.settings().teacher.links.len())?;
    let agent = Agent { policy: policy.dense(), obs_norm: meta.obs_norm.clone(), obs_clip: meta.config.obs_clip };
    Ok((agent, meta))
}

fn check_expert(path: &Path, meta: &PpoCheckpointMeta, label: &str, dof: usize) -> Result<()> {
    tsl_artifacts::check_field(path, "action_dim", &meta.action_dim, &dof)?;
    tsl_artifacts::check_field(path, "obs_dim", &meta.obs_dim, &(dof + 5))?;
    tsl_artifacts::check_field(path, "label", &meta.label.as_str(), &label)?;
    Ok(())
}
