//! The expert's runs under a selection ([`ExpertSelection`]): `runs` PPO runs of their own seeds,
//! two at a time on two threads, each scored every `every` updates on the same whole games and
//! keeping its best policy. With `cull_at`, a race: every run trains to that update, and only the
//! `keep` best go on to the end of their budget. The best run's best policy becomes the expert.
//!
//! Each run lives in `expert/runs/rK/`: `last.json` (the resumable checkpoint) and `best.json`.
//! A stopped stage resumes every run from its `last.json`; a finished run trains no more.

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use serde::{Deserialize, Serialize};
use tsl_ppo::{Agent, EvalPoint, Ppo, Selection, best_point};
use tsl_report::mean;

use crate::config::ExpertSelection;
use crate::env::{TennisEnv, play_games};
use crate::paths::TennisPaths;
use crate::records::Context;

/// What one run of the expert did.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExpertRun {
    pub seed: u64,
    pub env_steps: usize,
    pub updates: usize,
    pub train_s: f64,
    /// Whether the run went on past the cull (every run does without one).
    pub finalist: bool,
    /// The run's evaluation curve, every `every` updates: the paper's reward per whole game at
    /// the run's worst target ([`worst_target_return`]).
    pub curve: Vec<EvalPoint>,
    /// The index in `curve` of the policy the run keeps.
    pub best: Option<usize>,
}

/// Run `k`'s folder.
fn run_dir(ctx: &Context, k: usize) -> PathBuf {
    ctx.dir.root().join("expert").join("runs").join(format!("r{k}"))
}

/// Run `k`'s PPO seed: run 0 has the seed a single run has.
fn run_seed(ctx: &Context, k: usize) -> u64 {
    if k == 0 { ctx.seed_for("expert ppo") } else { ctx.seed_for(&format!("expert ppo run {k}")) }
}

/// Trains every run (resuming those that stopped) to `cull_at` updates, then the `keep` best of
/// them to the end of their budget, and writes the best run's best policy to
/// `expert/policy.json`; returns the runs and the index of the kept one.
pub fn train_runs(
    ctx: &Context,
    selection: &ExpertSelection,
    label: &str,
    restart: bool,
) -> Result<(Vec<ExpertRun>, usize)> {
    let parallel = selection.runs > 1;
    let mut learners =
        (0..selection.runs).map(|k| open_run(ctx, k, label, restart, parallel)).collect::<Result<Vec<_>>>()?;
    let everyone: Vec<usize> = (0..selection.runs).collect();
    let finalists = match selection.cull_at {
        Some(cull_at) => {
            train_in_pairs(ctx, selection, &mut learners, &everyone, cull_at)?;
            let mut ranked = everyone.clone();
            ranked.sort_by(|&a, &b| best_score(&learners[b]).total_cmp(&best_score(&learners[a])).then(a.cmp(&b)));
            ranked.truncate(selection.keep.max(1));
            ranked.sort_unstable();
            ranked
        }
        None => everyone,
    };
    train_in_pairs(ctx, selection, &mut learners, &finalists, usize::MAX)?;
    let runs: Vec<ExpertRun> = learners
        .iter()
        .enumerate()
        .map(|(k, ppo)| ExpertRun {
            seed: ppo.config.seed,
            env_steps: ppo.env_steps,
            updates: ppo.updates,
            train_s: ppo.train_seconds,
            finalist: finalists.contains(&k),
            best: best_point(&ppo.evaluations),
            curve: ppo.evaluations.clone(),
        })
        .collect();
    let kept = (0..learners.len())
        .max_by(|&a, &b| best_score(&learners[a]).total_cmp(&best_score(&learners[b])).then(b.cmp(&a)))
        .context("[expert_training.selection]: no run")?;
    if runs[kept].best.is_none() {
        bail!("[expert_training.selection]: no run scored a finite reward");
    }
    let best = run_dir(ctx, kept).join("best.json");
    let device = ctx.device()?.autodiff();
    let expert = Ppo::resume(&best, &device).with_context(|| format!("{}: cannot read", best.display()))?;
    expert.save(&ctx.dir.expert_policy())?;
    Ok((runs, kept))
}

