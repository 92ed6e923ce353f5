//! Distilling the frozen teacher decoder into a student decoder with the TSL.

use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use tsl_envs::Arm;
use tsl_kinematics::TensorChain;
use tsl_models::{Decoder, MlpShape, OptimConfig, Progress, StepLoss, StepRecord, fit, gather_rows, matrix};
use tsl_rng::Rng;

use crate::TransferError;
use crate::start_states::StartPool;
use crate::tsl_loss::{effector_distance, tsl_loss};

/// The name of the recorded part: the mean effector distance after the horizon, / L.
pub const DISTANCE_RATIO: &str = "distance_ratio";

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
        Ok(())
    }
}

/// Trains a fresh student decoder for `student_arm` on `pool`, which holds the frozen teacher's
/// behaviour (its starts, codes and effector paths). `device` must have autodiff.
/// Returns the student and the per-step records (part [`DISTANCE_RATIO`]: the mean effector
/// distance after the horizon, in units of L).
#[allow(clippy::too_many_arguments)]
pub fn train_student(
    student_arm: &Arm,
    pool: &StartPool,
    config: &TransferConfig,
    dt: f64,
    device: &Device,
    seed: u64,
    progress: &mut dyn Progress,
) -> Result<(Decoder, Vec<StepRecord>), TransferError> {
    let (latent, ns, horizon) = (pool.latent_dim, student_arm.dof(), config.horizon);
    if pool.student_dof != ns || pool.horizon != horizon {
        return Err(TransferError::Config(format!(
            "the start pool was built for a {}-joint student and horizon {}, not {ns} and {horizon}",
            pool.student_dof, pool.horizon
        )));
    }
    let student_fk = TensorChain::new(&student_arm.chain, device);
    let length = student_arm.total_length();
    device.seed(seed);
    let student = Decoder::new(&MlpShape::new(latent + ns, &config.hidden, ns), device);
    let mut rng = Rng::seed_from(seed);
    let batch = config.batch;
    let rows =
        |data: &[f32], width: usize, idx: &[usize]| matrix(gather_rows(data, width, idx), idx.len(), width, device);

    let loss_at = |student: &Decoder, _step: usize| {
        let idx: Vec<usize> = (0..batch).map(|_| rng.below(pool.len())).collect();
        let z = rows(&pool.codes, latent, &idx);
        let path = rows(&pool.teacher_path, 2 * (horizon + 1), &idx);
        let teacher_path: Vec<Tensor<2>> =
            (0..=horizon).map(|i| path.clone().slice([0..batch, 2 * i..2 * i + 2])).collect();
        let mut qs = rows(&pool.student, ns, &idx);
        let mut distances = vec![effector_distance(student_fk.effector(qs.clone()), teacher_path[0].clone())];
        for target in &teacher_path[1..] {
            qs = qs.clone() + student.forward(z.clone(), qs).mul_scalar(dt);
            distances.push(effector_distance(student_fk.effector(qs.clone()), target.clone()));
        }
        let final_distance = distances.last().expect("horizon >= 1").clone().mean().div_scalar(length);
        StepLoss { total: tsl_loss(&distances, config.alpha_task), parts: vec![(DISTANCE_RATIO, final_distance)] }
    };
    let label = format!("transfer {}", student_arm.name);
    let (student, history) = fit(student, config.steps, &config.optim, &label, loss_at, progress)?;
    Ok((student, history))
}
