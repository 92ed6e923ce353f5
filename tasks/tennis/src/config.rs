//! The TOML config of a Tennis run (`task = "tennis"`): the task's every constant, the 4R
//! teacher's body, its PPO training, its evaluation, its datasets, the teacher VAEs and the
//! assistive games that judge them. The keys a Circle run has too (`[teacher_training]`,
//! `[eval]`) mean the same here.

pub mod coachgan;
pub mod loss;
pub mod players;
pub mod students;

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_kinematics::PlanarChain;
use tsl_models::{DeviceKind, VaeTrainingConfig};
use tsl_pipeline::settings::{RunHeader, RunSettings};
use tsl_ppo::PpoConfig;
use tsl_transfer::TransferConfig;

use crate::env::{TennisConfig, TennisEnv};
use loss::TennisWeights;
use players::{HandKind, HandPlayersConfig, LookaheadConfig, PlayerConfig, TremorConfig};
use students::{OwnStates, TennisPool, TennisStudent};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisRun {
    /// "tennis".
    pub task: String,
    pub seed: u64,
    #[serde(default)]
    pub device: DeviceKind,
    pub out: PathBuf,
    /// The physics, serve, court and reward (`crate::env::TennisConfig`).
    pub tennis: TennisConfig,
    pub teacher: TennisRobot,
    pub expert_training: ExpertTraining,
    pub expert_eval: ExpertEval,
    pub dataset: TennisDatasetConfig,
    /// The settings every teacher VAE shares (Sect. 5.2, 6.2); each `[teachers.KIND]` says how
    /// its z is made and may change the KL weight.
    pub teacher_training: VaeTrainingConfig,
    pub teachers: BTreeMap<String, TeacherKind>,
    /// The assistive games (Fig. 13) and the z sweep.
    pub eval: AssistEval,
    /// The TSL training of every student (Eq. 13), the same keys as Circle's.
    pub transfer: TransferConfig,
    /// The weights of Eq. 13's terms (the paper's: 1, 1, 1).
    pub loss: TennisWeights,
    pub pool: TennisPool,
    /// `[own_states]` (beyond the paper): rounds of pairs at the student's own replayed states.
    #[serde(default)]
    pub own_states: OwnStates,
    /// Students by name: `[students.3r] links = [...], max_joint_speed = ...`.
    pub students: BTreeMap<String, TennisStudent>,
    /// `[coachgan]`: the CoachGAN baseline of `tsl coachgan` (the paper's Sect. 3).
    #[serde(default)]
    pub coachgan: Option<coachgan::CoachGanConfig>,
    /// `[boost]` (beyond the paper): PPO on the students from their TSL decoders, against PPO
    /// from scratch (`tsl boost`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boost: Option<BoostConfig>,
}

/// `[boost]`: PPO fine-tuning of the transferred students against PPO from scratch, with the
/// expert's PPO settings (`[expert_training]`) for both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoostConfig {
    /// `tsl run` boosts `students` after the transfers.
    pub enabled: bool,
    /// The students `tsl run` boosts (each needs `[students.NAME]`).
    pub students: Vec<String>,
    /// The aim teacher whose students start the boost runs and whose z mapping turns the target
    /// into the student's z.
    pub teacher: String,
    /// Runs of each kind per student, each with its own seed (the same for boost and scratch).
    pub seeds: usize,
    /// Env steps of every run, the boost run's calibration included.
    pub env_steps: usize,
    /// Updates between two points of the learning curves.
    pub eval_every: usize,
    /// Whole games (30 s) of each curve point, the same serves at every point.
    pub eval_games: usize,
    /// Steps of every game the decoder plays before PPO, to set the observation statistics.
    pub calibration_steps: usize,
    /// Updates at the start of a boost run that train the critic alone.
    pub critic_warmup_updates: usize,
    /// The boost actor's initial log-std (the expert's `init_log_std` is for a random actor).
    pub init_log_std: f64,
}

/// Where a Tennis teacher's code z comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LatentSource {
    /// The paper's conditional VAE: z from the encoder of (state, action), Eq. 1-4.
    Encoder,
    /// Beyond the paper: z is the shot's impact height, standardised over the dataset, plus
    /// Gaussian smoothing noise: a person sets z as the aim.
    Aim,
}

/// Which expert games a teacher learns from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DatasetKind {
    /// The expert playing as trained.
    Clean,
    /// DART: the expert's joints pushed by actuator noise (`dataset.dart_noise`) while its
    /// clean actions are recorded, so the data show how to recover from small errors.
    Dart,
}

