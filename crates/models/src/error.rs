//! Errors of model construction, training and checkpoints.

#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{label}: training diverged at step {step}: {what} is NaN or infinite (lower the learning rate)")]
    NonFinite { label: String, step: usize, what: String },
    #[error("device `{0}` is not in this build: build it with `cargo build --release -p tsl-cli --features {0}`")]
    DeviceUnavailable(&'static str),
    #[error("device `{device}` cannot start: {reason}")]
    DeviceStart { device: &'static str, reason: String },
    #[error(transparent)]
    Artifact(#[from] tsl_artifacts::ArtifactError),
    #[error("{path}: cannot read the weights: {message}")]
    Weights { path: std::path::PathBuf, message: String },
    #[error("tensor read-back failed: {0}")]
    Tensor(String),
}
