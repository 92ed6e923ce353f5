//! The records both arm tasks write: a VAE's (the teacher's and the direct ones') and the frame
//! of `summary.json`. Each task fills the frame with its own teacher and student summaries.

use std::collections::BTreeMap;

use anyhow::Result;
use serde::{Deserialize, Serialize};
use tsl_models::EpochLosses;
use tsl_pipeline::Context;

use crate::settings::ArmSettings;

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

impl VaeRecord {
    /// The line `tsl train-teacher` prints.
    pub fn line(&self) -> String {
        format!(
            "teacher: reconstruction {:.4}, KL {:.4}, {:.1} s",
            self.final_reconstruction_loss, self.final_kl, self.seconds
        )
    }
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

impl<T: Serialize, S: Serialize> Summary<T, S> {
    /// The summary of a run of `ctx`, written to its `summary.json`.
    pub fn write<C: ArmSettings>(
        ctx: &Context<C>,
        timings_s: Timings,
        teacher: T,
        students: BTreeMap<String, S>,
    ) -> Result<Self> {
        let summary = Self {
            task: ctx.settings().task().to_string(),
            device: ctx.device_kind.to_string(),
            seed: ctx.seed,
            timings_s,
            teacher,
            students,
        };
        tsl_artifacts::write_json_atomic(&ctx.dir.summary(), &summary)?;
        Ok(summary)
    }
}

/// Each stage's wall time (s); `transfer` by student.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    pub expert: f64,
    pub teacher: f64,
    pub transfer: BTreeMap<String, f64>,
    pub eval: f64,
}

impl Timings {
    /// The report's table of them: stage, seconds.
    pub fn rows(&self) -> Vec<Vec<String>> {
        let mut rows = vec![
            vec!["expert".into(), format!("{:.2}", self.expert)],
            vec!["teacher".into(), format!("{:.2}", self.teacher)],
        ];
        for (name, s) in &self.transfer {
            rows.push(vec![format!("transfer {name}"), format!("{s:.2}")]);
        }
        rows.push(vec!["eval".into(), format!("{:.2}", self.eval)]);
        rows
    }
}
