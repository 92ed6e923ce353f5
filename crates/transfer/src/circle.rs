//! The Circle task as a [`TransferTask`]: the decoder state is the joint angles, the step is
//! q' = q + dt a, and the loss compares effector positions (Eq. 11-12).
//!
//! Start pairs: the TSL only teaches when d_0 is small (Eq. 9), so pairs are built to start
//! together:
//! 1. a teacher state: a start in the task region (the teacher's own start distribution), run
//!    for 0..=`burn_in_steps` steps under the frozen teacher decoder with a random code z, so the
//!    pool also covers the states the teacher visits while it is being steered; the teacher then
//!    goes on with the same z for the TSL horizon, and its effector path is stored with the pair;
//! 2. the student reaches the teacher's effector by IK with its posture term;
//! 3. the student's joints get Gaussian noise (`posture_noise`, radians) and IK moves the effector
//!    back onto the teacher's: the noise survives only in the null space, so the student learns
//!    from postures around its IK posture (those it drifts into when steered) while d_0 stays
//!    below 1e-6 L.
//!
//! Nothing here uses the expert or its data; the student never acts in the task.

use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use tsl_envs::{Arm, CircleTask};
use tsl_kinematics::TensorChain;
use tsl_models::{DenseMlp, StepLoss};
use tsl_rng::Rng;

use crate::TransferError;
use crate::motion::JointMotion;
use crate::rollout::{parallel_map, parallel_rollout};
use crate::task::{StartPool, TransferTask};
use crate::tsl_loss::{effector_distance, tsl_loss};

/// The name of the recorded part: the mean effector distance after the horizon, / L.
pub const DISTANCE_RATIO: &str = "distance_ratio";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoolConfig {
    /// Number of (teacher, student) start pairs; batches are drawn from it.
    pub size: usize,
    pub burn_in_steps: usize,
    pub posture_noise: f64,
}

/// The Circle transfer from `teacher` to `student` in `region`.
#[derive(Debug, Clone, PartialEq)]
pub struct CircleTransfer {
    pub region: CircleTask,
    pub teacher: Arm,
    pub student: Arm,
    pub pool: PoolConfig,
}

impl CircleTransfer {
    pub fn new(region: CircleTask, teacher: Arm, student: Arm, pool: PoolConfig) -> Self {
        Self { region, teacher, student, pool }
    }

    /// Both arms' step: joint speeds, q' = q + dt a.
    pub fn motion(&self) -> JointMotion {
        JointMotion::Velocity { dt: self.region.dt }
    }
}

impl TransferTask for CircleTransfer {
    type Source = DenseMlp;
    /// The effector distance `[batch, 1]` (Eq. 5, 7, 11).
    type Terms = Tensor<2>;
    type Model = TensorChain;

    fn student_name(&self) -> &str {
        &self.student.name
    }

    fn student_state_dim(&self) -> usize {
        self.student.dof()
    }

    fn student_action_dim(&self) -> usize {
        self.student.dof()
    }

    /// The teacher's effector x, y.
    fn path_width(&self) -> usize {
        2
    }

    fn start_pairs(&self, teacher: &DenseMlp, horizon: usize, rng: &mut Rng) -> Result<StartPool, TransferError> {
        let (config, teacher_arm, student_arm) = (&self.pool, &self.teacher, &self.student);
        let (nt, ns) = (teacher_arm.dof(), student_arm.dof());
        let latent = teacher.input_dim() - nt;
        let points: Vec<[f64; 2]> =
            (0..config.size).map(|_| self.region.sample_point(teacher_arm.total_length(), rng)).collect();
        let starts: Vec<f64> = parallel_map(&points, |_, p| teacher_arm.reach(*p))?.concat();
        let codes = rng.normals_f32(config.size * latent);
        let path =
            parallel_rollout(teacher, &starts, &codes, nt, latent, config.burn_in_steps + horizon, self.motion());
        let mut teacher_states = Vec::with_capacity(config.size * nt);
        let mut teacher_path = Vec::with_capacity(config.size * (horizon + 1) * 2);
        let mut targets = Vec::with_capacity(config.size);
        for b in 0..config.size {
            let step = rng.below(config.burn_in_steps + 1);
            let q = &path[step][b * nt..(b + 1) * nt];
            teacher_states.extend_from_slice(q);
            targets.push(teacher_arm.chain.effector(q));
            for later in &path[step..=step + horizon] {
                let e = teacher_arm.chain.effector(&later[b * nt..(b + 1) * nt]);
                teacher_path.extend([e[0] as f32, e[1] as f32]);
            }
        }
        let noise: Vec<f64> = (0..config.size * ns).map(|_| rng.normal() * config.posture_noise).collect();
        let student_states = parallel_map(&targets, |b, target| -> Result<Vec<f64>, TransferError> {
            let q = student_arm.reach(*target)?;
            if config.posture_noise == 0.0 {
                return Ok(q);
            }
            let noisy: Vec<f64> = q.iter().zip(&noise[b * ns..(b + 1) * ns]).map(|(a, n)| a + n).collect();
            Ok(student_arm.reattach(&noisy, *target)?)
        })?;
        Ok(StartPool {
            teacher: teacher_states.into_iter().map(|v| v as f32).collect(),
            student: student_states.into_iter().flatten().map(|v| v as f32).collect(),
            codes,
            teacher_path,
            teacher_state_dim: nt,
            student_state_dim: ns,
            latent_dim: latent,
            horizon,
            path_width: 2,
            // IK that does not reach is an error here: the region lies inside both arms' reach.
            unreachable: 0,
        })
    }

    fn model(&self, device: &Device) -> TensorChain {
        TensorChain::new(&self.student.chain, device)
    }

    fn step(&self, _: &TensorChain, state: Tensor<2>, action: Tensor<2>, _: &Tensor<2>) -> Tensor<2> {
        self.motion().apply_tensor(state, action)
    }

    fn terms(&self, fk: &TensorChain, state: Tensor<2>, _: Option<Tensor<2>>, teacher: Tensor<2>) -> Tensor<2> {
        effector_distance(fk.effector(state), teacher)
    }

    /// Eq. 12 over the effector distances; the part is the mean distance after the horizon / L.
    fn loss(&self, distances: Vec<Tensor<2>>, alpha_task: f64) -> StepLoss {
        let length = self.student.total_length();
        let final_distance = distances.last().expect("horizon >= 1").clone().mean().div_scalar(length);
        StepLoss { total: tsl_loss(&distances, alpha_task), parts: vec![(DISTANCE_RATIO, final_distance)] }
    }
}
