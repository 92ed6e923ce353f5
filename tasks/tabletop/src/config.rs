//! The tabletop run's TOML configuration (`task = "tabletop"`): every setting of the run. How
//! configs are read and checked is in `tsl_pipeline::settings`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_arm_task::{ArmSettings, SteeringTraining};
use tsl_models::{DeviceKind, VaeTrainingConfig};
use tsl_pipeline::settings::{Loaded, RunHeader, RunSettings};
use tsl_transfer::{DirectConfig, EvalConfig, HandConfig, SteeringEval, TransferConfig};

use crate::arm::{ArmConfig, SpatialArm};
use crate::expert::TableExpert;
use crate::region::TableRegion;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// "tabletop".
    pub task: String,
    pub seed: u64,
    #[serde(default)]
    pub device: DeviceKind,
    /// Default output folder of the run.
    pub out: PathBuf,
    pub region: TableRegion,
    /// The teacher arm; its name in files is `teacher.robot`.
    pub teacher: ArmConfig,
    pub expert: TableExpert,
    pub teacher_training: VaeTrainingConfig,
    pub transfer: TransferConfig,
    /// The task's terms of the TSL.
    pub pose_loss: PoseLossConfig,
    pub pool: PoolConfig,
    pub eval: EvalConfig,
    /// Students by name: `[students.ur5e] urdf = ...`.
    pub students: BTreeMap<String, ArmConfig>,
    #[serde(default)]
    pub direct: DirectConfig,
    /// Steering with a z that moves every step; absent: not measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering: Option<SteeringEval>,
    /// A second training phase for steering (as Circle's); absent: the one-step TSL only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering_training: Option<SteeringTraining>,
    /// Rounds of pairs at the student's own steered states; absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub own_states: Option<OwnStates>,
}

/// `[own_states]` (`own_states.rs`): after the TSL on the teacher's pairs, `rounds` rounds each
/// steer the current student, add pairs at the states it reaches, and train it `steps` more steps
/// on every pair so far. Absent, or `rounds = 0`: the pure TSL.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OwnStates {
    pub rounds: usize,
    /// Training steps of each round (the transfer's batch and optimiser, a fresh schedule).
    pub steps: usize,
    /// Steered paths per round.
    pub paths: usize,
    /// Actions per path.
    pub path_steps: usize,
    /// A pair at every `every`-th state of a path.
    pub every: usize,
    /// The students that take the rounds (empty: every student).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub students: Vec<String>,
}

impl OwnStates {
    pub fn validate(&self) -> Result<(), String> {
        if self.steps == 0 || self.paths == 0 || self.path_steps == 0 || self.every == 0 {
            return Err("steps, paths, path_steps and every must be at least 1".into());
        }
        Ok(())
    }

    /// Whether student `name` takes the rounds.
    pub fn applies_to(&self, name: &str) -> bool {
        self.rounds > 0 && (self.students.is_empty() || self.students.iter().any(|s| s == name))
    }
}

/// The pose distance of the TSL: sqrt(|p_S - p_T|^2 + (length_scale * angle(R_T^T R_S))^2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseLossConfig {
    /// Metres per radian of orientation error.
    pub length_scale: f64,
    /// Weight of the velocity-limit term (the mean of sum_j max(|a_j| - 1, 0)^2) against Eq. 12.
    pub limit_weight: f64,
    /// Weight (s^2/rad^2) of the posture term: the squared distance of the commanded joint speeds
    /// from a pull towards the ready posture (0: off).
    #[serde(default)]
    pub posture_weight: f64,
    /// Gain of that pull, 1/s.
    #[serde(default = "tsl_arm_task::settings::default_posture_gain")]
    pub posture_gain: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoolConfig {
    /// Number of (teacher, student) start pairs.
    pub size: usize,
    /// Each teacher start is rolled 0 to this many steps under its code before pairing.
    pub burn_in_steps: usize,
    /// Share of the pairs recorded while z is steered by `hand` (0: every pair holds its z).
    #[serde(default)]
    pub steered_share: f64,
    #[serde(default)]
    pub hand: HandConfig,
    /// Per-student changes of `burn_in_steps` and `steered_share`: `[pool.students.NAME]`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub students: BTreeMap<String, PoolChange>,
}

/// A student's own `burn_in_steps` or `steered_share` (absent: the pool's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoolChange {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burn_in_steps: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steered_share: Option<f64>,
}

