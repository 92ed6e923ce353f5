//! What the skeleton reads of an arm task: of its config ([`ArmSettings`], with the tables
//! every arm task has and the checks they take) and of its arms ([`ArmBody`]), below every
//! stage that reads them, and of their effectors ([`ArmEffector`]).

use anyhow::{Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use tsl_models::{OptimConfig, VaeTrainingConfig};
use tsl_pipeline::RunSettings;
use tsl_transfer::{DirectConfig, EvalConfig, GradientKind, HandConfig, SteeringEval, TransferConfig};

/// What the skeleton's stages read of an arm task's config.
pub trait ArmSettings: RunSettings {
    /// The config's `task` value, written into every checkpoint.
    fn task(&self) -> &str;
    fn teacher_training(&self) -> &VaeTrainingConfig;
    fn transfer(&self) -> &TransferConfig;
    fn eval(&self) -> &EvalConfig;
    /// `[direct]`: whether each student also gets a VAE of its own expert's data.
    fn direct(&self) -> &DirectConfig;
    /// `[steering]`, where the config has one.
    fn steering(&self) -> Option<&SteeringEval>;
    /// `[steering_training]`, where the config has one.
    fn steering_training(&self) -> Option<&SteeringTraining>;
    /// Whether a VAE's record keeps its encoder means of a random batch (for a figure of them).
    fn records_latent_means(&self) -> bool {
        false
    }

    /// The checks of the tables every arm task has; a task's `validate` adds its own.
    fn validate_arm_tables(&self) -> Result<()> {
        self.transfer().validate().map_err(|e| anyhow!("[transfer]: {e}"))?;
        if self.transfer().gradient == GradientKind::Analytic {
            bail!(
                "[transfer] `gradient`: \"analytic\" is written for the Tennis loss only; {} takes \"autodiff\"",
                self.task()
            );
        }
        let training = self.teacher_training();
        if training.latent_dim == 0 || training.epochs == 0 {
            bail!("[teacher_training]: latent_dim and epochs must be at least 1");
        }
        if self.eval().samples == 0 || self.eval().steps == 0 {
            bail!("[eval]: samples and steps must be at least 1");
        }
        if let Some(steering) = self.steering() {
            if steering.samples == 0 || steering.steps == 0 {
                bail!("[steering]: samples and steps must be at least 1");
            }
            steering.hand.validate().map_err(|e| anyhow!("[steering] `hand`: {e}"))?;
        }
        if let Some(phase) = self.steering_training() {
            phase.validate().map_err(|e| anyhow!("[steering_training] {e}"))?;
        }
        Ok(())
    }
}

/// Implements [`ArmSettings`] for a task's config struct whose tables every arm task has keep
/// their usual names (`task`, `teacher_training`, `transfer`, `eval`, `direct`, `steering`,
/// `steering_training`). Items after the type (a default method overridden) go into the impl.
/// A macro, not a shared struct: a config keeps `#[serde(deny_unknown_fields)]`, which serde
/// cannot combine with `flatten`, and its key order, which is its hash.
#[macro_export]
macro_rules! impl_arm_settings {
    ($config:ty $(, $item:item)* $(,)?) => {
        impl $crate::settings::ArmSettings for $config {
            fn task(&self) -> &str {
                &self.task
            }
            fn teacher_training(&self) -> &$crate::settings::macro_support::VaeTrainingConfig {
                &self.teacher_training
            }
            fn transfer(&self) -> &$crate::settings::macro_support::TransferConfig {
                &self.transfer
            }
            fn eval(&self) -> &$crate::settings::macro_support::EvalConfig {
                &self.eval
            }
            fn direct(&self) -> &$crate::settings::macro_support::DirectConfig {
                &self.direct
            }
            fn steering(&self) -> Option<&$crate::settings::macro_support::SteeringEval> {
                self.steering.as_ref()
            }
            fn steering_training(&self) -> Option<&$crate::settings::SteeringTraining> {
                self.steering_training.as_ref()
            }
            $($item)*
        }
    };
}

/// The types [`impl_arm_settings`] names.
#[doc(hidden)]
pub mod macro_support {
    pub use tsl_models::VaeTrainingConfig;
    pub use tsl_transfer::{DirectConfig, EvalConfig, SteeringEval, TransferConfig};
}

/// `[steering_training]`: after the one-step TSL, Eq. 12 unrolled over `horizon` actions of a
/// z moved every step by the hand, from pairs of a pool of its own that start together (beyond
/// the paper). The student goes on from the one-step one with a fresh optimiser.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringTraining {
    pub steps: usize,
    pub batch: usize,
    pub horizon: usize,
    /// Start pairs of the phase (each with its own code sequence).
    pub pool_size: usize,
    /// Pairs start after up to this many steered steps of the teacher (0: on its starts).
    #[serde(default)]
    pub max_steps: usize,
    /// Share of the pool that holds one z over the horizon; the rest are steered.
    #[serde(default)]
    pub held_share: f64,
    #[serde(default)]
    pub hand: HandConfig,
    pub optim: OptimConfig,
}

impl SteeringTraining {
    /// The phase's training settings: the TSL's weight and the student's widths are the first
    /// phase's.
    pub fn training(&self, first: &TransferConfig) -> TransferConfig {
        TransferConfig {
            steps: self.steps,
            batch: self.batch,
            horizon: self.horizon,
            optim: self.optim.clone(),
            ..first.clone()
        }
    }

    pub fn validate(&self) -> Result<(), String> {
        if self.steps == 0 || self.batch == 0 || self.horizon == 0 || self.pool_size == 0 {
            return Err("steps, batch, horizon and pool_size must be at least 1".into());
        }
        if !(0.0..=1.0).contains(&self.held_share) {
            return Err("`held_share`: must lie in [0, 1]".into());
        }
        self.hand.validate().map_err(|e| format!("`hand`: {e}"))
    }
}

/// The default of every arm task's `posture_gain`: an arm's pull to its rest posture, 1/s.
pub fn default_posture_gain() -> f64 {
    1.0
}

/// What the stages read of an arm: its name, its joints and its body (the numbers a dataset
/// and a checkpoint are checked against).
pub trait ArmBody {
    fn name(&self) -> &str;
    fn dof(&self) -> usize;
    fn body(&self) -> Vec<f64>;
}

/// The planar arms of Circle: their links are their body.
impl ArmBody for tsl_envs::Arm {
    fn name(&self) -> &str {
        &self.name
    }
    fn dof(&self) -> usize {
        tsl_envs::Arm::dof(self)
    }
    fn body(&self) -> Vec<f64> {
        self.chain.links().to_vec()
    }
}

/// An arm's effector as the skeleton reads it: the target another arm is put on (the teacher's
/// pairs, a switch in the live scene), and the values a teacher's path stores per step (the
/// transfer task's `path_width` of them).
pub trait ArmEffector: ArmBody {
    type Target;
    fn target(&self, q: &[f64]) -> Self::Target;
    fn path_row(&self, q: &[f64], row: &mut Vec<f32>);
}

/// The planar arms of Circle: the effector point, and its x, y along the path.
impl ArmEffector for tsl_envs::Arm {
    type Target = [f64; 2];
    fn target(&self, q: &[f64]) -> [f64; 2] {
        self.chain.effector(q)
    }
    fn path_row(&self, q: &[f64], row: &mut Vec<f32>) {
        let e = self.chain.effector(q);
        row.extend([e[0] as f32, e[1] as f32]);
    }
}
