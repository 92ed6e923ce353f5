//! The Circle run's TOML configuration (`task = "circle"`): every setting of the run. How configs
//! are read and checked is in `tsl_pipeline::settings`; what the stages read of it, in
//! [`tsl_planar_task::PlanarSettings`].

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::Result;
use serde::{Deserialize, Serialize};
use tsl_arm_task::SteeringTraining;
use tsl_envs::{Arm, ArmError, Dataset};
use tsl_models::{DeviceKind, VaeTrainingConfig};
use tsl_pipeline::settings::{Loaded, RunHeader, RunSettings};
use tsl_planar_task::{PlanarSettings, PoolConfig, RobotConfig, TeacherRobot};
use tsl_transfer::{DirectConfig, EvalConfig, SteeringEval, TransferConfig};

use crate::env::{CircleExpert, CircleTask};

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

tsl_arm_task::impl_arm_settings!(
    Config,
    /// For Fig. 9's latent map.
    fn records_latent_means(&self) -> bool {
        true
    }
);

impl PlanarSettings for Config {
    type Region = CircleTask;
    fn region(&self) -> &CircleTask {
        &self.circle
    }
    fn teacher(&self) -> &TeacherRobot {
        &self.teacher
    }
    fn students(&self) -> &BTreeMap<String, RobotConfig> {
        &self.students
    }
    fn pool(&self) -> &PoolConfig {
        &self.pool
    }
    fn validate_expert(&self) -> Result<(), String> {
        self.expert.validate()
    }
    fn expert_dataset(&self, arm: &Arm, seed: u64, config_hash: &str) -> Result<Dataset, ArmError> {
        self.expert.dataset(&self.circle, arm, seed, config_hash)
    }
}

impl RunSettings for Config {
    fn validate(&self) -> Result<()> {
        self.validate_planar()
    }

    fn header(&self) -> RunHeader<'_> {
        RunHeader { out: &self.out, seed: self.seed, device: self.device }
    }
}
