//! Distilling the frozen teacher decoder into a student decoder with the TSL, for any
//! [`TransferTask`].

use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use tsl_models::{
    BatchPart, Decoder, MlpShape, OptimConfig, Progress, StepRecord, fit, fit_with_gradients, gather_rows, matrix,
    seeded,
};
use tsl_rng::Rng;

use crate::TransferError;
use crate::analytic_step::{AnalyticLoss, GradientKind, analytic_gradients};
use crate::start_pool::StartPool;
use crate::task::TransferTask;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransferConfig {
    pub steps: usize,
    pub batch: usize,
    /// Steps both agents are unrolled per sample (1 = Eq. 8-10; k > 1 = Eq. 12 over k steps).
    pub horizon: usize,
    /// alpha_task of Eq. 9, in 1/L.
    pub alpha_task: f64,
    pub hidden: Vec<usize>,
    pub optim: OptimConfig,
    /// Burn's autodiff of the task's tensor loss, or the task's analytic one-step gradient.
    #[serde(default)]
    pub gradient: GradientKind,
}

impl TransferConfig {
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the check too
    pub fn validate(&self) -> Result<(), String> {
        if self.steps == 0 || self.batch == 0 || self.horizon == 0 {
            return Err("steps, batch and horizon must be at least 1".into());
        }
        if !(self.alpha_task >= 0.0) {
            return Err("alpha_task must be >= 0".into());
        }
        if self.gradient == GradientKind::Analytic && self.horizon != 1 {
            return Err(format!("gradient = \"analytic\" needs horizon = 1, not {}", self.horizon));
        }
        Ok(())
    }
}

/// Trains a fresh student decoder for `task` on `pool` (from [`TransferTask::start_pairs`]),
/// which holds the frozen teacher's behaviour (its starts, codes and paths). `device` must have
/// autodiff. Returns the student and the per-step records, whose parts are the task's.
pub fn train_student<T: TransferTask + Sync>(
    task: &T,
    pool: &StartPool,
    config: &TransferConfig,
    device: &Device,
    seed: u64,
    progress: &mut dyn Progress,
) -> Result<(Decoder, Vec<StepRecord>), TransferError> {
    // Checked before the draw: a refused run takes nothing from the process's random stream.
    check_pool(task, pool, config)?;
    if config.gradient == GradientKind::Analytic {
        analytic_loss(task, pool, config)?;
    }
    let (latent, ns) = (pool.latent_dim, task.student_state_dim());
    let shape = MlpShape::new(latent + ns, &config.hidden, task.student_action_dim());
    // Drawn now, in a forward pass's order: the autodiff step's first read is a forward, the
    // analytic step's an export, and both start from these weights.
    let student = seeded(device, seed, |device| {
        let student = Decoder::new(&shape, device);
        student.mlp().initialize_now();
        student
    });
    refine_student(task, pool, config, student, device, seed, progress)
}

/// Trains `student` further for `config.steps` steps on `pool` (the rounds of pairs at the
/// student's own states, see [`own_state_pairs`](crate::own_state_pairs)), with a fresh optimiser
/// and learning-rate schedule.
pub fn refine_student<T: TransferTask + Sync>(
    task: &T,
    pool: &StartPool,
    config: &TransferConfig,
    student: Decoder,
    device: &Device,
    seed: u64,
    progress: &mut dyn Progress,
) -> Result<(Decoder, Vec<StepRecord>), TransferError> {
    let (latent, ns, horizon) = (pool.latent_dim, task.student_state_dim(), config.horizon);
    let width = task.path_width();
    check_pool(task, pool, config)?;
    let model = task.model(device);
    let mut rng = Rng::seed_from(seed);
    let batch = config.batch;
    let rows =
        |data: &[f32], width: usize, idx: &[usize]| matrix(gather_rows(data, width, idx), idx.len(), width, device);

    // The step's rows are drawn here, in order; a part of the batch takes its share of them.
    let prepare = |_step: usize| -> Vec<usize> { (0..batch).map(|_| rng.below(pool.len())).collect() };
    let loss = |student: &Decoder, idx: &Vec<usize>, part: BatchPart| {
        let idx = &idx[part.rows(idx.len())];
        let size = idx.len();
        let codes = rows(&pool.codes, latent * pool.code_steps, idx);
        // Step i's code: the pair's one code, or its i-th when z was being steered.
        let z_at = |i: usize| match pool.code_steps {
            1 => codes.clone(),
            _ => codes.clone().slice([0..size, latent * i..latent * (i + 1)]),
        };
        let path = rows(&pool.teacher_path, width * (horizon + 1), idx);
        let teacher_path: Vec<Tensor<2>> =
            (0..=horizon).map(|i| path.clone().slice([0..size, width * i..width * (i + 1)])).collect();
        let mut state = rows(&pool.student, ns, idx);
        let mut terms = vec![task.terms(&model, state.clone(), None, teacher_path[0].clone())];
        for (i, target) in teacher_path[1..].iter().enumerate() {
            let action = student.forward(z_at(i), state.clone());
            state = task.step(&model, state, action.clone(), target);
            terms.push(task.terms(&model, state.clone(), Some(action), target.clone()));
        }
        task.loss(terms, config.alpha_task)
    };
    let label = format!("transfer {}", task.student_name());
    let (student, history) = match config.gradient {
        GradientKind::Autodiff => fit(student, config.steps, &config.optim, &label, prepare, loss, progress)?,
        GradientKind::Analytic => {
            let analytic = analytic_loss(task, pool, config)?;
            let threads = config.optim.threads;
            let gradients = |student: &Decoder, idx: &Vec<usize>| {
                analytic_gradients(analytic, student, pool, idx, config.alpha_task, threads)
            };
            fit_with_gradients(student, config.steps, &config.optim, &label, prepare, gradients, progress)?
        }
    };
    Ok((student, history))
}

/// The task's analytic loss, for `gradient = "analytic"`: an error where it has none or the run
/// unrolls more than one step.
fn analytic_loss<'a, T: TransferTask>(
    task: &'a T,
    pool: &StartPool,
    config: &TransferConfig,
) -> Result<&'a dyn AnalyticLoss, TransferError> {
    let horizon = config.horizon;
    task.analytic_loss().filter(|_| horizon == 1 && pool.code_steps == 1).ok_or_else(|| {
        TransferError::Config(format!(
            "transfer.gradient = \"analytic\" needs a task with an analytic loss and horizon = 1; \
             student `{}` has {}, horizon {horizon}",
            task.student_name(),
            if task.analytic_loss().is_some() { "one" } else { "none" }
        ))
    })
}

fn check_pool<T: TransferTask>(task: &T, pool: &StartPool, config: &TransferConfig) -> Result<(), TransferError> {
    let (ns, width, horizon) = (task.student_state_dim(), task.path_width(), config.horizon);
    if pool.code_steps != 1 && pool.code_steps != horizon {
        return Err(TransferError::Config(format!(
            "the start pool holds {} codes per pair; a horizon of {horizon} needs 1 or {horizon}",
            pool.code_steps
        )));
    }
    if pool.student_state_dim != ns || pool.path_width != width || pool.horizon != horizon {
        return Err(TransferError::Config(format!(
            "the start pool was built for student states of {} values, paths of {} per step and horizon {}, \
             not {ns}, {width} and {horizon}",
            pool.student_state_dim, pool.path_width, pool.horizon
        )));
    }
    Ok(())
}
