//! A TSL training step without Burn's autodiff graph: the student's forward and backward in
//! plain Rust ([`DenseMlp::forward_trace`], [`DenseMlp::backward`]) around a task's loss whose
//! gradient with respect to the student's action is written out by hand ([`AnalyticLoss`]).
//!
//! For a horizon of one step the whole differentiable path (decoder, joint step, forward
//! kinematics, Eq. 13) is small and fixed, so the graph, the allocation and the dispatch of every
//! one of its Burn operations cost more than its arithmetic. Selected by
//! `[transfer] gradient = "analytic"` ([`GradientKind`]); the optimiser, schedule and NaN stop
//! stay those of `tsl_models::fit_with_gradients`. The batch is split into
//! `optim.threads` parts, one per rayon thread, and their gradients are summed in part order,
//! so a run gives the same bits every time.

use burn::optim::GradientsParams;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tsl_models::{BatchPart, Decoder, DenseMlp, LayerWeights, ModelError, StepValues, add_layer_gradients};

use crate::start_pool::StartPool;

/// How a transfer step's gradient is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GradientKind {
    /// Burn's autodiff of the task's tensor loss (every task, every horizon).
    #[default]
    Autodiff,
    /// [`AnalyticLoss`] and the plain-Rust backward (tasks that have one, horizon 1).
    Analytic,
}

/// A task's one-step loss in plain Rust, with its gradient with respect to the student's action.
pub trait AnalyticLoss: Sync {
    /// The names of the parts [`sums`](Self::sums) gives, in its order (the task's tensor
    /// loss's parts).
    fn part_names(&self) -> Vec<&'static str>;

    /// For the pairs of `step`, returns the sums over them of each pair's loss and of each part
    /// (each part is a mean over the batch of a per-pair value), and writes the gradient of the
    /// summed loss with respect to each action into `action_grad` (`[rows, action_dim]`).
    fn sums(&self, step: StepRows<'_>, alpha_task: f64, action_grad: &mut [f32]) -> (f64, Vec<f64>);
}

/// One step's inputs for `rows` pairs, row-major: the student's start states
/// `[rows, state_dim]`, the teacher's path at steps 0 and 1 `[rows, 2 * path_width]` and the
/// student's actions `[rows, action_dim]`.
#[derive(Debug, Clone, Copy)]
pub struct StepRows<'a> {
    pub start: &'a [f32],
    pub path: &'a [f32],
    pub action: &'a [f32],
}

/// The loss values and parameter gradients of one step on the pairs `rows` of `pool`: the mean
/// loss over the rows, as the tensor loss's, in `parts` parts on rayon's threads.
pub(crate) fn analytic_gradients(
    loss: &dyn AnalyticLoss,
    student: &Decoder,
    pool: &StartPool,
    rows: &[usize],
    alpha_task: f64,
    parts: usize,
) -> Result<(StepValues, GradientsParams), ModelError> {
    let dense = DenseMlp::from_mlp(student.mlp());
    let scale = 1.0 / rows.len() as f32;
    let count = parts.max(1);
    let results: Vec<(f64, Vec<f64>, Vec<LayerWeights>)> = (0..count)
        .into_par_iter()
        .map(|index| {
            let rows = &rows[BatchPart { index, count }.rows(rows.len())];
            part_gradients(loss, &dense, pool, rows, alpha_task, scale)
        })
        .collect();
    let mut results = results.into_iter();
    let (mut total, mut sums, mut grads) = results.next().expect("at least one part");
    for (t, s, g) in results {
        total += t;
        sums.iter_mut().zip(&s).for_each(|(a, b)| *a += b);
        add_layer_gradients(&mut grads, &g);
    }
    let n = rows.len() as f64;
    let values =
        StepValues { total: total / n, parts: loss.part_names().into_iter().zip(sums.iter().map(|s| s / n)).collect() };
    Ok((values, student.mlp().gradients(&grads)))
}

/// One part's sums and gradients (the action gradient scaled by `scale`, 1 / the whole batch).
fn part_gradients(
    loss: &dyn AnalyticLoss,
    dense: &DenseMlp,
    pool: &StartPool,
    rows: &[usize],
    alpha_task: f64,
    scale: f32,
) -> (f64, Vec<f64>, Vec<LayerWeights>) {
    let (latent, ns, width) = (pool.latent_dim, pool.student_state_dim, pool.path_width);
    let mut input = Vec::with_capacity(rows.len() * (latent + ns));
    let mut start = Vec::with_capacity(rows.len() * ns);
    let mut path = Vec::with_capacity(rows.len() * 2 * width);
    for &r in rows {
        // The decoder's input is [z, state] (`Decoder::forward`).
        input.extend_from_slice(&pool.codes[r * latent..(r + 1) * latent]);
        input.extend_from_slice(&pool.student[r * ns..(r + 1) * ns]);
        start.extend_from_slice(&pool.student[r * ns..(r + 1) * ns]);
        path.extend_from_slice(&pool.teacher_path[r * 2 * width..(r + 1) * 2 * width]);
    }
    let trace = dense.forward_trace(input);
    let mut action_grad = vec![0.0f32; trace.output().len()];
    let step = StepRows { start: &start, path: &path, action: trace.output() };
    let (total, sums) = loss.sums(step, alpha_task, &mut action_grad);
    action_grad.iter_mut().for_each(|g| *g *= scale);
    (total, sums, dense.backward(&trace, &action_grad))
}
