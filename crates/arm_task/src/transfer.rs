//! The transfer stage of an arm task: the TSL (Eq. 5-12) on the teacher's start pairs, then,
//! where the config has one, the steering phase (Eq. 12 unrolled over a moving z, from a pool
//! of its own), and the record both write (`records/transfer_NAME.json`).

use std::time::Instant;

use anyhow::Result;
use serde::{Deserialize, Serialize};
use tsl_models::{Decoder, DenseMlp, StepRecord};
use tsl_pipeline::{Context, RunSettings, seconds};
use tsl_transfer::{StartPool, TransferConfig, TransferError, TransferTask, refine_student, train_student};

use crate::settings::{ArmBody, SteeringTraining};

/// The transfer task of an arm task, as its stages and evaluations read it: a teacher-student
/// pair whose start pairs follow a pool config (so that a second phase can draw its own), and
/// whose arms can start on one effector.
pub trait ArmTransfer: TransferTask<Source = DenseMlp> + Sync + Clone {
    type Pool;
    /// The student's arm.
    type Arm: ArmBody;
    fn student_arm(&self) -> &Self::Arm;
    fn with_pool(&self, pool: Self::Pool) -> Self;
    /// The pool of the steering phase `phase`, made from this one.
    fn steering_pool(&self, phase: &SteeringTraining) -> Self::Pool;
    fn teacher_dof(&self) -> usize;
    /// The control period (s).
    fn dt(&self) -> f64;
    /// `samples` teacher starts in the region drawn from `rng`, the student's joints on each
    /// one's effector (both row-major `[samples, dof]`), and how many student solves missed.
    fn coinciding_starts(
        &self,
        samples: usize,
        rng: &mut tsl_rng::Rng,
    ) -> Result<(Vec<f64>, Vec<f64>, usize), TransferError>;
}

/// A student after the TSL's phases.
pub struct Trained {
    pub student: Decoder,
    /// Every step of both phases, in order.
    pub history: Vec<StepRecord>,
    /// The first phase's pairs (later rounds may add to them).
    pub pool: StartPool,
    /// Seconds spent making pairs.
    pub pool_seconds: f64,
    /// Pairs of both phases whose student IK missed the teacher's effector.
    pub unreachable_pairs: usize,
}

/// Trains the student of `task` from `teacher`: the TSL on the teacher's pairs, then the
/// steering phase when `steering` is given. Seeds come from the run and the student's name.
pub fn train_phases<C: RunSettings, T: ArmTransfer>(
    ctx: &Context<C>,
    task: &T,
    teacher: &DenseMlp,
    transfer: &TransferConfig,
    steering: Option<&SteeringTraining>,
    device: &burn::tensor::Device,
) -> Result<Trained> {
    let name = task.student_name().to_string();
    let start = Instant::now();
    let mut rng = tsl_rng::Rng::seed_from(ctx.seed_for(&format!("pool {name}")));
    let pool = task.start_pairs(teacher, transfer.horizon, &mut rng)?;
    let mut pool_seconds = seconds(start);
    let seed = ctx.seed_for(&format!("tsl {name}"));
    let (mut student, mut history) = train_student(task, &pool, transfer, device, seed, &mut ctx.bars.clone())?;
    let mut unreachable_pairs = pool.unreachable;
    if let Some(phase) = steering {
        let training = phase.training(transfer);
        let steered = task.with_pool(task.steering_pool(phase));
        let pool_start = Instant::now();
        let mut rng = tsl_rng::Rng::seed_from(ctx.seed_for(&format!("steering pool {name}")));
        let pool = steered.start_pairs(teacher, training.horizon, &mut rng)?;
        pool_seconds += seconds(pool_start);
        unreachable_pairs += pool.unreachable;
        let seed = ctx.seed_for(&format!("steering tsl {name}"));
        let (refined, more) = refine_student(&steered, &pool, &training, student, device, seed, &mut ctx.bars.clone())?;
        student = refined;
        history.extend(more);
    }
    Ok(Trained { student, history, pool, pool_seconds, unreachable_pairs })
}

/// What a transfer recorded; `E` holds the task's own curves and extras, written beside these.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TransferRecord<E> {
    pub student: String,
    /// Pool building and training.
    pub seconds: f64,
    pub pool_seconds: f64,
    pub steps: usize,
    pub horizon: usize,
    /// The steering phase's steps and horizon, when the config has `[steering_training]`; its
    /// steps follow the first phase's in the curves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering_phase: Option<(usize, usize)>,
    pub final_loss: f64,
    /// The TSL loss per step.
    pub loss: Vec<f64>,
    #[serde(flatten)]
    pub task: E,
}

impl<E> TransferRecord<E> {
    /// The record of `history`, trained with `transfer` (and a steering phase of
    /// `steering_phase` steps and horizon) in `seconds`, of which `pool_seconds` making pairs.
    pub fn new(
        student: &str,
        (seconds, pool_seconds): (f64, f64),
        transfer: &TransferConfig,
        steering_phase: Option<(usize, usize)>,
        history: &[StepRecord],
        task: E,
    ) -> Self {
        Self {
            student: student.to_string(),
            seconds,
            pool_seconds,
            steps: transfer.steps,
            horizon: transfer.horizon,
            steering_phase,
            final_loss: history.last().map(|r| r.loss).unwrap_or(f64::NAN),
            loss: history.iter().map(|r| r.loss).collect(),
            task,
        }
    }
}
