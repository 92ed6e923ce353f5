//! The TOML config of a Tennis run (`task = "tennis"`): the task's every constant, the 4R
//! teacher's body, its PPO training, its evaluation and its dataset.

use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_envs::tennis::{TennisConfig, TennisEnv};
use tsl_kinematics::PlanarChain;
use tsl_models::DeviceKind;
use tsl_ppo::PpoConfig;

use crate::config::{RunHeader, RunSettings};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisRun {
    /// "tennis".
    pub task: String,
    pub seed: u64,
    #[serde(default)]
    pub device: DeviceKind,
    pub out: PathBuf,
    /// The physics, serve, court and reward (`tsl_envs::tennis::TennisConfig`).
    pub tennis: TennisConfig,
    pub teacher: TennisRobot,
    pub expert_training: ExpertTraining,
    pub expert_eval: ExpertEval,
    pub dataset: TennisDatasetConfig,
}

/// A robot body for the Tennis task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisRobot {
    pub robot: String,
    pub links: Vec<f64>,
    /// Joint angles at each serve; absent: the ready pose of `tsl_envs::tennis::default_posture`.
    #[serde(default)]
    pub start_posture: Option<Vec<f64>>,
}

/// How the PPO expert trains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpertTraining {
    /// Games played in parallel.
    pub num_envs: usize,
    /// Training games are cut after this many steps (shorter than `tennis.max_steps`, so that
    /// serves, the hardest part, come more often); evaluation plays whole games.
    pub episode_steps: usize,
    pub ppo: PpoConfig,
}

/// The expert's report: `games_per_target` whole games at each target height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpertEval {
    pub targets: Vec<f64>,
    pub games_per_target: usize,
}

/// The expert's (state, action) dataset, balanced over impact heights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisDatasetConfig {
    /// Whole games the expert plays (targets drawn as in training).
    pub games: usize,
    /// Games played in parallel.
    pub num_envs: usize,
    /// Impact-height bins over `impact_range`; every bin keeps the same number of shots.
    pub bins: usize,
    /// The impact heights the dataset covers (shots landing outside are left out).
    pub impact_range: [f64; 2],
}

impl RunSettings for TennisRun {
    fn validate(&self) -> Result<()> {
        if self.task != "tennis" {
            bail!("field `task`: `{}` is not a Tennis config (expected task = \"tennis\")", self.task);
        }
        let arm = self.teacher_chain()?;
        self.task_config(arm.dof(), self.tennis.max_steps).map_err(|e| anyhow::anyhow!("[tennis] {e}"))?;
        let t = &self.expert_training;
        if t.num_envs == 0 || t.episode_steps == 0 {
            bail!("[expert_training]: num_envs and episode_steps must be at least 1");
        }
        if t.ppo.num_steps == 0 || t.ppo.num_minibatches == 0 || t.ppo.update_epochs == 0 {
            bail!("[expert_training.ppo]: num_steps, num_minibatches and update_epochs must be at least 1");
        }
        if t.ppo.num_minibatches > t.ppo.batch_size(t.num_envs) {
            bail!("[expert_training.ppo] `num_minibatches`: more minibatches than rollout rows");
        }
        let e = &self.expert_eval;
        if e.targets.is_empty() || e.games_per_target == 0 {
            bail!("[expert_eval]: name at least one target and one game per target");
        }
        if let Some(t) = e.targets.iter().find(|t| !t.is_finite()) {
            bail!("[expert_eval] `targets`: {t} is not a height");
        }
        let d = &self.dataset;
        if d.games == 0 || d.num_envs == 0 || d.bins == 0 {
            bail!("[dataset]: games, num_envs and bins must be at least 1");
        }
        let [lo, hi] = d.impact_range;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            bail!("[dataset] `impact_range`: expected [lo, hi] with lo < hi, got {:?}", d.impact_range);
        }
        Ok(())
    }

    fn header(&self) -> RunHeader<'_> {
        RunHeader { out: &self.out, seed: self.seed, device: self.device }
    }
}

impl TennisRun {
    pub fn teacher_chain(&self) -> Result<PlanarChain> {
        PlanarChain::new(self.teacher.links.clone()).map_err(|e| anyhow::anyhow!("[teacher] `links`: {e}"))
    }

    /// The task for an arm of `dof` joints with games of `max_steps`, the teacher's posture in.
    pub fn task_config(&self, dof: usize, max_steps: usize) -> Result<TennisConfig, String> {
        let mut task = self.tennis.clone();
        task.max_steps = max_steps;
        if let Some(q) = &self.teacher.start_posture {
            task.start_posture = q.clone();
        }
        task.validate(dof)?;
        Ok(task)
    }

    /// `num_envs` games of the teacher, cut at `max_steps`.
    pub fn teacher_env(&self, num_envs: usize, max_steps: usize) -> Result<TennisEnv> {
        let chain = self.teacher_chain()?;
        let task = self.task_config(chain.dof(), max_steps).map_err(|e| anyhow::anyhow!("[tennis] {e}"))?;
        TennisEnv::new(chain, task, num_envs).map_err(|e| anyhow::anyhow!("{e}"))
    }
}
