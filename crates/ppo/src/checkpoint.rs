//! PPO checkpoints: the policy's SafeTensors weights plus a JSON sidecar holding what is needed
//! to act (normaliser statistics) and to resume (config, env steps, reward scaler). Weights are
//! written first and both atomically; the sidecar names the weights by hash.

use std::path::Path;

use burn::tensor::Device;
use serde::{Deserialize, Serialize};
use tsl_artifacts::{read_json, write_json_atomic};
use tsl_models::{load_weights, save_weights};

use crate::PpoError;
use crate::config::PpoConfig;
use crate::normalizer::{RewardScaler, RunningNorm};
use crate::policy::Policy;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PpoCheckpointMeta {
    /// What the policy was trained on, e.g. "pendulum".
    pub label: String,
    pub config: PpoConfig,
    pub obs_dim: usize,
    pub action_dim: usize,
    pub env_steps: usize,
    pub updates: usize,
    /// `None` when the config does not normalise observations.
    pub obs_norm: Option<RunningNorm>,
    pub reward_scaler: Option<RewardScaler>,
    pub weights_file: String,
    pub weights_hash: String,
    /// Wall-clock seconds of training so far, summed over resumed sessions.
    #[serde(default)]
    pub train_seconds: f64,
    /// One entry per update so far.
    #[serde(default)]
    pub history: Vec<UpdateRecord>,
}

/// What one PPO update saw: the learning curve of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UpdateRecord {
    pub update: usize,
    pub env_steps: usize,
    /// Training seconds so far (all sessions).
    pub seconds: f64,
    /// Mean undiscounted training return and length of the last (up to) 100 finished games;
    /// NaN (null) before the first game ends.
    pub mean_return: Option<f64>,
    pub mean_length: Option<f64>,
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy: f64,
    pub approx_kl: f64,
}

/// Writes `policy` to `meta_path`'s `.safetensors` sibling and `meta` to `meta_path`.
pub fn save_policy(
    policy: &Policy,
    meta_path: &Path,
    mut meta: PpoCheckpointMeta,
) -> Result<PpoCheckpointMeta, PpoError> {
    (meta.weights_file, meta.weights_hash) = save_weights(policy, meta_path)?;
    write_json_atomic(meta_path, &meta)?;
    Ok(meta)
}

/// Reads a checkpoint, checking the weights against the sidecar's hash and the architecture.
pub fn load_policy(meta_path: &Path, device: &Device) -> Result<(Policy, PpoCheckpointMeta), PpoError> {
    let meta: PpoCheckpointMeta = read_json(meta_path)?;
    let policy = Policy::new(meta.obs_dim, meta.action_dim, &meta.config.hidden, meta.config.init_log_std, device);
    let policy = load_weights(policy, meta_path, &meta.weights_file, &meta.weights_hash)?;
    Ok((policy, meta))
}
