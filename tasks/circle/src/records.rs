//! The run's context and the records its stages write (each stage's `records/NAME.json`): below
//! both the stages that write them and the summary, figures and report that read them.

use serde::{Deserialize, Serialize};
pub use tsl_arm_task::VaeRecord;

use crate::drift::DriftReport;
use crate::steering_summary::SteeringEvals;

/// The stages' context: a Circle run's.
pub type Context = tsl_pipeline::Context<crate::config::Config>;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExpertRecord {
    pub robot: String,
    pub samples: usize,
    pub seconds: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TransferRecord {
    pub student: String,
    /// Pool building and training.
    pub seconds: f64,
    pub pool_seconds: f64,
    pub steps: usize,
    pub horizon: usize,
    /// The steering phase's steps and horizon, when the config has `[steering_training]`; its
    /// steps follow the first phase's in `loss` and `distance_ratio`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering_phase: Option<(usize, usize)>,
    pub final_loss: f64,
    /// Per step: TSL loss and mean effector distance after the horizon / L.
    pub loss: Vec<f64>,
    pub distance_ratio: Vec<f64>,
}

/// The drift of one student and of its baselines, on identical starts and codes.
pub struct StudentEval {
    pub name: String,
    pub tsl: DriftReport,
    pub random_init: DriftReport,
    pub direct: Option<DriftReport>,
    /// The steering evaluation, when the config has `[steering]`.
    pub steering: Option<SteeringEvals>,
}
