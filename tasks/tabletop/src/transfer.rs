//! The tabletop task as a [`TransferTask`]: the decoder state is the joint angles, the step is
//! the arm's [`ArmMotion`](crate::limits::ArmMotion) (velocity clamp and position limits), and
//! the loss is Eq. 12 on the gripper's pose distance (`pose_loss.rs`) through the spatial FK,
//! plus a term that keeps the commands within the velocity limits.
//!
//! Start pairs, built to start together (Eq. 9 teaches only pairs with a small d_0):
//! 1. a teacher state: IK from the Panda's ready posture onto a pointing-down pose drawn in the
//!    region, then 0..=`burn_in_steps` steps under the frozen teacher decoder with a random code
//!    z (or, for `steered_share` of the pairs, a code moved every step by the simulated hand);
//!    the teacher goes on for the horizon and its pose path is stored with the pair;
//! 2. the student reaches the teacher's gripper pose by IK: from its ready posture plus
//!    `posture_noise` (the redundant Gen3: the noise survives in the null space), or from the
//!    ready posture itself (the UR5e: the IK branch nearest it). A pair whose IK misses is
//!    kept and counted as unreachable: it starts apart, and Eq. 9 weighs it down.
//!
//! Nothing here uses the expert or its data; the student never acts in the task.

use burn::tensor::{Device, Tensor};
use tsl_arm_task::pairs::SteeredPairs;
use tsl_arm_task::{SteeringTraining, TeacherPairs};
use tsl_kinematics::{Pose, TensorSpatialChain};
use tsl_models::{DenseMlp, StepLoss, matrix};
use tsl_rng::Rng;
use tsl_transfer::{StartPool, TransferError, TransferTask};
use tsl_transfer::{parallel_map, tsl_loss};

use crate::arm::SpatialArm;
use crate::config::PoolConfig;
use crate::expert::TableExpert;
use crate::limits::MotionTensors;
use crate::pose_loss::{PoseTerms, pose_terms, posture_residual, velocity_excess};
use crate::region::TableRegion;

/// The recorded parts: the mean position error (mm) and orientation error (degrees) after the
/// horizon.
pub const POSITION_MM: &str = "position_mm";
pub const ORIENTATION_DEG: &str = "orientation_deg";
/// The mean squared excess of the actions over the velocity limits.
pub const VELOCITY_EXCESS: &str = "velocity_excess";

/// Values the teacher's path stores per step: the gripper position and row-major rotation.
pub(crate) const PATH_WIDTH: usize = 12;

/// The tabletop transfer from `teacher` to `student`.
#[derive(Debug, Clone, PartialEq)]
pub struct TabletopTransfer {
    pub region: TableRegion,
    pub teacher: SpatialArm,
    pub student: SpatialArm,
    pub pool: PoolConfig,
    /// Metres per radian of orientation error in the pose distance.
    pub length_scale: f64,
    /// Weight of the velocity-limit term ([`velocity_excess`]) against Eq. 12.
    pub limit_weight: f64,
    /// Weight (s^2/rad^2) and gain (1/s) of the posture term ([`posture_residual`]).
    pub posture_weight: f64,
    pub posture_gain: f64,
}

/// The student's batched FK and motion on the training device.
pub struct StudentModel {
    fk: TensorSpatialChain,
    motion: MotionTensors,
    /// `[1, dof]`: the velocity limits and the ready posture.
    speed: Tensor<2>,
    ready: Tensor<2>,
}

impl TabletopTransfer {
    /// `size` teacher starts in the region (IK from the ready posture).
    pub fn teacher_starts(&self, size: usize, rng: &mut Rng) -> Result<Vec<f64>, TransferError> {
        let seeds: Vec<u64> = (0..size).map(|_| rng.next_u64()).collect();
        let starts = parallel_map(&seeds, |_, seed| {
            TableExpert::start(&self.region, &self.teacher, &mut Rng::seed_from(*seed))
                .map_err(|e| TransferError::Config(e.to_string()))
        })?;
        Ok(starts.concat())
    }

    /// The students' starts on the teachers' poses, and how many IK solves missed.
    pub(crate) fn student_starts(&self, targets: &[Pose], rng: &mut Rng) -> (Vec<f64>, usize) {
        let arm = &self.student;
        let near: Vec<Vec<f64>> = targets.iter().map(|_| arm.noisy_ready(rng)).collect();
        let placed = parallel_map(targets, |b, target| -> Result<_, std::convert::Infallible> {
            Ok(arm.place(target, &near[b]))
        })
        .unwrap_or_else(|never| match never {});
        let missed = placed.iter().filter(|p| !p.converged).count();
        (placed.into_iter().flat_map(|p| p.q).collect(), missed)
    }
}

