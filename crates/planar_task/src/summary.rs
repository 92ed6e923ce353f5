//! `summary.json`: the run's numbers in the shape other tools read (the output contract).

use serde::{Deserialize, Serialize};
use tsl_report::Percentiles;

use crate::steering_summary::SteeringSummary;

/// A planar run's `summary.json`.
pub type Summary = tsl_arm_task::Summary<TeacherSummary, StudentSummary>;
pub use tsl_arm_task::Timings;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeacherSummary {
    pub final_reconstruction_loss: f64,
    pub final_kl: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudentSummary {
    /// Effector distance after `eval.steps` shared commands / L, over `samples` starts.
    pub distance_ratio: Percentiles,
    pub random_init_distance_ratio: Percentiles,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub direct_vae_distance_ratio: Option<Percentiles>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub direct_vae_train_s: Option<f64>,
    /// The teacher effector's mean path length over the decoded actions / L.
    pub mean_travel_ratio: f64,
    pub samples: usize,
    pub steps: usize,
    pub horizon: usize,
    /// Steering for seconds (beyond the paper); absent when the config has no `[steering]`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub steering: Option<SteeringSummary>,
}
