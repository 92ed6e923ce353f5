//! The Circle run's TOML configuration (`task = "circle"`): every setting of the run. How configs
//! are read and checked is in [`crate::settings`].

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_arm_task::{ArmSettings, SteeringTraining};
use tsl_envs::Arm;
use tsl_models::{DeviceKind, VaeTrainingConfig};
use tsl_pipeline::settings::{Loaded, RunHeader, RunSettings};
use tsl_transfer::{DirectConfig, EvalConfig, SteeringEval, TransferConfig};

use crate::env::{CircleExpert, CircleTask};
use crate::transfer::PoolConfig;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// "circle" (a Tennis run has its own config, [`TennisRun`]).
    pub task: String,
    pub seed: u64,
    #[serde(default)]
    pub device: DeviceKind,
    /// Default output folder of the run.
    pub out: PathBuf,
    pub circle: CircleTask,
    pub teacher: TeacherRobot,
    pub expert: CircleExpert,
    pub teacher_training: VaeTrainingConfig,
    pub transfer: TransferConfig,
    pub pool: PoolConfig,
    pub eval: EvalConfig,
    /// Students by name: `[students.4r] links = [...]`.
    pub students: BTreeMap<String, RobotConfig>,
    #[serde(default)]
    pub direct: DirectConfig,
    /// Steering for seconds (beyond the paper); absent: not measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering: Option<SteeringEval>,
    /// A second training phase for steering (beyond the paper); absent: the paper's TSL only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering_training: Option<SteeringTraining>,
}

/// A Circle run's config.
pub type LoadedConfig = Loaded<Config>;

/// A robot body: link lengths and the posture its IK keeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    pub links: Vec<f64>,
    /// Rest angle of the non-base joints; absent: the bend that reaches the task's middle radius.
    #[serde(default)]
    pub posture_bend: Option<f64>,
    #[serde(default = "default_posture_gain")]
    pub posture_gain: f64,
}

fn default_posture_gain() -> f64 {
    1.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeacherRobot {
    pub robot: String,
    pub links: Vec<f64>,
    #[serde(default)]
    pub posture_bend: Option<f64>,
    #[serde(default = "default_posture_gain")]
    pub posture_gain: f64,
}

impl TeacherRobot {
    pub fn body(&self) -> RobotConfig {
        RobotConfig { links: self.links.clone(), posture_bend: self.posture_bend, posture_gain: self.posture_gain }
    }
}

tsl_arm_task::impl_arm_settings!(
    Config,
    /// For Fig. 9's latent map.
    fn records_latent_means(&self) -> bool {
        true
    }
);

impl RunSettings for Config {
    fn validate(&self) -> Result<()> {
        if self.task != "circle" {
            bail!("field `task`: `{}` is not a Circle config (expected task = \"circle\")", self.task);
        }
        self.circle.validate().map_err(|e| anyhow::anyhow!("[circle]: {e}"))?;
        self.expert.validate().map_err(|e| anyhow::anyhow!("[expert]: {e}"))?;
        if self.students.is_empty() {
            bail!("[students]: name at least one student, e.g. [students.4r] links = [0.25, 0.25, 0.25, 0.25]");
        }
        self.validate_arm_tables()?;
        if let Some(s) = &self.pool.steering {
            if !(0.0..=1.0).contains(&s.share) {
                bail!("[pool] `steering.share` must lie in [0, 1]");
            }
            s.hand.validate().map_err(|e| anyhow::anyhow!("[pool] `steering.hand`: {e}"))?;
        }
        if self.pool.size == 0 {
            bail!("[pool]: size must be at least 1");
        }
        self.teacher_arm()?;
        for name in self.students.keys() {
            self.student_arm(name)?;
        }
        Ok(())
    }

    fn header(&self) -> RunHeader<'_> {
        RunHeader { out: &self.out, seed: self.seed, device: self.device }
    }
}

impl Config {
    fn arm(&self, name: &str, body: &RobotConfig, table: &str) -> Result<Arm> {
        Arm::new(
            name,
            body.links.clone(),
            body.posture_bend,
            self.circle.middle_radius() * body.links.iter().sum::<f64>(),
            body.posture_gain,
        )
        .map_err(|e| anyhow::anyhow!("[{table}] `links`: {e}"))
    }

    pub fn teacher_arm(&self) -> Result<Arm> {
        self.arm(&self.teacher.robot, &self.teacher.body(), "teacher")
    }

    pub fn student_arm(&self, name: &str) -> Result<Arm> {
        let Some(body) = self.students.get(name) else {
            let known: Vec<_> = self.students.keys().map(String::as_str).collect();
            bail!("no student `{name}` in the config (it has: {})", known.join(", "));
        };
        self.arm(name, body, &format!("students.{name}"))
    }
}