impl tsl_arm_task::ArmTransfer for TabletopTransfer {
    type Pool = PoolConfig;
    type Arm = SpatialArm;
    fn student_arm(&self) -> &SpatialArm {
        &self.student
    }
    fn with_pool(&self, pool: PoolConfig) -> Self {
        Self { pool, ..self.clone() }
    }
    fn steering_pool(&self, phase: &SteeringTraining) -> PoolConfig {
        let (size, steered_share) = (phase.pool_size, 1.0 - phase.held_share);
        PoolConfig { size, steered_share, hand: phase.hand.clone(), ..self.pool.clone() }
    }
    fn teacher_dof(&self) -> usize {
        self.teacher.dof()
    }
    fn dt(&self) -> f64 {
        self.region.dt
    }
    /// Teacher starts in the region, and the student's IK from its ready posture onto each one's
    /// gripper pose; a solve that misses counts.
    fn coinciding_starts(&self, samples: usize, rng: &mut Rng) -> Result<(Vec<f64>, Vec<f64>, usize), TransferError> {
        let nt = self.teacher.dof();
        let teacher_starts = self.teacher_starts(samples, rng)?;
        let placed = parallel_map(teacher_starts.chunks(nt).collect::<Vec<_>>().as_slice(), |_, q| {
            Ok::<_, TransferError>(self.student.place_near_ready(&self.teacher.pose(q)))
        })?;
        let missed = placed.iter().filter(|p| !p.converged).count();
        Ok((teacher_starts, placed.into_iter().flat_map(|p| p.q).collect(), missed))
    }
}

impl TransferTask for TabletopTransfer {
    type Source = DenseMlp;
    type Terms = PoseTerms;
    type Model = StudentModel;

    fn student_name(&self) -> &str {
        &self.student.name
    }

    fn student_state_dim(&self) -> usize {
        self.student.dof()
    }

    fn path_width(&self) -> usize {
        PATH_WIDTH
    }

    fn start_pairs(&self, teacher: &DenseMlp, horizon: usize, rng: &mut Rng) -> Result<StartPool, TransferError> {
        let (size, nt) = (self.pool.size, self.teacher.dof());
        let latent = teacher.input_dim() - nt;
        let steered = (self.pool.steered_share * size as f64).round() as usize;
        let code_steps = if steered > 0 { horizon } else { 1 };
        let (arm, burn_in) = (&self.teacher, self.pool.burn_in_steps);
        let pairs = TeacherPairs { arm, teacher, motion: &arm.motion, horizon };
        let steered_pairs = (steered > 0).then(|| SteeredPairs {
            size: steered,
            hand: &self.pool.hand,
            dt: self.region.dt,
            max_steps: burn_in,
            inside: |q: &[f64]| self.region.contains(arm.pose(q).position),
        });
        let starts = |size, rng: &mut Rng| self.teacher_starts(size, rng);
        let part = pairs.draw(starts, (size - steered, burn_in, code_steps), steered_pairs, rng)?;
        let (student, unreachable) = self.student_starts(&part.targets, rng);
        Ok(StartPool {
            teacher: part.states.into_iter().map(|v| v as f32).collect(),
            student: student.into_iter().map(|v| v as f32).collect(),
            codes: part.codes,
            teacher_path: part.path,
            teacher_state_dim: nt,
            student_state_dim: self.student.dof(),
            latent_dim: latent,
            code_steps,
            horizon,
            path_width: PATH_WIDTH,
            unreachable,
        })
    }

    fn model(&self, device: &Device) -> StudentModel {
        let row = |v: &[f64]| matrix(v.iter().map(|&x| x as f32).collect(), 1, v.len(), device);
        StudentModel {
            fk: TensorSpatialChain::new(&self.student.chain, device),
            motion: self.student.motion.tensors(device),
            speed: row(&self.student.motion.speed),
            ready: row(&self.student.ready),
        }
    }

    fn step(&self, model: &StudentModel, state: Tensor<2>, action: Tensor<2>, _: &Tensor<2>) -> Tensor<2> {
        model.motion.step(state, action)
    }

    fn terms(
        &self,
        model: &StudentModel,
        state: Tensor<2>,
        action: Option<Tensor<2>>,
        teacher: Tensor<2>,
    ) -> PoseTerms {
        let (position, rotation) = model.fk.pose_rows(state.clone());
        let posture = match &action {
            Some(a) if self.posture_weight > 0.0 => {
                Some(posture_residual(a.clone(), state, &model.speed, &model.ready, self.posture_gain))
            }
            _ => None,
        };
        PoseTerms {
            excess: action.map(velocity_excess),
            posture,
            ..pose_terms(position, rotation, teacher, self.length_scale)
        }
    }

    /// Eq. 12 over the pose distances, plus `limit_weight` times the mean velocity excess; the
    /// parts are the mean errors after the horizon and the excess.
    fn loss(&self, terms: Vec<PoseTerms>, alpha_task: f64) -> StepLoss {
        let last = terms.last().expect("horizon >= 1");
        let excesses: Vec<Tensor<1>> = terms.iter().filter_map(|t| t.excess.clone().map(|e| e.mean())).collect();
        let excess = Tensor::cat(excesses, 0).mean();
        let parts = vec![
            (POSITION_MM, last.position.clone().mean().mul_scalar(1000.0)),
            (ORIENTATION_DEG, last.angle.clone().mean().mul_scalar(180.0 / std::f64::consts::PI)),
            (VELOCITY_EXCESS, excess.clone()),
        ];
        let postures: Vec<Tensor<1>> = terms.iter().filter_map(|t| t.posture.clone().map(|p| p.mean())).collect();
        let distances: Vec<Tensor<2>> = terms.into_iter().map(|t| t.distance).collect();
        let mut total = tsl_loss(&distances, alpha_task) + excess.mul_scalar(self.limit_weight);
        if !postures.is_empty() {
            total = total + Tensor::cat(postures, 0).mean().mul_scalar(self.posture_weight);
        }
        StepLoss { total, parts }
    }
}