/// A run's best score so far (minus infinity before its first).
fn best_score(ppo: &Ppo) -> f64 {
    best_point(&ppo.evaluations).map_or(f64::NEG_INFINITY, |b| ppo.evaluations[b].score)
}

/// Trains the runs `which` of `learners` to update `stop`, two at a time on two threads.
fn train_in_pairs(
    ctx: &Context,
    selection: &ExpertSelection,
    learners: &mut [Ppo],
    which: &[usize],
    stop: usize,
) -> Result<()> {
    let mut pending: Vec<(usize, &mut Ppo)> =
        learners.iter_mut().enumerate().filter(|(k, _)| which.contains(k)).collect();
    while !pending.is_empty() {
        let pair: Vec<_> = pending.drain(..pending.len().min(2)).collect();
        std::thread::scope(|scope| {
            let handles: Vec<_> =
                pair.into_iter().map(|(k, ppo)| scope.spawn(move || train_run(ctx, selection, k, ppo, stop))).collect();
            handles.into_iter().try_for_each(|h| h.join().expect("an expert run panicked"))
        })?;
    }
    Ok(())
}

/// Run `k`'s learner, from its `last.json` or new; with the selection's runs in parallel, each
/// minibatch step on one thread (a speed setting: the same numbers).
fn open_run(ctx: &Context, k: usize, label: &str, restart: bool, parallel: bool) -> Result<Ppo> {
    let last = run_dir(ctx, k).join("last.json");
    let mut ppo = super::open_learner(ctx, &last, label, restart, run_seed(ctx, k))?;
    ppo.config.threads = if parallel { 1 } else { ctx.settings().expert_training.ppo.threads };
    Ok(ppo)
}

/// Trains run `k` to update `stop` (or the end of its budget, or its target), scoring it as the
/// selection says.
fn train_run(ctx: &Context, selection: &ExpertSelection, k: usize, ppo: &mut Ppo, stop: usize) -> Result<()> {
    let cfg = ctx.settings();
    let training = &cfg.expert_training;
    let dir = run_dir(ctx, k);
    let mut env = cfg.teacher_env(training.num_envs, training.episode_steps)?;
    let mut at_targets = cfg
        .expert_eval
        .targets
        .iter()
        .map(|&target| {
            let mut games = cfg.teacher_env(selection.games, cfg.tennis.max_steps)?;
            games.set_target_range([target, target]);
            Ok(games)
        })
        .collect::<Result<Vec<_>>>()?;
    let serves = ctx.seed_for("expert selection");
    let score = move |agent: &Agent| worst_target_return(&mut at_targets, serves, agent);
    let mut select = Selection {
        every: selection.every,
        target: selection.target,
        best_path: dir.join("best.json"),
        score: Box::new(score),
    };
    let mut bars = ctx.bars.clone();
    ppo.train_selecting(&mut env, stop, Some(&dir.join("last.json")), Some(&mut select), &mut bars)
        .with_context(|| format!("training the expert ({})", dir.display()))?;
    Ok(())
}

/// The selection's score: the paper's reward summed over a whole game, the mean over each env's
/// games (each env one target height, the same serves), at the target where `agent` does worst.
/// Why the worst target and not the mean: the paper's reward also pays a fast low volley that
/// gives up the high targets (seed 3 of the shipped config: 259 contacts a game, impacts at
/// 0.55-0.76 m for targets of 1.0-1.4 m, a mean reward of 312 per game in `tsl eval --expert`
/// against 144-155 for the experts that aim), and a teacher steered over every height needs an expert that reaches them all.
pub fn worst_target_return(at_targets: &mut [TennisEnv], serves: u64, agent: &Agent) -> f64 {
    at_targets
        .iter_mut()
        .map(|games| {
            let played = play_games(games, serves, &[], |obs| agent.act(obs));
            mean(&played.scores.iter().map(|s| s.paper_return).collect::<Vec<_>>())
        })
        .fold(f64::INFINITY, f64::min)
}
