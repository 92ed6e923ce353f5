//! Neural networks of `tsl` and the loop that trains them, on Burn 0.22.
//!
//! - [`Mlp`]: the tanh feed-forward block everything is built from; [`DenseMlp`] is its
//!   plain-Rust forward for fast rollouts, and with [`DenseMlp::backward`] (file
//!   `dense_gradient.rs`) its gradient, for losses whose output gradient is written by hand.
//!   [`tanh`] (file `activation.rs`) is a Burn backend extension: one fused pass forward and one
//!   backward on the CPU backends, Burn ops elsewhere.
//! - [`ConditionalVae`] and its [`Decoder`] (the assistive controller), with [`vae_loss`]
//!   (Eq. 1-4 of the paper).
//! - [`fit`]: the one training loop (Adam, schedule, NaN stop, progress); [`train_vae`] runs
//!   a VAE in it. [`batch_gradients`] (file `batch_parts.rs`) is its step's backward, on one
//!   thread or on several forked graphs over parts of the batch (`OptimConfig::threads`);
//!   [`term_gradients`] the same over terms of a loss (PPO's actor and critic).
//!   [`clip_global_norm`]: gradient clipping over all parameters (PyTorch's `clip_grad_norm_`).
//! - [`save_checkpoint`], [`load_cvae`], [`load_decoder`]: SafeTensors weights with checked
//!   metadata; [`param_ids`] / [`with_param_ids`] carry parameter ids across a checkpoint so a
//!   saved optimiser state ([`Trainer::state_bytes`]) resumes.
//! - [`DeviceKind`]: backend selection by name (`ndarray`, `flex`, GPU behind features; a GPU
//!   that cannot start is an error, not a panic); [`seeded`]: a model with its weights drawn
//!   from a seed, the same weights on every device.
//!
//! Depends on burn (and its `burn-flex` and `burn-ndarray` backends, for the fused tanh), rayon
//! (the pool of a step's parts) and the project's `artifacts` and `rng` crates; knows nothing of robots or tasks.

mod activation;
mod batch_parts;
mod checkpoint;
mod cvae;
mod dense;
mod dense_gradient;
mod device;
mod error;
mod grad_clip;
mod mlp;
mod optimizer_state;
mod param_ids;
mod step_loss;
mod tensors;
mod train;
mod vae_training;

pub use activation::{tanh, tanh_composite};
pub use batch_parts::{BatchPart, batch_gradients, term_gradients};
pub use checkpoint::{
    Architecture, CheckpointMeta, Expectation, canonical_safetensors, check_shapes, load_cvae, load_decoder,
    load_weights, save_checkpoint, save_weights, save_weights_as,
};
pub use cvae::{ConditionalVae, CvaeOutput, CvaeShape, Decoder, VaeLoss, vae_loss};
pub use dense::DenseMlp;
pub use dense_gradient::{DenseTrace, add_layer_gradients};
pub use device::{DeviceKind, seeded};
pub use error::ModelError;
pub use grad_clip::{clip_global_norm, global_grad_norm};
pub use mlp::{LayerWeights, Mlp, MlpShape, compose_affine_input};
pub use param_ids::{param_ids, with_param_ids};
pub use step_loss::{StepLoss, StepValues};
pub use tensors::{gather_rows, matrix, to_rows, to_vec};
pub use train::{
    OptimConfig, Parts, Printed, Progress, Silent, StepClock, StepRecord, Trainer, fit, fit_with_gradients,
};
pub use vae_training::{EpochLosses, PairData, VaeFit, VaeTrainingConfig, train_labelled_decoder, train_vae};

#[cfg(test)]
mod tests;
