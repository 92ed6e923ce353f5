//! Skill transfer with the Task-Specific Loss (Sect. 4.2 of the paper, Fig. 7 and 8).
//!
//! A student decoder for a robot with a different body learns from the frozen teacher decoder
//! alone: both agents start close in the task metric, decode the same code z, move through the
//! differentiable model, and the student is penalised when the task distance between them changes.
//!
//! - [`TransferTask`] (file `task.rs`): what a task tells the transfer (decoder states, the
//!   differentiable step, the loss terms, how start pairs are made) and the [`StartPool`].
//! - [`tsl_loss`] (file `tsl_loss.rs`): Eq. 5-10 and 12, Circle's Eq. 11-12, Tennis's Eq. 13.
//! - [`CircleTransfer`] and [`TennisTransfer`]: the two tasks; Tennis start pairs come from
//!   [`TeacherVisits`] the caller records while the frozen teacher plays.
//! - [`train_student`]: the distillation for any task, run in `tsl_models::fit`; with
//!   [`GradientKind::Analytic`] (file `analytic_step.rs`) a task's one-step loss is taken in plain
//!   Rust with its gradient written out ([`AnalyticLoss`]; Tennis's in `tennis_gradient.rs`).
//! - [`evaluate_drift`]: the Circle Fig. 10 measurement (effector distance after 10 shared
//!   commands).
//! - [`evaluate_steering`] (file `steering.rs`, beyond the paper): the same comparison while a
//!   simulated hand ([`HandConfig`], file `hand.rs`) moves z every step, for seconds, with the
//!   null-space share of each arm's joint speed.
//! - [`shadow_games`] and [`own_state_pairs`] (file `own_states.rs`, beyond the paper): Tennis
//!   pairs at the states the student reaches when the teacher's games are replayed on it, for
//!   DAgger-style rounds.
//! - [`JointMotion`]: the joint step of both tasks, in plain Rust and on tensors.
//! - CoachGAN (file `coachgan.rs`, the paper's Sect. 3): the baseline beside the TSL, a teacher
//!   GAN over the bat tip at contact and a student generator trained against its frozen critic;
//!   its data and interception test in `coachgan_isv.rs`.
//!
//! Depends on `kinematics` (FK, IK, differentiable FK), `models` (decoders, training loop,
//! the plain-Rust gradient), rayon (the analytic step's parts),
//! `envs` (arms and the Circle task's start region) and `rng`. The student never sees the expert
//! or its data.

mod analytic_step;
mod circle;
mod coachgan;
mod coachgan_isv;
mod evaluate;
mod hand;
mod motion;
mod own_states;
mod rollout;
mod steering;
mod student;
mod task;
mod tennis;
mod tennis_ball;
mod tennis_gradient;
mod tennis_pairs;
mod tsl_loss;

pub use analytic_step::{AnalyticLoss, GradientKind};
pub use circle::{CircleTransfer, DISTANCE_RATIO, PoolConfig, PoolSteering};
pub use coachgan::{
    AdversarialPair, CRITIC_LOSS, CoachGanConfig, GENERATOR_LOSS, GanTraining, IsvData, IsvScale, Proposal, Proposer,
    critic_shape, generator_shape, train_student_generator, train_teacher_pair,
};
pub use coachgan_isv::{Interception, IsvSample, crossed, intercept, isv_samples};
pub use evaluate::{DriftExample, DriftReport, evaluate_drift};
pub use hand::HandConfig;
pub use motion::JointMotion;
pub use own_states::{OwnStateLabel, Shadow, ShadowStats, TeacherGame, own_state_pairs, shadow_games};
pub use rollout::{decode_rollout, decode_steered};
pub use steering::{SteeringReport, evaluate_steering, null_space_share};
pub use student::{TransferConfig, refine_student, train_student};
pub use task::{StartPool, TransferTask};
pub use tennis::{BatPoint, TennisPairConfig, TennisRobot, TennisTerms, TennisTransfer, parts as tennis_parts};
pub use tennis_ball::{BallPhysics, IMPULSE_SMOOTHING};
pub use tennis_pairs::{TeacherVisits, lay_along, lead_posture};
pub use tsl_loss::{
    ClampGradient, GapTerm, TennisLoss, TennisWeights, action_magnitude_gap, closing_loss, effector_distance,
    tennis_loss, tsl_loss, wrapped_angle_distance,
};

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
mod coachgan_tests;
#[cfg(test)]
mod steering_tests;
#[cfg(test)]
mod tennis_gradient_tests;
#[cfg(test)]
mod tennis_tests;
#[cfg(test)]
mod tests;
