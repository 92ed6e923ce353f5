//! Neural networks of `tsl` and the loop that trains them, on Burn 0.22.
//!
//! - [`Mlp`]: the tanh feed-forward block everything is built from; [`DenseMlp`] is its
//!   plain-Rust forward for fast rollouts.
//! - [`ConditionalVae`] and its [`Decoder`] (the assistive controller), with [`vae_loss`]
//!   (Eq. 1-4 of the paper).
//! - [`fit`]: the one training loop (Adam, schedule, NaN stop, progress); [`train_vae`] runs
//!   a VAE in it.
//! - [`save_checkpoint`], [`load_cvae`], [`load_decoder`]: SafeTensors weights with checked
//!   metadata.
//! - [`DeviceKind`]: backend selection by name (`ndarray`, `flex`, GPU behind features).
//!
//! Depends on burn and the project's `artifacts` and `rng` crates; knows nothing of robots or tasks.

mod checkpoint;
mod cvae;
mod dense;
mod device;
mod error;
mod mlp;
mod tensors;
mod train;
mod vae_training;

pub use checkpoint::{load_cvae, load_decoder, save_checkpoint, Architecture, CheckpointMeta, Expectation};
pub use cvae::{vae_loss, ConditionalVae, CvaeOutput, CvaeShape, Decoder, VaeLoss};
pub use dense::DenseMlp;
pub use device::DeviceKind;
pub use error::ModelError;
pub use mlp::{Mlp, MlpShape};
pub use tensors::{gather_rows, matrix, to_rows, to_vec};
pub use train::{fit, OptimConfig, Progress, Silent, StepLoss, StepRecord};
pub use vae_training::{train_vae, EpochLosses, PairData, VaeTrainingConfig};

#[cfg(test)]
mod tests;
