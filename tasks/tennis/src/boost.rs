//! `tsl boost --student NAME` (beyond the paper, the "boost" of cross-robot transfer work such as
//! CRoKoDiLe): PPO on a Tennis student robot whose actor starts as the TSL student decoder,
//! against PPO from scratch on the same robot with the same settings and seeds.
//!
//! The actor is the decoder itself, not a fit of it. The decoder reads (z, joints, ball); the
//! policy reads the normalised observation (joints, ball, target). The person's z is replaced by
//! what the expert sees, the target height, through the `aim` teacher's own z mapping
//! (z = (target - mean) / std of its training impacts, `records/teacher_KIND.json`), and the
//! observation normaliser's statistics are folded in, so the decoder's first layer becomes the
//! actor's exactly ([`tsl_models::compose_affine_input`]). The normaliser's statistics come from
//! `calibration_steps` steps of every game played by the decoder itself before PPO starts (they
//! count in the run's env steps) and are then held (`freeze_obs_norm`): updated as PPO usually
//! does, they changed the copied actor's function outside PPO's clipped steps, and the 5R of
//! `aim` fell from 32.1 contacts per game to 0.0 within 8 critic-only updates. The first
//! `critic_warmup_updates` updates train the critic alone, so the first policy updates are judged
//! by a value function of the copied behaviour rather than a random one.
//!
//! Every `eval_every` updates both kinds of run play `eval_games` whole 30 s games on the same
//! serves (deterministic means, the paper's reward): the learning curves of the report.
//! Checkpoints and curves land in `OUT/boost/NAME/MODE-SEED/`; a stopped run resumes.

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use tsl_envs::VecEnv;
use tsl_models::{DenseMlp, LayerWeights, Mlp, compose_affine_input};
use tsl_ppo::{Agent, Ppo, RunningNorm};

use crate::agents::load_agent;
use crate::config::BoostConfig;
use crate::env::{TennisEnv, play_games};
use crate::expert::evaluation::ExpertReport;
use crate::paths::TennisPaths;
use crate::records::Context;
use crate::records::{BoostRecord, BoostRun, CurvePoint};

const MODES: [&str; 2] = ["boost", "scratch"];

/// Runs every seed of boost and scratch for `student` and writes `records/boost_NAME.json`.
pub fn boost(ctx: &Context, student: &str) -> Result<BoostRecord> {
    let cfg = ctx.settings();
    let Some(b) = &cfg.boost else { bail!("{}: no [boost] table", ctx.config.path.display()) };
    cfg.student_robot(student)?;
    let expert_path = ctx.dir.expert_report();
    let expert: ExpertReport = tsl_artifacts::read_json(&expert_path)
        .with_context(|| format!("run `tsl eval --expert --config {}` first", ctx.config.path.display()))?;
    let controller = Controller::load(ctx, b, student)?;
    let mut runs = Vec::new();
    for index in 0..b.seeds {
        let seed = ctx.seed_for(&format!("boost {student} {index}"));
        for mode in MODES {
            let from = (mode == "boost").then_some(&controller);
            runs.push(run_one(ctx, b, student, index, seed, from, expert.mean_bounces)?);
        }
    }
    let record = BoostRecord {
        student: student.to_string(),
        teacher: b.teacher.clone(),
        budget_env_steps: b.env_steps,
        expert_mean_bounces: expert.mean_bounces,
        runs,
    };
    ctx.save_record(&format!("boost_{student}"), &record)?;
    Ok(record)
}

/// The TSL student decoder and the teacher's z mapping, with what names them in a run's label.
struct Controller {
    layers: Vec<LayerWeights>,
    dense: DenseMlp,
    /// z = (target - mean) / std.
    aim_mean: f64,
    aim_std: f64,
    /// Hash of the student's sidecar: a retrained student starts the boost runs anew.
    identity: String,
}