/// One teacher VAE of the run: `[teachers.paper]`, `[teachers.aim]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeacherKind {
    pub latent: LatentSource,
    /// Replaces `[teacher_training] kl_weight` for this teacher.
    #[serde(default)]
    pub kl_weight: Option<f64>,
    /// `aim` only: the standard deviation of the smoothing noise around the standardised label.
    #[serde(default)]
    pub code_std: Option<f64>,
    /// The datasets it learns from, concatenated (default: the clean one).
    #[serde(default = "clean_only")]
    pub data: Vec<DatasetKind>,
}

fn clean_only() -> Vec<DatasetKind> {
    vec![DatasetKind::Clean]
}

impl TeacherKind {
    /// The training settings of this teacher.
    pub fn training(&self, shared: &VaeTrainingConfig) -> VaeTrainingConfig {
        let mut t = shared.clone();
        if let Some(w) = self.kl_weight {
            t.kl_weight = w;
        }
        t
    }
}

/// The games that judge the teachers: every player plays `games` seeded whole games with every
/// agent (the same serves for all), and every agent plays `games_per_z` games at each z of the
/// grid (what z does to the impact height).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssistEval {
    pub games: usize,
    /// The z grid: `z_points` evenly spaced values over `z_range`.
    pub z_range: [f64; 2],
    pub z_points: usize,
    pub games_per_z: usize,
    /// Actuator noise levels (rad/s on every joint) of the noise-tolerance test (`const` player).
    pub noise_std: Vec<f64>,
    #[serde(default)]
    pub tremor: TremorConfig,
    #[serde(default)]
    pub lookahead: LookaheadConfig,
    /// The hand players' range and pace (`sweep`, `jumps`, `hold`, `hands`).
    #[serde(default)]
    pub hands: HandPlayersConfig,
}

impl AssistEval {
    /// The z grid.
    pub fn z_grid(&self) -> Vec<f64> {
        let [lo, hi] = self.z_range;
        let k = self.z_points;
        (0..k).map(|i| if k == 1 { lo } else { lo + (hi - lo) * i as f64 / (k - 1) as f64 }).collect()
    }

    /// The three scripted players, then the four hands, in report order.
    pub fn players(&self) -> Vec<PlayerConfig> {
        let scripted =
            [PlayerConfig::Const, PlayerConfig::Tremor(self.tremor), PlayerConfig::Lookahead(self.lookahead.clone())];
        scripted.into_iter().chain(HandKind::ALL.map(|kind| PlayerConfig::Hand(kind, self.hands))).collect()
    }
}

/// A robot body for the Tennis task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisRobot {
    pub robot: String,
    pub links: Vec<f64>,
    /// Joint angles at each serve; absent: the ready pose of `crate::env::default_posture`.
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
    /// Which policy is kept; absent: the last of one run (as before the setting existed, whose
    /// training labels it keeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selection: Option<ExpertSelection>,
}

/// Keeping the best expert, not the last: each run is scored on the same whole games every
/// `every` updates, and the best-scoring policy of the best run is the expert.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpertSelection {
    /// PPO runs trained (seeds drawn from the run's seed), two at a time; the best is kept.
    pub runs: usize,
    /// Updates between two evaluations of a run.
    pub every: usize,
    /// Whole games at each of `[expert_eval] targets` in each evaluation, the same serves every
    /// time; the score is the mean paper reward per game at the target where the run does worst.
    pub games: usize,
    /// A run stops once its score reaches this.
    #[serde(default)]
    pub target: Option<f64>,
    /// The race: every run trains to this update, then only the `keep` best-scoring go on.
    #[serde(default)]
    pub cull_at: Option<usize>,
    /// Runs that go on past `cull_at`.
    #[serde(default = "one")]
    pub keep: usize,
}

fn one() -> usize {
    1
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
    /// Actuator noise (rad/s on every joint) of the DART dataset, played as many games as the
    /// clean one; 0 or absent: no DART dataset.
    #[serde(default)]
    pub dart_noise: f64,
}

impl RunSettings for TennisRun {
    /// Without PPO's speed settings (the same weights bit for bit).
    fn fingerprint(&self) -> String {
        let mut config = self.clone();
        config.expert_training.ppo = config.expert_training.ppo.speed_neutral();
        serde_json::to_string(&config).expect("a Tennis config serialises")
    }

