//! PPO checkpoints: the policy's SafeTensors weights, Adam's state (burnpack) and a JSON sidecar
//! holding what is needed to act (normaliser statistics) and to resume (config, env steps, reward
//! scaler). Adam's state names the parameters by their place in the policy; checkpoints written
//! before that list the parameter ids that key it.
//!
//! Each save writes its two data files under names of their own, `NAME.uUPDATES.safetensors` and
//! `NAME.uUPDATES.optim.bpk`, then the sidecar `NAME.json` that names them with their hashes, each
//! atomically; only then are the previous save's data files removed. A training run is resumed
//! from this checkpoint, so a kill between two of the writes must leave a whole one: with fixed
//! data-file names, a SIGKILL after the new optimiser file but before the new sidecar left an
//! `optimizer_hash` mismatch, and the rerun refused to resume (found by killing a real
//! `tsl train-expert`).

use std::path::{Path, PathBuf};

use burn::tensor::Device;
use serde::{Deserialize, Serialize};
use tsl_artifacts::{ArtifactError, check_field, content_hash, read_bytes, read_json, write_atomic, write_json_atomic};
use tsl_models::{MlpShape, Trainer, check_shapes, load_weights, param_ids, save_weights_as, with_param_ids};

use crate::PpoError;
use crate::config::PpoConfig;
use crate::normalizer::{RewardScaler, RunningNorm};
use crate::policy::Policy;

/// One point of a run's evaluation curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalPoint {
    pub update: usize,
    pub env_steps: usize,
    /// What the selection's scorer returned (higher is better).
    pub score: f64,
}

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
    /// The evaluation curve of a run trained with a selection (`Ppo::train_selecting`); empty
    /// otherwise, and left out of the JSON then.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub evaluations: Vec<EvalPoint>,
    /// Ids of the policy's parameters in visit order, in checkpoints whose Adam state is keyed
    /// by them (written before `optimizer_by_place`): a resumed policy takes them back. Empty
    /// otherwise.
    #[serde(default)]
    pub param_ids: Vec<u64>,
    /// Adam's state names the parameters by their place in visit order (not by Burn's ids, which
    /// Burn draws from the OS), so the file is the same bytes run after run.
    #[serde(default)]
    pub optimizer_by_place: bool,
    /// Adam's state beside the sidecar and its content hash; empty when the checkpoint has none
    /// (older checkpoints), and a resume then starts Adam afresh.
    #[serde(default)]
    pub optimizer_file: String,
    #[serde(default)]
    pub optimizer_hash: String,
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

/// Writes `policy` to `meta_path`'s data file for `meta.updates`, then `meta` to `meta_path`, then
/// removes the data files of earlier saves.
pub fn save_policy(
    policy: &Policy,
    meta_path: &Path,
    mut meta: PpoCheckpointMeta,
) -> Result<PpoCheckpointMeta, PpoError> {
    (meta.weights_file, meta.weights_hash) = save_weights_as(policy, &data_path(meta_path, meta.updates, WEIGHTS))?;
    write_json_atomic(meta_path, &meta)?;
    remove_stale_data(meta_path, &meta)?;
    Ok(meta)
}

const WEIGHTS: &str = "safetensors";
const OPTIMIZER: &str = "optim.bpk";

/// `NAME.uUPDATES.EXT` beside the sidecar `NAME.json`.
fn data_path(meta_path: &Path, updates: usize, extension: &str) -> PathBuf {
    meta_path.with_extension(format!("u{updates:06}.{extension}"))
}