impl Controller {
    fn load(ctx: &Context, b: &BoostConfig, student: &str) -> Result<Self> {
        let cfg = ctx.settings();
        let record = crate::teachers::teacher_records(ctx)?
            .remove(&b.teacher)
            .with_context(|| format!("[boost] `teacher`: no teacher `{}` in the run", b.teacher))?;
        let Some(aim) = record.aim_scale else {
            bail!("[boost] `teacher`: `{}` is not an aim teacher (its z is not a target height)", b.teacher)
        };
        let robot = cfg.student_robot(student)?;
        let path = ctx.dir.tennis_student(&b.teacher, student);
        let command = format!("transfer --config {} --student {student}", ctx.config.path.display());
        let (decoder, agent) = load_agent(&path, &command, student, robot.arm.chain.links(), &ctx.device()?)?;
        if agent.latent_dim() != 1 {
            bail!(
                "{}: field `architecture`: boost needs a 1-D z, the decoder has {}",
                path.display(),
                agent.latent_dim()
            );
        }
        let identity = tsl_artifacts::content_hash(&std::fs::read(&path)?);
        Ok(Self {
            layers: decoder.mlp().export(),
            dense: DenseMlp::from_mlp(decoder.mlp()),
            aim_mean: aim.mean,
            aim_std: aim.std,
            identity,
        })
    }

    /// Actions of the decoder for raw observations, z from each game's target.
    fn act(&self, obs: &[f32], od: usize) -> Vec<f32> {
        let input: Vec<f32> = obs
            .chunks_exact(od)
            .flat_map(|row| {
                let z = ((f64::from(row[od - 1]) - self.aim_mean) / self.aim_std) as f32;
                std::iter::once(z).chain(row[..od - 1].iter().copied())
            })
            .collect();
        self.dense.forward(&input)
    }

    /// The actor on observations normalised by `norm`: the decoder with z from the target,
    /// exactly (within the normaliser's clip).
    fn actor(&self, norm: &RunningNorm, device: &burn::tensor::Device) -> Result<Mlp> {
        let od = norm.dim();
        let scale = norm.scales();
        // Decoder input u = A x_n + c, x_n the normalised observation.
        let (mut a, mut c) = (vec![0.0; od * od], vec![0.0; od]);
        a[od - 1] = scale[od - 1] / self.aim_std;
        c[0] = (norm.mean[od - 1] - self.aim_mean) / self.aim_std;
        for j in 0..od - 1 {
            a[(1 + j) * od + j] = scale[j];
            c[1 + j] = norm.mean[j];
        }
        let layers = compose_affine_input(&self.layers, &a, &c, od).map_err(anyhow::Error::msg)?;
        Mlp::from_layers(&layers, device).map_err(anyhow::Error::msg)
    }
}

/// The folder of one run.
fn run_dir(ctx: &Context, student: &str, mode: &str, index: usize) -> PathBuf {
    ctx.dir.root().join("boost").join(student).join(format!("{mode}-{index}"))
}