impl PoolConfig {
    /// The pool of student `name`: this one with the student's changes.
    pub fn for_student(&self, name: &str) -> PoolConfig {
        let mut pool = PoolConfig { students: BTreeMap::new(), ..self.clone() };
        if let Some(change) = self.students.get(name) {
            pool.burn_in_steps = change.burn_in_steps.unwrap_or(pool.burn_in_steps);
            pool.steered_share = change.steered_share.unwrap_or(pool.steered_share);
        }
        pool
    }
}

/// A tabletop run's config.
pub type LoadedConfig = Loaded<Config>;

tsl_arm_task::impl_arm_settings!(Config);

impl RunSettings for Config {
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    fn validate(&self) -> Result<()> {
        if self.task != "tabletop" {
            bail!("field `task`: `{}` is not a tabletop config (expected task = \"tabletop\")", self.task);
        }
        self.region.validate().map_err(|e| anyhow::anyhow!("[region]: {e}"))?;
        self.expert.validate().map_err(|e| anyhow::anyhow!("[expert]: {e}"))?;
        if !(self.pose_loss.length_scale >= 0.0 && self.pose_loss.length_scale.is_finite()) {
            bail!("[pose_loss] `length_scale`: must be a number of metres per radian, >= 0");
        }
        if !(self.pose_loss.limit_weight >= 0.0 && self.pose_loss.limit_weight.is_finite()) {
            bail!("[pose_loss] `limit_weight`: must be a number >= 0");
        }
        if self.teacher.robot.as_deref().is_none_or(str::is_empty) {
            bail!("[teacher] `robot`: name the teacher arm, e.g. robot = \"panda\"");
        }
        if let Some(name) = self.students.iter().find(|(_, arm)| arm.robot.is_some()).map(|(name, _)| name) {
            bail!("[students.{name}] `robot`: a student's name is its table's name; drop the key");
        }
        if self.students.is_empty() {
            bail!("[students]: name at least one student, e.g. [students.ur5e] urdf = \"../robots/ur5e.urdf\"");
        }
        self.validate_arm_tables()?;
        if self.pool.size == 0 || !(0.0..=1.0).contains(&self.pool.steered_share) {
            bail!("[pool]: size must be at least 1 and steered_share lie in [0, 1]");
        }
        self.pool.hand.validate().map_err(|e| anyhow::anyhow!("[pool] `hand`: {e}"))?;
        for (name, change) in &self.pool.students {
            if !self.students.contains_key(name) {
                bail!("[pool.students.{name}]: no student `{name}` in [students]");
            }
            if !change.steered_share.is_none_or(|share| (0.0..=1.0).contains(&share)) {
                bail!("[pool.students.{name}] `steered_share`: must lie in [0, 1]");
            }
        }
        if self.steering_training.as_ref().is_some_and(|t| t.max_steps != 0) {
            bail!("[steering_training] `max_steps`: Circle's; a tabletop pair starts within [pool] `burn_in_steps`");
        }
        if let Some(own) = &self.own_states {
            own.validate().map_err(|e| anyhow::anyhow!("[own_states]: {e}"))?;
            if let Some(name) = own.students.iter().find(|name| !self.students.contains_key(*name)) {
                bail!("[own_states] `students`: no student `{name}` in [students]");
            }
        }
        Ok(())
    }

    fn header(&self) -> RunHeader<'_> {
        RunHeader { out: &self.out, seed: self.seed, device: self.device }
    }
}

impl Config {
    /// The teacher's name in files (checked present by `validate`).
    pub fn teacher_name(&self) -> &str {
        self.teacher.robot.as_deref().unwrap_or("teacher")
    }
}

/// The run's arms, loaded from their URDFs (paths relative to the config file).
#[derive(Debug, Clone)]
pub struct Arms {
    pub teacher: SpatialArm,
    pub students: BTreeMap<String, SpatialArm>,
}

impl Arms {
    pub fn load(config: &Config, path: &Path) -> Result<Self> {
        let region = &config.region;
        let teacher = SpatialArm::load(config.teacher_name(), &config.teacher, path, "teacher", region)?;
        let students = config
            .students
            .iter()
            .map(|(name, arm)| {
                Ok((name.clone(), SpatialArm::load(name, arm, path, &format!("students.{name}"), region)?))
            })
            .collect::<Result<_>>()?;
        Ok(Self { teacher, students })
    }

    pub fn student(&self, name: &str) -> Result<&SpatialArm> {
        self.students.get(name).ok_or_else(|| {
            let known: Vec<_> = self.students.keys().map(String::as_str).collect();
            anyhow::anyhow!("no student `{name}` in the config (it has: {})", known.join(", "))
        })
    }
}
