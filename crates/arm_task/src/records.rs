//! The records both arm tasks write: a VAE's (the teacher's and the direct ones') and the frame
//! of `summary.json`. Each task fills the frame with its own teacher and student summaries.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use tsl_models::EpochLosses;

/// What training a VAE recorded (`records/teacher.json`, `records/direct_NAME.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct VaeRecord {
    pub robot: String,
    pub seconds: f64,
    /// For a direct VAE: the expert data generation time included in `seconds`.
    pub expert_seconds: f64,
    pub final_reconstruction_loss: f64,
    pub final_kl: f64,
    pub epochs: EpochLosses,
    /// Encoder means of a random batch of the data (Circle's Fig. 9, right); empty where a task
    /// draws no such figure.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub latent_means: Vec<Vec<f32>>,
}

/// `summary.json`: the run's numbers in the shape other tools read. `T` and `S` are the task's
/// teacher and student summaries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary<T, S> {
    pub task: String,
    pub device: String,
    pub seed: u64,
    pub timings_s: Timings,
    pub teacher: T,
    pub students: BTreeMap<String, S>,
}

/// Each stage's wall time (s); `transfer` by student.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    pub expert: f64,
    pub teacher: f64,
    pub transfer: BTreeMap<String, f64>,
    pub eval: f64,
}
