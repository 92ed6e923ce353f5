//! Skill transfer with the Task-Specific Loss (Sect. 4.2 of the paper, Fig. 7 and 8), for any
//! task.
//!
//! A student decoder for a robot with a different body learns from the frozen teacher decoder
//! alone: both agents start close in the task metric, decode the same code z, move through the
//! differentiable model, and the student is penalised when the task distance between them changes.
//!
//! - [`TransferTask`] (file `task.rs`): what a task tells the transfer (decoder states, the
//!   differentiable step, the loss terms, how start pairs are made) and the [`StartPool`].
//! - [`tsl_loss`] (file `tsl_loss.rs`): Eq. 5-10 and 12. A task's own terms live with the task.
//! - [`train_student`]: the distillation for any task, run in `tsl_models::fit`; with
//!   [`GradientKind::Analytic`] (file `analytic_step.rs`) a task's one-step loss is taken in plain
//!   Rust with its gradient written out ([`AnalyticLoss`]).
//! - [`HandConfig`] (file `hand.rs`, beyond the paper): a simulated hand on a stick, codes z_t
//!   that change every step, for pools and evaluations that steer.
//! - [`EvalConfig`], [`SteeringEval`], [`DirectConfig`] (file `eval_settings.rs`): the evaluation
//!   settings every arm task's config shares.
//! - [`JointMotion`]: the joint step of a robot, in plain Rust and on tensors; rollouts of a
//!   decoder as a controller in `rollout.rs`.
//!
//! Depends on `kinematics` (FK, differentiable FK), `models` (decoders, training loop, the
//! plain-Rust gradient), rayon (the analytic step's parts), `envs` (arms) and `rng`. The student
//! never sees the expert or its data.

mod analytic_step;
mod eval_settings;
mod hand;
mod motion;
mod rollout;
mod start_pool;
mod student;
mod task;
#[doc(hidden)]
pub mod testing;
mod tsl_loss;

pub use analytic_step::{AnalyticLoss, GradientKind, StepRows};
pub use eval_settings::{DirectConfig, EvalConfig, SteeringEval};
pub use hand::HandConfig;
pub use motion::{JointMotion, JointStep};
pub use rollout::{decode_rollout, decode_steered, parallel_map, parallel_rollout, parallel_steered};
pub use start_pool::StartPool;
pub use student::{TransferConfig, refine_student, train_student};
pub use task::TransferTask;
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
