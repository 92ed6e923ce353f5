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

/// Writes `model`'s weights atomically to `meta_path`'s `.safetensors` sibling; returns that
/// file's name and content hash, for the caller's metadata.
pub fn save_weights<M: Module>(model: &M, meta_path: &Path) -> Result<(String, String), ModelError> {
    save_weights_as(model, &weights_path(meta_path))
}

/// Writes `model`'s weights atomically to `weights` (canonical SafeTensors); returns the file's
/// name and content hash. For checkpoints that name their data file per save (PPO's), so that a
/// kill between the data file and the sidecar leaves the old pair whole.
pub fn save_weights_as<M: Module>(model: &M, weights: &Path) -> Result<(String, String), ModelError> {
    let weights = weights.to_path_buf();
    let error = |e: &dyn std::fmt::Display| ModelError::Weights { path: weights.clone(), message: e.to_string() };
    let mut store = SafetensorsStore::from_bytes(None);
    model.save_into(&mut store).map_err(|e| error(&e))?;
    let bytes = canonical_safetensors(&store.get_bytes().map_err(|e| error(&e))?).map_err(|e| error(&e))?;
    write_atomic(&weights, &bytes)?;
    Ok((weights.file_name().unwrap_or_default().to_string_lossy().into_owned(), content_hash(&bytes)))
}

/// The same SafeTensors file with its JSON header's keys in sorted order. Burn writes the
/// header's `__metadata__` map in hash-map order, which differs from save to save: two identical
/// models gave different bytes and so different `weights_hash` values. The tensors and their
/// offsets (relative to the data) are unchanged; the header is padded with spaces to a multiple
/// of 8 bytes, as the format allows.
pub fn canonical_safetensors(bytes: &[u8]) -> Result<Vec<u8>, String> {
    let len = bytes.get(..8).ok_or("shorter than its 8-byte header length")?;
    let n = usize::try_from(u64::from_le_bytes(len.try_into().expect("8 bytes"))).unwrap_or(usize::MAX);
    let header = bytes.get(8..8usize.saturating_add(n)).ok_or("the header runs past the end of the file")?;
    // serde_json's map keeps keys sorted (the workspace does not turn on `preserve_order`).
    let value: serde_json::Value = serde_json::from_slice(header).map_err(|e| format!("header: {e}"))?;
    let mut text = serde_json::to_string(&value).map_err(|e| format!("header: {e}"))?;
    while text.len() % 8 != 0 {
        text.push(' ');
    }
    let mut out = Vec::with_capacity(bytes.len());
    out.extend_from_slice(&(text.len() as u64).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    out.extend_from_slice(&bytes[8 + n..]);
    Ok(out)
}

/// Reads the weights file `weights_file` next to `meta_path`, checks it against `weights_hash`
/// and loads it into `model`, refusing weights that do not fit its architecture.
pub fn load_weights<M: Module>(
    model: M,
    meta_path: &Path,
    weights_file: &str,
    weights_hash: &str,
) -> Result<M, ModelError> {
    let bytes = read_bytes(&meta_path.with_file_name(weights_file))?;
    check_field(meta_path, "weights_hash", &content_hash(&bytes).as_str(), &weights_hash)?;
    apply_weights(model, bytes, meta_path)
}

/// Saves `model` next to `meta_path` (weights in `*.safetensors`) and the metadata at `meta_path`.
/// `weights_file` and `weights_hash` of `meta` are filled in here.
pub fn save_checkpoint<M: Module>(
    model: &M,
    meta_path: &Path,
    mut meta: CheckpointMeta,
) -> Result<CheckpointMeta, ModelError> {
    (meta.weights_file, meta.weights_hash) = save_weights(model, meta_path)?;
    write_json_atomic(meta_path, &meta)?;
    Ok(meta)
}

/// The widest layer and the most weights a checkpoint may ask for: far beyond every model here,
/// far below what would exhaust memory when a damaged sidecar asks for a network to be built.
const MAX_WIDTH: usize = 1 << 16;
const MAX_WEIGHTS: usize = 1 << 26;

/// Refuses an architecture with a zero or absurd width before anything is allocated for it.
fn check_size(meta_path: &Path, architecture: &Architecture) -> Result<(), ArtifactError> {
    let shapes = match architecture {
        Architecture::Cvae(c) => vec![
            MlpShape::new(c.state_dim + c.action_dim, &[c.encoder_hidden, c.head_hidden], c.latent_dim),
            c.decoder_shape(),
        ],
        Architecture::Decoder(shape) => vec![shape.clone()],
    };
    check_shapes(meta_path, "architecture", &shapes)
}

/// Refuses networks, described by `field` of the sidecar `meta_path`, with a zero or absurd width
/// or too many weights in all, before anything is allocated for them.
pub fn check_shapes(meta_path: &Path, field: &str, shapes: &[MlpShape]) -> Result<(), ArtifactError> {
    let mut weights = 0usize;
    for shape in shapes {
        if shape.0.len() < 2 || shape.0.iter().any(|&w| w == 0 || w > MAX_WIDTH) {
            return Err(ArtifactError::invalid(meta_path, field, format!("widths {:?} out of range", shape.0)));
        }
        weights = shape.0.windows(2).fold(weights, |n, w| n.saturating_add(w[0].saturating_mul(w[1])));
    }
    if weights > MAX_WEIGHTS {
        return Err(ArtifactError::invalid(meta_path, field, format!("{weights} weights is too many")));
    }
    Ok(())
}

/// Reads the metadata and checks it against what the caller expects.
fn read_checked(meta_path: &Path, expect: &Expectation) -> Result<CheckpointMeta, ModelError> {
    let meta: CheckpointMeta = read_json(meta_path)?;
    check_size(meta_path, &meta.architecture)?;
    if let Some(task) = expect.task {
        check_field(meta_path, "task", &meta.task.as_str(), &task)?;
    }
    if let Some(robot) = expect.robot {
        check_field(meta_path, "robot", &meta.robot.as_str(), &robot)?;
    }
    if let Some(links) = expect.links {
        check_field(meta_path, "links", &meta.links.as_slice(), &links)?;
    }
    Ok(meta)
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
    let meta = read_checked(meta_path, expect)?;
    let Architecture::Cvae(shape) = &meta.architecture else {
        return Err(ArtifactError::invalid(meta_path, "architecture", "holds a decoder, expected a whole VAE").into());
    };
    let placeholder = ConditionalVae::new(shape, device);
    let model = load_weights(placeholder, meta_path, &meta.weights_file, &meta.weights_hash)?;
    Ok((model, meta))
}

/// Loads a decoder: a student's, or the decoder part of a VAE checkpoint (a teacher).
pub fn load_decoder(
    meta_path: &Path,
    expect: &Expectation,
    device: &Device,
) -> Result<(Decoder, CheckpointMeta), ModelError> {
    let meta = read_checked(meta_path, expect)?;
    let (file, hash) = (&meta.weights_file, &meta.weights_hash);
    let decoder = match &meta.architecture {
        Architecture::Cvae(shape) => {
            load_weights(ConditionalVae::new(shape, device), meta_path, file, hash)?.into_decoder()
        }
        Architecture::Decoder(shape) => load_weights(Decoder::new(shape, device), meta_path, file, hash)?,
    };
    Ok((decoder, meta))
}
