//! What the transfer needs to know of a task: the [`TransferTask`] trait (the [`StartPool`] of
//! start pairs every task builds is in `start_pool.rs`).
//!
//! The training loop ([`train_student`](crate::train_student)) is the same for every task: draw a
//! batch of pairs, unroll the student `horizon` steps with the pair's code z, compare it at every
//! step with the frozen teacher's recorded path, and minimise the task's loss. A task says
//! - what the student's decoder state is (its width: joint angles, and whatever of the world
//!   both agents share, such as a ball's position and velocity),
//! - how that state steps under the student's action, differentiably,
//! - which task-space terms the loss compares at a step, and how they make the loss,
//! - how start pairs are made, and what the teacher's path stores per step.

use burn::tensor::{Device, Tensor};
use tsl_models::StepLoss;
use tsl_rng::Rng;

use crate::TransferError;
use crate::analytic_step::AnalyticLoss;
use crate::start_pool::StartPool;

/// A task the TSL can transfer a skill in. Batches are `[batch, width]` tensors.
pub trait TransferTask {
    /// What start pairs are made from (the frozen teacher decoder itself, or states the teacher
    /// visited while playing).
    type Source: ?Sized;
    /// What the loss compares at one step, for a batch.
    type Terms;
    /// The task's constants on the training device (the student's batched FK), made once per run.
    type Model: Sync;

    /// The student robot's name, for progress labels.
    fn student_name(&self) -> &str;

    /// Width of the student's decoder state: its decoder's input besides z.
    fn student_state_dim(&self) -> usize;

    /// Width of the student's action: its decoder's output. By default the state's (an arm's
    /// joint speeds for its joint angles).
    fn student_action_dim(&self) -> usize {
        self.student_state_dim()
    }

    /// Values the teacher's path stores per step of a pair (see [`StartPool::teacher_path`]).
    fn path_width(&self) -> usize;

    /// Start pairs for a horizon of `horizon` steps.
    fn start_pairs(&self, source: &Self::Source, horizon: usize, rng: &mut Rng) -> Result<StartPool, TransferError>;

    fn model(&self, device: &Device) -> Self::Model;

    /// The student's next decoder states from `state` and its `action` (differentiable in both).
    /// `next` is the teacher's path at the step reached, for what the action does not move (a
    /// ball).
    fn step(&self, model: &Self::Model, state: Tensor<2>, action: Tensor<2>, next: &Tensor<2>) -> Tensor<2>;

    /// The terms at one step: the student's `state` against the teacher's path `teacher` at the
    /// same step; `action` is the student's action that led there (`None` at the start).
    fn terms(
        &self,
        model: &Self::Model,
        state: Tensor<2>,
        action: Option<Tensor<2>>,
        teacher: Tensor<2>,
    ) -> Self::Terms;

    /// The loss of a batch from its terms at steps 0..=horizon, with named parts to record.
    fn loss(&self, terms: Vec<Self::Terms>, alpha_task: f64) -> StepLoss;

    /// The one-step loss in plain Rust with its action gradient written out, for
    /// `[transfer] gradient = "analytic"`; `None` (the default) where the task has none.
    fn analytic_loss(&self) -> Option<&dyn AnalyticLoss> {
        None
    }
}
