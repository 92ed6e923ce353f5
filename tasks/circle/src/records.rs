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

/// A Circle transfer's record.
pub type TransferRecord = tsl_arm_task::TransferRecord<TransferCurves>;

/// What a Circle transfer records beside the TSL loss.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TransferCurves {
    /// Per step: the mean effector distance after the horizon / L.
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