    fn validate(&self) -> Result<()> {
        if self.task != "tennis" {
            bail!("field `task`: `{}` is not a Tennis config (expected task = \"tennis\")", self.task);
        }
        let arm = self.teacher_chain()?;
        self.task_config(arm.dof(), self.tennis.max_steps).map_err(|e| anyhow::anyhow!("[tennis] {e}"))?;
        if let Some(c) = &self.coachgan {
            c.validate().map_err(|e| anyhow::anyhow!("[coachgan]: {e}"))?;
        }
        if let Some(b) = &self.boost {
            self.validate_boost(b)?;
        }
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
        if let Some(s) = &t.selection {
            if s.runs == 0 || s.every == 0 || s.games == 0 || s.keep == 0 {
                bail!("[expert_training.selection]: runs, every, games and keep must be at least 1");
            }
            if s.target.is_some_and(|v| !v.is_finite()) {
                bail!("[expert_training.selection] `target`: not a number");
            }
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
        if !(d.dart_noise.is_finite() && d.dart_noise >= 0.0) {
            bail!("[dataset] `dart_noise`: expected a value >= 0 (rad/s), got {}", d.dart_noise);
        }
        self.validate_teachers()?;
        self.validate_eval()?;
        self.validate_students()
    }

    fn header(&self) -> RunHeader<'_> {
        RunHeader { out: &self.out, seed: self.seed, device: self.device }
    }
}

impl TennisRun {
    fn validate_boost(&self, b: &BoostConfig) -> Result<()> {
        if b.seeds == 0 || b.env_steps == 0 || b.eval_every == 0 || b.eval_games == 0 {
            bail!("[boost]: seeds, env_steps, eval_every and eval_games must be at least 1");
        }
        if !b.init_log_std.is_finite() {
            bail!("[boost] `init_log_std`: expected a number, got {}", b.init_log_std);
        }
        if let Some(s) = b.students.iter().find(|s| !self.students.contains_key(*s)) {
            bail!("[boost] `students`: no [students.{s}] table");
        }
        match self.teachers.get(&b.teacher) {
            Some(k) if k.latent == LatentSource::Aim => Ok(()),
            Some(_) => bail!("[boost] `teacher`: `{}` is not an aim teacher (its z is not a target height)", b.teacher),
            None => bail!("[boost] `teacher`: no [teachers.{}] table", b.teacher),
        }
    }

    fn validate_teachers(&self) -> Result<()> {
        let t = &self.teacher_training;
        if t.latent_dim != 1 || t.epochs == 0 || t.batch == 0 {
            bail!("[teacher_training]: the Tennis teachers have a 1-D z (latent_dim = 1), epochs and batch >= 1");
        }
        if self.teachers.is_empty() {
            bail!("[teachers]: name at least one teacher, e.g. [teachers.paper] latent = \"encoder\"");
        }
        for (name, k) in &self.teachers {
            let table = format!("[teachers.{name}]");
            if let Some(w) = k.kl_weight.filter(|w| !(w.is_finite() && *w >= 0.0)) {
                bail!("{table} `kl_weight`: expected a value >= 0, got {w}");
            }
            match (k.latent, k.code_std) {
                (LatentSource::Aim, None) => bail!("{table} `code_std`: an aim teacher needs its code noise, e.g. 0.1"),
                (LatentSource::Aim, Some(s)) if !(s.is_finite() && s > 0.0) => {
                    bail!("{table} `code_std`: expected a value > 0, got {s}")
                }
                (LatentSource::Encoder, Some(_)) => {
                    bail!("{table} `code_std`: only an aim teacher has one (its z is not inferred)")
                }
                _ => {}
            }
            if k.data.is_empty() {
                bail!("{table} `data`: name at least one dataset (\"clean\", \"dart\")");
            }
            if k.data.contains(&DatasetKind::Dart) && self.dataset.dart_noise == 0.0 {
                bail!("{table} `data`: \"dart\" needs [dataset] dart_noise > 0");
            }
        }
        Ok(())
    }

    fn validate_eval(&self) -> Result<()> {
        let e = &self.eval;
        if e.games == 0 || e.z_points < 2 || e.games_per_z == 0 {
            bail!("[eval]: games and games_per_z must be at least 1 and z_points at least 2");
        }
        if !(e.z_range[0].is_finite() && e.z_range[1].is_finite() && e.z_range[0] < e.z_range[1]) {
            bail!("[eval] `z_range`: expected [lo, hi] with lo < hi, got {:?}", e.z_range);
        }
        if let Some(n) = e.noise_std.iter().find(|n| !(n.is_finite() && **n >= 0.0)) {
            bail!("[eval] `noise_std`: expected levels >= 0 (rad/s), got {n}");
        }
        let t = &e.tremor;
        if !(t.std.is_finite() && t.std >= 0.0 && (0.0..1.0).contains(&t.rho)) {
            bail!("[eval.tremor]: expected std >= 0 and rho in [0, 1), got std {} and rho {}", t.std, t.rho);
        }
        let l = &e.lookahead;
        if l.candidates == 0 || l.every == 0 || l.horizon == 0 || l.scale.is_nan() || l.scale <= 0.0 {
            bail!("[eval.lookahead]: candidates, every and horizon must be at least 1 and scale > 0");
        }
        e.hands.validate().map_err(|m| anyhow::anyhow!("[eval.hands] {m}"))
    }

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
