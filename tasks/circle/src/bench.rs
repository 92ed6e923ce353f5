//! Circle's loop of `tsl bench`: one 1-step TSL step (an untrained 5R teacher, a 4R student and
//! its FK, the teacher's path precomputed with the start pool), through the real training loop.

use anyhow::Result;
use burn::tensor::Device;
use tsl_envs::Arm;
use tsl_models::{Decoder, DenseMlp, MlpShape, OptimConfig, StepClock};
use tsl_transfer::{TransferConfig, TransferTask, train_student};

use tsl_planar_task::{PlanarRegion, PoolConfig};

use crate::CircleTransfer;
use crate::env::CircleTask;

/// The TSL step's durations (ms) after `warmup` steps, at batch `batch`, `steps` timed.
pub fn tsl_step_ms(
    (device, ad): (&Device, &Device),
    rng: &mut tsl_rng::Rng,
    optim: &OptimConfig,
    (batch, warmup, steps): (usize, usize, usize),
) -> Result<Vec<f64>> {
    let task = CircleTask::paper();
    let teacher_arm = Arm::new("5r", vec![0.2; 5], None, task.middle_radius(), 1.0)?;
    let student_arm = Arm::new("4r", vec![0.25; 4], None, task.middle_radius(), 1.0)?;
    device.seed(2);
    let teacher = Decoder::new(&MlpShape::new(7, &[64, 64], 5), ad);
    let pool_cfg = PoolConfig { size: batch, burn_in_steps: 0, posture_noise: 0.0, steering: None };
    let transfer = CircleTransfer::new(task, teacher_arm, student_arm, pool_cfg);
    let pool = transfer.start_pairs(&DenseMlp::from_mlp(teacher.mlp()), 1, rng)?;
    let tsl_cfg = TransferConfig {
        steps: warmup + steps,
        batch,
        horizon: 1,
        alpha_task: 10.0,
        hidden: vec![64, 64],
        optim: optim.clone(),
        gradient: Default::default(),
    };
    let mut clock = StepClock::default();
    train_student(&transfer, &pool, &tsl_cfg, ad, 3, &mut clock)?;
    Ok(clock.step_ms(warmup))
}