/// Trains one run to its budget (or resumes it), with a curve point every `eval_every` updates.
fn run_one(
    ctx: &Context,
    b: &BoostConfig,
    student: &str,
    index: usize,
    seed: u64,
    from: Option<&Controller>,
    expert_bounces: f64,
) -> Result<BoostRun> {
    let cfg = ctx.settings();
    let mode = if from.is_some() { "boost" } else { "scratch" };
    let dir = run_dir(ctx, student, mode, index);
    let policy_path = dir.join("policy.json");
    let training = &cfg.expert_training;
    let (mut env, _) = cfg.student_env(student, training.num_envs, training.episode_steps)?;
    let (n, od) = (env.num_envs(), env.obs_dim());
    let calibration = if from.is_some() { b.calibration_steps * n } else { 0 };
    let mut config = training.ppo.clone();
    config.seed = seed;
    config.total_env_steps = b.env_steps.saturating_sub(calibration);
    if from.is_some() {
        config.init_log_std = b.init_log_std;
        config.critic_warmup_updates = b.critic_warmup_updates;
        config.freeze_obs_norm = true;
    }
    let label = run_label(ctx, b, student, mode, seed, from)?;
    let device = ctx.device()?.autodiff();
    let resumed = policy_path.exists();
    let mut ppo = if resumed {
        let ppo =
            Ppo::resume(&policy_path, &device).with_context(|| format!("{}: cannot resume", policy_path.display()))?;
        tsl_artifacts::check_field(&policy_path, "label", &ppo.label.as_str(), &label.as_str())
            .context("the run was trained with other settings; delete its folder to train anew")?;
        ppo
    } else {
        std::fs::create_dir_all(&dir)?;
        let mut ppo = match from {
            Some(controller) => {
                let norm = calibrate(controller, &mut env, b.calibration_steps, ctx.seed_for("boost calibration"));
                let actor = controller.actor(&norm, &device)?;
                // The copied actor keeps the decoder's widths; the critic has the expert's.
                let widths = actor.shape().0;
                let hidden = widths[1..widths.len() - 1].to_vec();
                config.actor_hidden = (hidden != config.hidden).then_some(hidden);
                let mut ppo = Ppo::from_actor(config, actor, Some(norm), n, &device);
                ppo.env_steps = calibration;
                ppo
            }
            None => Ppo::new(config, od, env.action_dim(), n, &device),
        };
        ppo.label = label;
        ppo
    };
    let curve = train_measured(ctx, b, student, (mode, index), &mut ppo, &mut env, resumed)?;
    let first_at = |goal: f64| curve.iter().find(|p| p.mean_bounces >= goal).map(|p| p.env_steps);
    Ok(BoostRun {
        mode: mode.to_string(),
        seed,
        steps_to_10: first_at(10.0),
        steps_to_expert: first_at(expert_bounces),
        train_s: ppo.train_seconds,
        curve,
    })
}

/// Trains `ppo` to the end of its budget, measuring its contacts every `eval_every` updates into
/// the run's `curve.json` (kept across a resume); returns the curve.
fn train_measured(
    ctx: &Context,
    b: &BoostConfig,
    student: &str,
    (mode, index): (&str, usize),
    ppo: &mut Ppo,
    env: &mut TennisEnv,
    resumed: bool,
) -> Result<Vec<CurvePoint>> {
    let cfg = ctx.settings();
    let dir = run_dir(ctx, student, mode, index);
    let (policy_path, curve_path) = (dir.join("policy.json"), dir.join("curve.json"));
    let n = env.num_envs();
    let mut curve: Vec<CurvePoint> =
        if resumed && curve_path.exists() { tsl_artifacts::read_json(&curve_path)? } else { Vec::new() };
    curve.retain(|p| p.updates <= ppo.updates);
    let (mut eval_env, _) = cfg.student_env(student, b.eval_games, cfg.tennis.max_steps)?;
    let eval_seed = ctx.seed_for("boost eval");
    let total = ppo.config.num_updates(n);
    let mut bars = ctx.bars.clone();
    loop {
        if curve.last().is_none_or(|p| p.updates < ppo.updates) {
            curve.push(curve_point(&ppo.agent(), &mut eval_env, eval_seed, ppo));
            tsl_artifacts::write_json_atomic(&curve_path, &curve)?;
        }
        if ppo.updates >= total {
            break;
        }
        let next = (ppo.updates / b.eval_every + 1) * b.eval_every;
        ppo.train_until(env, next, Some(&policy_path), &mut bars)
            .with_context(|| format!("{mode} {student} seed {index} ({})", policy_path.display()))?;
    }
    Ok(curve)
}

