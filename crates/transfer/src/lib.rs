//! Skill transfer with the Task-Specific Loss (Sect. 4.2 of the paper, Fig. 7 and 8).
//!
//! A student decoder for a robot with a different body learns from the frozen teacher decoder
//! alone: both agents start close in the task metric, decode the same code z, move through the
//! differentiable model, and the student is penalised when the task distance between them changes.
//!
//! - [`TransferTask`] (file `task.rs`): what a task tells the transfer (decoder states, the
//!   differentiable step, the loss terms, how start pairs are made) and the [`StartPool`].
//! - [`tsl_loss`] (file `tsl_loss.rs`): Eq. 5-10 and 12.
//! - [`CircleTransfer`]: the Circle task.
//! - [`train_student`]: the distillation for any task, run in `tsl_models::fit`.
//! - [`evaluate_drift`]: the Circle Fig. 10 measurement (effector distance after 10 shared
//!   commands).
//! - [`JointMotion`]: the joint step of both tasks, in plain Rust and on tensors.
//!
//! Depends on `kinematics` (differentiable FK), `models` (decoders, training loop),
//! `envs` (arms and the Circle task's start region) and `rng`. The student never sees the expert
//! or its data.

mod circle;
mod evaluate;
mod motion;
mod rollout;
mod student;
mod task;
mod tsl_loss;

pub use circle::{CircleTransfer, DISTANCE_RATIO, PoolConfig};
pub use evaluate::{DriftExample, DriftReport, evaluate_drift};
pub use motion::JointMotion;
pub use rollout::decode_rollout;
pub use student::{TransferConfig, train_student};
pub use task::{StartPool, TransferTask};
pub use tsl_loss::{effector_distance, tsl_loss};

#[derive(Debug, thiserror::Error)]
pub enum TransferError {
    #[error(transparent)]
    Arm(#[from] tsl_envs::ArmError),
    #[error(transparent)]
    Model(#[from] tsl_models::ModelError),
    #[error("{0}")]
    Config(String),
}

#[cfg(test)]
mod tests;
