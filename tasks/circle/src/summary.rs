//! `summary.json`: the run's numbers in the shape other tools read (the output contract).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use tsl_report::Percentiles;

use crate::steering_summary::SteeringSummary;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub task: String,
    pub device: String,
    pub seed: u64,
    pub timings_s: Timings,
    pub teacher: TeacherSummary,
    pub students: BTreeMap<String, StudentSummary>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    pub expert: f64,
    pub teacher: f64,
    pub transfer: BTreeMap<String, f64>,
    pub eval: f64,
}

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
