//! `tsl gen-expert` for Tennis: the expert's games cut into shots and balanced over impact
//! heights, the teacher VAEs' data; and, with `dataset.dart_noise`, the same with the expert's
//! joints pushed by actuator noise while its clean actions are recorded (DART: the data then show
//! how the expert recovers from the small errors a student will make).

use std::time::Instant;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_envs::{Dataset, DatasetMeta};
use tsl_ppo::Agent;
use tsl_rng::Rng;

use super::training::load_expert;
use crate::config::DatasetKind;
use crate::env::{balance_shots, play_games, split_shots};
use crate::paths::TennisPaths;
use crate::records::Context;
use tsl_pipeline::seconds;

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

/// What `gen-expert` wrote for Tennis (also in `records/expert.json`): the clean dataset and the
/// DART one when `dataset.dart_noise` > 0.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisDatasetsRecord {
    pub clean: TennisDatasetRecord,
    pub dart: Option<TennisDatasetRecord>,
    /// Both together.
    pub seconds: f64,
}

impl TennisDatasetsRecord {
    /// One line per dataset.
    pub fn describe(&self) -> String {
        let line = |name: &str, r: &TennisDatasetRecord| {
            format!(
                "expert dataset ({name}): {} samples from {} games, {} shots per impact-height bin (of {:?}), {:.1} s",
                r.samples, r.games, r.kept_per_bin, r.shots_per_bin, r.seconds
            )
        };
        let mut lines = vec![line("clean", &self.clean)];
        lines.extend(self.dart.iter().map(|r| line("dart", r)));
        lines.join("\n")
    }
}

/// `tsl gen-expert` for Tennis: the clean dataset, and the DART one when configured.
pub fn gen_tennis_datasets(ctx: &Context) -> Result<TennisDatasetsRecord> {
    let (expert, _) = load_expert(ctx)?;
    let clean = gen_tennis_dataset(ctx, &expert, DatasetKind::Clean)?;
    let noise = ctx.settings().dataset.dart_noise;
    let dart = (noise > 0.0).then(|| gen_tennis_dataset(ctx, &expert, DatasetKind::Dart)).transpose()?;
    let seconds = clean.seconds + dart.as_ref().map_or(0.0, |d| d.seconds);
    let record = TennisDatasetsRecord { clean, dart, seconds };
    ctx.save_record("expert", &record)?;
    Ok(record)
}

/// The expert plays `dataset.games` games (with the DART noise for that kind); their shots,
/// balanced over impact heights, make one (state, action) dataset of the teacher VAEs.
fn gen_tennis_dataset(ctx: &Context, agent: &Agent, kind: DatasetKind) -> Result<TennisDatasetRecord> {
    let cfg = ctx.settings();
    let d = &cfg.dataset;
    let start = Instant::now();
    let batches = d.games.div_ceil(d.num_envs);
    let (noise, tag) = match kind {
        DatasetKind::Clean => (0.0, String::new()),
        DatasetKind::Dart => (d.dart_noise, " dart".to_string()),
    };
    let bar = ctx.bars.task(&format!("expert games{tag}"), batches as u64);
    let mut shots = Vec::new();
    for b in 0..batches {
        let games = d.num_envs.min(d.games - b * d.num_envs);
        let mut env = cfg.teacher_env(games, cfg.tennis.max_steps)?;
        env.set_action_noise(noise);
        let all: Vec<usize> = (0..games).collect();
        let seed = ctx.seed_for(&format!("expert dataset{tag} {b}"));
        let played = play_games(&mut env, seed, &all, |obs| agent.act(obs));
        shots.extend(played.records.iter().flat_map(|game| split_shots(game)));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let mut rng = Rng::seed_from(ctx.seed_for(&format!("expert dataset{tag} balance")));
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
    data.save(&ctx.dir.tennis_dataset(&cfg.teacher.robot, kind))?;
    let record = TennisDatasetRecord {
        robot: cfg.teacher.robot.clone(),
        games: d.games,
        shots_per_bin: balanced.counts,
        shots_outside: balanced.outside,
        kept_per_bin: balanced.per_bin,
        samples: data.len(),
        seconds: seconds(start),
    };
    Ok(record)
}
