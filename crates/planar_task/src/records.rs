//! The run's context and the records its stages write (each stage's `records/NAME.json`): below
//! both the stages that write them and the summary, figures and report that read them.

use serde::{Deserialize, Serialize};
pub use tsl_arm_task::VaeRecord;

use crate::drift::DriftReport;
use crate::steering::SteeringReport;

/// The stages' context: a planar run's, of config `C`.
pub type Context<C> = tsl_pipeline::Context<C>;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExpertRecord {
    pub robot: String,
    pub samples: usize,
    pub seconds: f64,
}

/// A planar transfer's record.
pub type TransferRecord = tsl_arm_task::TransferRecord<TransferCurves>;

/// What a planar transfer records beside the TSL loss.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TransferCurves {
    /// Per step: the mean effector distance after the horizon / L.
    pub distance_ratio: Vec<f64>,
}

/// The drift and steering of one student and of its baselines, on identical starts and codes.
pub type StudentEval = tsl_arm_task::StudentEval<DriftReport, SteeringReport>;