/// Removes the data files beside `meta_path` of its own kind (`NAME.*.safetensors`,
/// `NAME.*.optim.bpk`, and the fixed-name `NAME.safetensors` of older checkpoints) that `meta`
/// does not name: those of earlier saves, and of a save killed before its sidecar.
fn remove_stale_data(meta_path: &Path, meta: &PpoCheckpointMeta) -> Result<(), PpoError> {
    let (Some(dir), Some(stem)) = (meta_path.parent(), meta_path.file_stem().and_then(|s| s.to_str())) else {
        return Ok(());
    };
    let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
    let listing = std::fs::read_dir(dir).map_err(|e| ArtifactError::io(dir, e))?;
    for entry in listing.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let ours = name.strip_prefix(stem).is_some_and(|rest| {
            rest.starts_with('.') && [WEIGHTS, OPTIMIZER].iter().any(|ext| rest.ends_with(&format!(".{ext}")))
        });
        if ours && name != meta.weights_file && name != meta.optimizer_file {
            std::fs::remove_file(entry.path()).map_err(|e| ArtifactError::io(&entry.path(), e))?;
        }
    }
    Ok(())
}

/// Reads a checkpoint, checking the weights against the sidecar's hash and the architecture; the
/// policy gets the saved parameter ids when the sidecar has them.
pub fn load_policy(meta_path: &Path, device: &Device) -> Result<(Policy, PpoCheckpointMeta), PpoError> {
    let meta: PpoCheckpointMeta = read_json(meta_path)?;
    let (obs, act, hidden) = (meta.obs_dim, meta.action_dim, &meta.config.hidden);
    let shapes = [MlpShape::new(obs, meta.config.actor_widths(), act), MlpShape::new(obs, hidden, 1)];
    check_shapes(meta_path, "obs_dim, action_dim, config.hidden, config.actor_hidden", &shapes)?;
    if let Some(norm) = &meta.obs_norm
        && (norm.mean.len() != obs || norm.var.len() != obs)
    {
        let (m, v) = (norm.mean.len(), norm.var.len());
        return Err(ArtifactError::invalid(
            meta_path,
            "obs_norm",
            format!("{m} means, {v} variances for {obs} inputs"),
        )
        .into());
    }
    let c = &meta.config;
    let policy = Policy::new(obs, act, c.actor_widths(), hidden, c.init_log_std, device);
    let mut policy = load_weights(policy, meta_path, &meta.weights_file, &meta.weights_hash)?;
    if !meta.param_ids.is_empty() {
        // `with_param_ids` refuses a count that does not fit the policy; name the file and field.
        policy =
            with_param_ids(policy, &meta.param_ids).map_err(|e| ArtifactError::invalid(meta_path, "param_ids", e))?;
    }
    Ok((policy, meta))
}

/// Writes `optimizer`'s state atomically to `meta_path`'s optimiser file for `updates`; returns
/// that file's name and content hash, for the sidecar.
pub(crate) fn save_optimizer(
    optimizer: &Trainer,
    policy: &Policy,
    meta_path: &Path,
    updates: usize,
) -> Result<(String, String), PpoError> {
    let path = data_path(meta_path, updates, OPTIMIZER);
    let bytes = optimizer.state_bytes_by_place(&param_ids(policy))?;
    write_atomic(&path, &bytes)?;
    Ok((path.file_name().unwrap_or_default().to_string_lossy().into_owned(), content_hash(&bytes)))
}

/// Loads the optimiser state `meta` names into `optimizer` for `policy` (from [`load_policy`]),
/// checking it against `optimizer_hash`; does nothing for a checkpoint without one.
pub(crate) fn load_optimizer(
    optimizer: &mut Trainer,
    policy: &Policy,
    meta_path: &Path,
    meta: &PpoCheckpointMeta,
) -> Result<(), PpoError> {
    if meta.optimizer_file.is_empty() {
        return Ok(());
    }
    let bytes = read_bytes(&meta_path.with_file_name(&meta.optimizer_file))?;
    check_field(meta_path, "optimizer_hash", &content_hash(&bytes).as_str(), &meta.optimizer_hash.as_str())?;
    let invalid = |e| ArtifactError::invalid(meta_path, "optimizer_file", e);
    if meta.optimizer_by_place {
        optimizer.load_state_by_place(bytes, &param_ids(policy)).map_err(invalid)?;
        return Ok(());
    }
    if meta.param_ids.is_empty() {
        return Err(
            ArtifactError::invalid(meta_path, "param_ids", "empty, but the optimiser state is keyed by them").into()
        );
    }
    optimizer.load_state(bytes).map_err(invalid)?;
    Ok(())
}
