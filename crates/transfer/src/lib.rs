//! Skill transfer with the Task-Specific Loss (Sect. 4.2 of the paper, Fig. 7 and 8).
//!
//! A student decoder for a robot with a different body learns from the frozen teacher decoder
//! alone: both agents start close in the task metric, decode the same code z, move through the
//! differentiable model, and the student is penalised when the task distance between them changes.
//!
//! - [`tsl_loss`] (file `tsl_loss.rs`): Eq. 5-10 and 12.
//! - [`StartPool`]: how teacher and student start states are drawn.
//! - [`train_student`]: the distillation, run in `tsl_models::fit`.
//! - [`evaluate_drift`]: the Fig. 10 measurement (effector distance after 10 shared commands).
//!
//! Depends on `kinematics` (differentiable FK), `models` (decoders, training loop), `envs`
//! (arms and the task's start region) and `rng`. The student never sees the expert or its data.

mod evaluate;
mod rollout;
mod start_states;
mod student;
mod tsl_loss;

pub use evaluate::{DriftExample, DriftReport, evaluate_drift};
pub use rollout::decode_rollout;
pub use start_states::{PoolConfig, StartPool};
pub use student::{DISTANCE_RATIO, TransferConfig, train_student};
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
