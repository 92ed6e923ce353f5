//! What the skeleton reads of an arm task: of its config ([`ArmSettings`]) and of its arms
//! ([`ArmBody`]), below every stage that reads them.

use tsl_models::VaeTrainingConfig;
use tsl_pipeline::RunSettings;

/// What the skeleton's stages read of an arm task's config.
pub trait ArmSettings: RunSettings {
    /// The config's `task` value, written into every checkpoint.
    fn task(&self) -> &str;
    fn teacher_training(&self) -> &VaeTrainingConfig;
    /// Whether a VAE's record keeps its encoder means of a random batch (for a figure of them).
    fn records_latent_means(&self) -> bool {
        false
    }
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
