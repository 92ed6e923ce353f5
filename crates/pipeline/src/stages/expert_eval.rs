//! `tsl eval --expert`: the Tennis expert playing whole games (paper reward only) at each target
//! height, written to `expert.json` with the figures of Fig. 11; `tsl gen-expert` for Tennis,
//! its rollouts cut into shots and balanced over impact heights; and `tsl run` for Tennis.

use std::time::Instant;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_envs::tennis::{RecordedStep, balance_shots, play_games, split_shots};
use tsl_envs::{Dataset, DatasetMeta};
use tsl_report::{mean, median, quantile};
use tsl_rng::Rng;

use super::expert_training::{ExpertTrainingRecord, load_expert, train_expert};
use super::{Context, seconds};
use crate::tennis_config::TennisRun;
use crate::tennis_figures::write_expert_figures;

/// `expert.json`: the output contract of the Tennis expert.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExpertReport {
    pub task: String,
    pub robot: String,
    pub env_steps: usize,
    pub train_s: f64,
    pub env_steps_per_s: f64,
    /// Wall contacts per game, over every game of every target.
    pub mean_bounces: f64,
    pub median_bounces: f64,
    /// The paper's reward summed over a game, averaged over games.
    pub mean_reward: f64,
    /// |impact height - P_wall| / L over every wall impact.
    pub impact_error: ErrorQuantiles,
    pub per_target: Vec<TargetReport>,
    /// Games played, their length limit (steps) and the evaluation's wall time.
    pub games: usize,
    pub max_steps: usize,
    pub eval_s: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ErrorQuantiles {
    pub p50: f64,
    pub p90: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TargetReport {
    pub target: f64,
    pub games: usize,
    pub mean_bounces: f64,
    /// Mean and standard deviation of the impact heights.
    pub impact_mean: f64,
    pub impact_std: f64,
    /// Median of |impact - target| / L at this target.
    pub impact_error_p50: f64,
    /// 100 of the impact heights at evenly spaced places in the games' sequence of impacts
    /// (all of them if fewer): the shots of Fig. 11 (right).
    pub shots: Vec<f64>,
}

/// What the figures draw besides `expert.json`: one recorded game.
pub struct DrawnGame {
    pub target: f64,
    pub steps: Vec<RecordedStep>,
}

fn std_dev(values: &[f64]) -> f64 {
    let m = mean(values);
    (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

/// `limit` of `values` at evenly spaced indices (all of them when there are fewer): a sample
/// drawn from the same impacts the statistics are computed on.
fn evenly_spaced(values: &[f64], limit: usize) -> Vec<f64> {
    if values.len() <= limit {
        return values.to_vec();
    }
    (0..limit).map(|i| values[i * values.len() / limit]).collect()
}

/// Plays `games_per_target` whole games at each target and writes `expert.json` and the expert's
/// figures (learning curve, impact distribution, one drawn game).
pub fn eval_expert(ctx: &Context<TennisRun>) -> Result<ExpertReport> {
    let cfg = &ctx.config.config;
    let (agent, meta) = load_expert(ctx)?;
    let length: f64 = cfg.teacher.links.iter().sum();
    let e = &cfg.expert_eval;
    let start = Instant::now();
    let bar = ctx.bars.task("expert eval", e.targets.len() as u64);
    let (mut per_target, mut all_scores, mut all_errors) = (Vec::new(), Vec::new(), Vec::new());
    let mut drawn = None;
    let middle = e.targets.len() / 2;
    for (i, &target) in e.targets.iter().enumerate() {
        let mut env = cfg.teacher_env(e.games_per_target, cfg.tennis.max_steps)?;
        env.set_target_range([target, target]);
        let record: &[usize] = if i == middle { &[0] } else { &[] };
        let played = play_games(&mut env, ctx.seed_for(&format!("expert eval {i}")), record, |obs| agent.act(obs));
        let impacts: Vec<f64> = played.scores.iter().flat_map(|s| s.impacts.iter().copied()).collect();
        let mut errors: Vec<f64> = impacts.iter().map(|y| (y - target).abs() / length).collect();
        errors.sort_by(f64::total_cmp);
        per_target.push(TargetReport {
            target,
            games: played.scores.len(),
            mean_bounces: mean(&played.scores.iter().map(|s| s.bounces as f64).collect::<Vec<_>>()),
            impact_mean: mean(&impacts),
            impact_std: std_dev(&impacts),
            impact_error_p50: quantile(&errors, 0.5),
            shots: evenly_spaced(&impacts, 100),
        });
        if let Some(steps) = played.records.into_iter().next() {
            drawn = Some(DrawnGame { target, steps });
        }
        all_errors.extend(errors);
        all_scores.extend(played.scores);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let bounces: Vec<f64> = all_scores.iter().map(|s| s.bounces as f64).collect();
    all_errors.sort_by(f64::total_cmp);
    let report = ExpertReport {
        task: "tennis".into(),
        robot: cfg.teacher.robot.clone(),
        env_steps: meta.env_steps,
        train_s: meta.train_seconds,
        env_steps_per_s: meta.env_steps as f64 / meta.train_seconds.max(1e-9),
        mean_bounces: mean(&bounces),
        median_bounces: median(&bounces),
        mean_reward: mean(&all_scores.iter().map(|s| s.paper_return).collect::<Vec<_>>()),
        impact_error: ErrorQuantiles { p50: quantile(&all_errors, 0.5), p90: quantile(&all_errors, 0.9) },
        per_target,
        games: all_scores.len(),
        max_steps: cfg.tennis.max_steps,
        eval_s: seconds(start),
    };
    tsl_artifacts::write_json_atomic(&ctx.dir.expert_report(), &report)?;
    let Some(drawn) = drawn else { bail!("[expert_eval]: no game was recorded") };
    write_expert_figures(ctx, &report, &drawn, &meta.history)?;
    Ok(report)
}

/// `tsl run` for Tennis: train (or resume) the expert, evaluate it, then make its dataset.
pub fn run_tennis(ctx: &Context<TennisRun>) -> Result<(ExpertTrainingRecord, ExpertReport, TennisDatasetRecord)> {
    let training = train_expert(ctx, false)?;
    let report = eval_expert(ctx)?;
    Ok((training, report, gen_tennis_dataset(ctx)?))
}

/// What `gen-expert` wrote for Tennis (also in `records/expert.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisDatasetRecord {
    pub robot: String,
    pub games: usize,
    /// Shots per impact-height bin before balancing, and kept per bin.
    pub shots_per_bin: Vec<usize>,
    pub shots_outside: usize,
    pub kept_per_bin: usize,
    pub samples: usize,
    pub seconds: f64,
}

/// `tsl gen-expert` for Tennis: the expert plays `dataset.games` games; their shots, balanced
/// over impact heights, make the (state, action) dataset of the teacher VAE.
pub fn gen_tennis_dataset(ctx: &Context<TennisRun>) -> Result<TennisDatasetRecord> {
    let cfg = &ctx.config.config;
    let d = &cfg.dataset;
    let (agent, _) = load_expert(ctx)?;
    let start = Instant::now();
    let batches = d.games.div_ceil(d.num_envs);
    let bar = ctx.bars.task("expert games", batches as u64);
    let mut shots = Vec::new();
    for b in 0..batches {
        let games = d.num_envs.min(d.games - b * d.num_envs);
        let mut env = cfg.teacher_env(games, cfg.tennis.max_steps)?;
        let all: Vec<usize> = (0..games).collect();
        let played = play_games(&mut env, ctx.seed_for(&format!("expert dataset {b}")), &all, |obs| agent.act(obs));
        shots.extend(played.records.iter().flat_map(|game| split_shots(game)));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let mut rng = Rng::seed_from(ctx.seed_for("expert dataset balance"));
    let balanced = balance_shots(shots, d.bins, d.impact_range, &mut rng);
    if balanced.per_bin == 0 {
        bail!(
            "[dataset] `bins`: some impact-height bin got no shot ({:?} per bin); play more games or use fewer bins",
            balanced.counts
        );
    }
    let dof = cfg.teacher.links.len();
    let meta = DatasetMeta {
        task: "tennis".into(),
        robot: cfg.teacher.robot.clone(),
        links: cfg.teacher.links.clone(),
        dt: cfg.tennis.dt,
        seed: ctx.seed,
        trajectories: balanced.shots.len(),
        steps_per_trajectory: 0,
        state_dim: dof + 5,
        action_dim: dof,
        config_hash: ctx.config.hash.clone(),
        segments: balanced.shots.iter().map(|s| s.len).collect(),
        segment_labels: balanced.shots.iter().map(|s| s.impact).collect(),
    };
    let states = balanced.shots.iter().flat_map(|s| s.obs.iter().copied()).collect();
    let actions = balanced.shots.iter().flat_map(|s| s.actions.iter().copied()).collect();
    let data = Dataset { meta, states, actions };
    data.save(&ctx.dir.dataset(&cfg.teacher.robot))?;
    let record = TennisDatasetRecord {
        robot: cfg.teacher.robot.clone(),
        games: d.games,
        shots_per_bin: balanced.counts,
        shots_outside: balanced.outside,
        kept_per_bin: balanced.per_bin,
        samples: data.len(),
        seconds: seconds(start),
    };
    ctx.save_record("expert", &record)?;
    Ok(record)
}
