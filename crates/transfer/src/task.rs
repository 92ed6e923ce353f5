//! What the transfer needs to know of a task: the [`TransferTask`] trait, and the [`StartPool`]
//! of start pairs every task builds.
//!
//! The training loop ([`train_student`](crate::train_student)) is the same for every task: draw a
//! batch of pairs, unroll the student `horizon` steps with the pair's code z, compare it at every
//! step with the frozen teacher's recorded path, and minimise the task's loss. A task says
//! - what the student's decoder state is (its width; Circle: joint angles; Tennis: joint angles
//!   and the ball's position and velocity, the same for both agents),
//! - how that state steps under the student's action, differentiably,
//! - which task-space terms the loss compares at a step, and how they make the loss,
//! - how start pairs are made, and what the teacher's path stores per step.

use burn::tensor::{Device, Tensor};
use tsl_models::StepLoss;
use tsl_rng::Rng;

use crate::TransferError;
use crate::analytic_step::AnalyticLoss;

/// A task the TSL can transfer a skill in. Batches are `[batch, width]` tensors.
pub trait TransferTask {
    /// What start pairs are made from (Circle: the frozen teacher decoder; Tennis: states the
    /// teacher visited while playing).
    type Source: ?Sized;
    /// What the loss compares at one step, for a batch.
    type Terms;
    /// The task's constants on the training device (the student's batched FK), made once per run.
    type Model: Sync;

    /// The student robot's name, for progress labels.
    fn student_name(&self) -> &str;

    /// Width of the student's decoder state: its decoder's input besides z.
    fn student_state_dim(&self) -> usize;

    /// Width of the student's action: its decoder's output.
    fn student_action_dim(&self) -> usize;

    /// Values the teacher's path stores per step of a pair (see [`StartPool::teacher_path`]).
    fn path_width(&self) -> usize;

    /// Start pairs for a horizon of `horizon` steps.
    fn start_pairs(&self, source: &Self::Source, horizon: usize, rng: &mut Rng) -> Result<StartPool, TransferError>;

    fn model(&self, device: &Device) -> Self::Model;

    /// The student's next decoder states from `state` and its `action` (differentiable in both).
    /// `next` is the teacher's path at the step reached, for what the action does not move (the
    /// Tennis ball).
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

/// Start pairs with their codes and the teacher's path, row-major:
/// teacher `[size, teacher_state_dim]`, student `[size, student_state_dim]` (decoder states),
/// codes `[size, code_steps * latent_dim]`, teacher_path `[size, (horizon + 1) * path_width]` (what the
/// task's loss compares the student with at steps 0..=horizon; the teacher is frozen, so its path
/// is a constant of the pair and training never runs it).
#[derive(Debug, Clone, PartialEq)]
pub struct StartPool {
    pub teacher: Vec<f32>,
    pub student: Vec<f32>,
    pub codes: Vec<f32>,
    pub teacher_path: Vec<f32>,
    pub teacher_state_dim: usize,
    pub student_state_dim: usize,
    pub latent_dim: usize,
    /// 1: one code per pair, held for the whole horizon (the paper); `horizon`: a code per step
    /// (a pair recorded while z was being steered).
    pub code_steps: usize,
    pub horizon: usize,
    pub path_width: usize,
    /// Pairs whose student could not reach the teacher's task-space start within the task's
    /// tolerance. They are kept: they start apart, and Eq. 9 weighs them down by exp(-alpha d_0).
    pub unreachable: usize,
}

impl StartPool {
    pub fn len(&self) -> usize {
        self.teacher.len() / self.teacher_state_dim
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends `other`'s pairs (built for the same widths and horizon).
    pub fn append(&mut self, other: StartPool) -> Result<(), TransferError> {
        let shape = |p: &StartPool| {
            (p.teacher_state_dim, p.student_state_dim, p.latent_dim, p.code_steps, p.horizon, p.path_width)
        };
        if shape(self) != shape(&other) {
            return Err(TransferError::Config(format!(
                "cannot join start pools of shapes {:?} and {:?}",
                shape(self),
                shape(&other)
            )));
        }
        self.teacher.extend(other.teacher);
        self.student.extend(other.student);
        self.codes.extend(other.codes);
        self.teacher_path.extend(other.teacher_path);
        self.unreachable += other.unreachable;
        Ok(())
    }
}
