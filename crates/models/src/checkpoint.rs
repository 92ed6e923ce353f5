//! Checkpoints: SafeTensors weights plus a JSON sidecar of metadata that is checked on load.
//!
//! `NAME.json` holds what the weights are for (task, robot, link lengths, widths, the hash of the
//! config that made them and of the weights file); `NAME.safetensors` holds the weights. Both are
//! written atomically, weights first, so a crash never leaves metadata pointing at missing or
//! foreign weights; a mismatch between the two is caught by the weights hash.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::store::{ModuleSnapshot, SafetensorsStore};
use burn::tensor::Device;
use serde::{Deserialize, Serialize};
use tsl_artifacts::{ArtifactError, check_field, content_hash, read_bytes, read_json, write_atomic, write_json_atomic};

use crate::ModelError;
use crate::cvae::{ConditionalVae, CvaeShape, Decoder};
use crate::mlp::MlpShape;

/// What network a checkpoint holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "shape", rename_all = "snake_case")]
pub enum Architecture {
    /// A whole conditional VAE (a teacher, or a robot's own directly trained VAE).
    Cvae(CvaeShape),
    /// A decoder alone (a TSL student).
    Decoder(MlpShape),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointMeta {
    pub task: String,
    /// The robot's name in the config, e.g. "5r".
    pub robot: String,
    pub links: Vec<f64>,
    pub latent_dim: usize,
    pub architecture: Architecture,
    /// Hash of the config text that produced the model.
    pub config_hash: String,
    /// Who made it: "teacher", "tsl", "direct".
    pub trained_by: String,
    pub weights_file: String,
    pub weights_hash: String,
}

/// What a caller expects of a checkpoint it loads; `None` fields are not checked.
#[derive(Debug, Clone, Default)]
pub struct Expectation<'a> {
    pub task: Option<&'a str>,
    pub robot: Option<&'a str>,
    pub links: Option<&'a [f64]>,
}

fn weights_path(meta_path: &Path) -> PathBuf {
    meta_path.with_extension("safetensors")
}

/// Saves `model` next to `meta_path` (weights in `*.safetensors`) and the metadata at `meta_path`.
/// `weights_file` and `weights_hash` of `meta` are filled in here.
pub fn save_checkpoint<M: Module>(
    model: &M,
    meta_path: &Path,
    mut meta: CheckpointMeta,
) -> Result<CheckpointMeta, ModelError> {
    let weights = weights_path(meta_path);
    let mut store = SafetensorsStore::from_bytes(None);
    model.save_into(&mut store).map_err(|e| ModelError::Weights { path: weights.clone(), message: e.to_string() })?;
    let bytes = store.get_bytes().map_err(|e| ModelError::Weights { path: weights.clone(), message: e.to_string() })?;
    write_atomic(&weights, &bytes)?;
    meta.weights_file = weights.file_name().unwrap_or_default().to_string_lossy().into_owned();
    meta.weights_hash = content_hash(&bytes);
    write_json_atomic(meta_path, &meta)?;
    Ok(meta)
}

/// Reads and checks the metadata and returns it with the verified weight bytes.
fn read_checked(meta_path: &Path, expect: &Expectation) -> Result<(CheckpointMeta, Vec<u8>), ModelError> {
    let meta: CheckpointMeta = read_json(meta_path)?;
    if let Some(task) = expect.task {
        check_field(meta_path, "task", &meta.task.as_str(), &task)?;
    }
    if let Some(robot) = expect.robot {
        check_field(meta_path, "robot", &meta.robot.as_str(), &robot)?;
    }
    if let Some(links) = expect.links {
        check_field(meta_path, "links", &meta.links.as_slice(), &links)?;
    }
    let weights = meta_path.with_file_name(&meta.weights_file);
    let bytes = read_bytes(&weights)?;
    check_field(meta_path, "weights_hash", &content_hash(&bytes), &meta.weights_hash)?;
    Ok((meta, bytes))
}

fn apply_weights<M: Module>(mut model: M, bytes: Vec<u8>, path: &Path) -> Result<M, ModelError> {
    let mut store = SafetensorsStore::from_bytes(Some(bytes));
    let result = model
        .load_from(&mut store)
        .map_err(|e| ModelError::Weights { path: path.to_path_buf(), message: e.to_string() })?;
    if !result.errors.is_empty() || !result.missing.is_empty() {
        return Err(ModelError::Weights {
            path: path.to_path_buf(),
            message: format!("weights do not fit the architecture: {result}"),
        });
    }
    Ok(model)
}

/// Loads a whole conditional VAE.
pub fn load_cvae(
    meta_path: &Path,
    expect: &Expectation,
    device: &Device,
) -> Result<(ConditionalVae, CheckpointMeta), ModelError> {
    let (meta, bytes) = read_checked(meta_path, expect)?;
    let Architecture::Cvae(shape) = &meta.architecture else {
        return Err(ArtifactError::invalid(meta_path, "architecture", "holds a decoder, expected a whole VAE").into());
    };
    let model = apply_weights(ConditionalVae::new(shape, device), bytes, meta_path)?;
    Ok((model, meta))
}

/// Loads a decoder: a student's, or the decoder part of a VAE checkpoint (a teacher).
pub fn load_decoder(
    meta_path: &Path,
    expect: &Expectation,
    device: &Device,
) -> Result<(Decoder, CheckpointMeta), ModelError> {
    let (meta, bytes) = read_checked(meta_path, expect)?;
    let decoder = match &meta.architecture {
        Architecture::Cvae(shape) => {
            apply_weights(ConditionalVae::new(shape, device), bytes, meta_path)?.into_decoder()
        }
        Architecture::Decoder(shape) => apply_weights(Decoder::new(shape, device), bytes, meta_path)?,
    };
    Ok((decoder, meta))
}