/// What makes a run: the student and its decoder (boost), the teacher, the PPO settings but
/// the budget, checkpoint interval and threads, the calibration and the seed.
fn run_label(
    ctx: &Context,
    b: &BoostConfig,
    student: &str,
    mode: &str,
    seed: u64,
    from: Option<&Controller>,
) -> Result<String> {
    let cfg = ctx.settings();
    let ppo = cfg.expert_training.ppo.policy_shaping();
    let robot = &cfg.students[student];
    let boost = from.map(|c| (&c.identity, &b.teacher, b.calibration_steps, b.critic_warmup_updates, b.init_log_std));
    let what = serde_json::to_string(&(
        &cfg.tennis,
        robot,
        &ppo,
        cfg.expert_training.num_envs,
        cfg.expert_training.episode_steps,
        boost,
        seed,
    ))?;
    Ok(format!("boost/{student}/{mode}/{}", tsl_artifacts::content_hash(what.as_bytes())))
}

/// Observation statistics of `steps` steps of every game played by the decoder itself.
fn calibrate<E: VecEnv>(controller: &Controller, env: &mut E, steps: usize, seed: u64) -> RunningNorm {
    let (n, od) = (env.num_envs(), env.obs_dim());
    let mut norm = RunningNorm::new(od);
    let mut obs = vec![0.0; n * od];
    env.reset(seed, &mut obs);
    let mut out = tsl_envs::StepOutput::new(n, od);
    for _ in 0..steps {
        norm.update(&obs);
        env.step(&controller.act(&obs, od), &mut out);
        obs.copy_from_slice(&out.obs);
    }
    norm
}

/// The policy's means on whole games of the same serves.
fn curve_point(agent: &Agent, env: &mut crate::env::TennisEnv, seed: u64, ppo: &Ppo) -> CurvePoint {
    let played = play_games(env, seed, &[], |obs| agent.act(obs));
    let of = |f: fn(&crate::env::GameScore) -> f64| tsl_report::mean(&played.scores.iter().map(f).collect::<Vec<_>>());
    CurvePoint {
        updates: ppo.updates,
        env_steps: ppo.env_steps,
        mean_bounces: of(|s| s.bounces as f64),
        mean_reward: of(|s| s.paper_return),
    }
}

#[cfg(test)]
mod tests {
    use tsl_models::{DenseMlp, DeviceKind, Mlp, MlpShape};
    use tsl_ppo::RunningNorm;

    use super::Controller;

    /// The boost actor on normalised observations is the decoder on (z of the target, the rest
    /// of the raw observation): the fold is exact, not fitted.
    #[test]
    fn the_boost_actor_is_the_decoder_with_z_from_the_target() {
        let device = DeviceKind::Ndarray.device().unwrap();
        let (dof, games) = (3, 6);
        let od = dof + 5;
        device.seed(9);
        let decoder = Mlp::new(&MlpShape::new(1 + dof + 4, &[16, 16], dof), &device);
        let controller = Controller {
            layers: decoder.export(),
            dense: DenseMlp::from_mlp(&decoder),
            aim_mean: 0.9,
            aim_std: 0.35,
            identity: String::new(),
        };
        let norm = RunningNorm {
            mean: (0..od).map(|j| 0.1 * j as f64 - 0.3).collect(),
            var: (0..od).map(|j| 0.2 + 0.15 * j as f64).collect(),
            count: 100.0,
        };
        let raw: Vec<f32> = (0..games * od).map(|i| ((i as f32) * 0.37).sin() * 1.5 + 0.2).collect();
        let mut normalised = raw.clone();
        norm.normalize(&mut normalised, 10.0);
        let actor = DenseMlp::from_mlp(&controller.actor(&norm, &device).unwrap());
        let (got, want) = (actor.forward(&normalised), controller.act(&raw, od));
        assert_eq!(got.len(), games * dof);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() < 1e-4, "actor {g} vs decoder {w}");
        }
        // z is the target's: another target changes the decoder's action.
        let mut other = raw.clone();
        other[od - 1] += 0.5;
        assert_ne!(controller.act(&other, od), want);
    }
}
