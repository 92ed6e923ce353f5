//! `tsl eval --expert`: the Tennis expert playing whole games (paper reward only) at each target
//! height, written to `expert.json` with the figures of Fig. 11.

mod figures;

use std::time::Instant;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_report::{mean, median, quantile};

use super::training::load_expert;
use crate::env::{RecordedStep, play_games};
use crate::paths::TennisPaths;
use crate::records::Context;
use figures::write_expert_figures;
use tsl_pipeline::seconds;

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
pub fn eval_expert(ctx: &Context) -> Result<ExpertReport> {
    let cfg = ctx.settings();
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
