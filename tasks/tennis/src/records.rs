//! What a Tennis run's stages record (`records/NAME.json`) and the names they give its agents:
//! below both the stages that write them and the summary, figures and report that read them. The
//! run's context is here too, for the same reason.

mod assistive_games;

use serde::{Deserialize, Serialize};
use tsl_models::EpochLosses;

pub use assistive_games::{AgentGames, TennisEvalRecord, TipDistance};

use crate::config::{LatentSource, TennisRun};

/// What every Tennis stage gets: the run's settings, folder, device, seed and progress bars.
pub type Context = tsl_pipeline::Context<TennisRun>;

/// The name an agent has in the records and figures.
pub fn agent_name(kind: &str) -> String {
    format!("teacher {kind}")
}
pub const RANDOM_INIT: &str = "random init";

pub fn student_name(kind: &str, name: &str) -> String {
    format!("student {kind}/{name}")
}

pub fn random_student_name(name: &str) -> String {
    format!("random init {name}")
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NoisePoint {
    /// Standard deviation of the noise on every joint speed, rad/s.
    pub noise_std: f64,
    /// The bat tip's displacement per step that the noise caused, mean over the games' steps, cm.
    pub tip_noise_cm: f64,
    pub mean_bounces: f64,
}

/// What training one Tennis teacher measured (`records/teacher_KIND.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisTeacherRecord {
    pub kind: String,
    pub latent: LatentSource,
    pub seconds: f64,
    pub samples: usize,
    pub final_reconstruction_loss: f64,
    pub final_kl: f64,
    pub epochs: EpochLosses,
    /// z of a random batch of the data (Fig. 12 right): the encoder's means (`encoder`) or the
    /// standardised labels (`aim`).
    pub latent_batch: Vec<f32>,
    /// `aim`: z = (impact height - mean) / std over the training rows, in m.
    pub aim_scale: Option<AimScale>,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct AimScale {
    pub mean: f64,
    pub std: f64,
}

/// One point of a learning curve: the policy after `updates` updates on the same serves (no
/// clock, so two runs of a config write the same `curve.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    pub updates: usize,
    pub env_steps: usize,
    /// Wall contacts per 30 s game and the paper's reward per game, means over the games.
    pub mean_bounces: f64,
    pub mean_reward: f64,
}

/// One run: `boost` (the actor from the TSL student) or `scratch`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BoostRun {
    pub mode: String,
    pub seed: u64,
    pub curve: Vec<CurvePoint>,
    /// Env steps of the first curve point at 10 contacts per game, and at the 4R expert's.
    pub steps_to_10: Option<usize>,
    pub steps_to_expert: Option<usize>,
    pub train_s: f64,
}

/// `records/boost_NAME.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BoostRecord {
    pub student: String,
    pub teacher: String,
    /// Env steps of every run (calibration included).
    pub budget_env_steps: usize,
    /// The 4R expert's contacts per game (`expert.json`), the second goal.
    pub expert_mean_bounces: f64,
    pub runs: Vec<BoostRun>,
}
