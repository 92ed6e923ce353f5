//! A planar task as a [`TransferTask`]: the decoder state is the joint angles, the step is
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
use tsl_arm_task::pairs::SteeredPairs;
use tsl_arm_task::{SteeringTraining, TeacherPairs, TeacherPart};
use tsl_envs::Arm;
use tsl_kinematics::TensorChain;
use tsl_models::{DenseMlp, StepLoss};
use tsl_rng::Rng;
use tsl_transfer::HandConfig;
use tsl_transfer::JointMotion;
use tsl_transfer::TransferError;
use tsl_transfer::parallel_map;
use tsl_transfer::{StartPool, TransferTask};
use tsl_transfer::{effector_distance, tsl_loss};

use crate::region::PlanarRegion;

/// The name of the recorded part: the mean effector distance after the horizon, / L.
pub const DISTANCE_RATIO: &str = "distance_ratio";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoolConfig {
    /// Number of (teacher, student) start pairs; batches are drawn from it.
    pub size: usize,
    pub burn_in_steps: usize,
    pub posture_noise: f64,
    /// Pairs recorded while z is steered (beyond the paper); absent: every pair holds its z.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering: Option<PoolSteering>,
}

/// Pairs from teacher rollouts under a moving z: a share of the pool starts at a state the
/// teacher reached after up to `max_steps` steps of a [`HandConfig`] sequence (drawn among the
/// steps at which its effector is in the task region), and the pair's codes go on changing over
/// the horizon as the hand moved them. Their students start on the IK posture (no
/// `posture_noise`), as in the steering evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoolSteering {
    pub share: f64,
    pub max_steps: usize,
    #[serde(default)]
    pub hand: HandConfig,
}

/// The planar transfer from `teacher` to `student` in `region`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarTransfer<R> {
    pub region: R,
    pub teacher: Arm,
    pub student: Arm,
    pub pool: PoolConfig,
}

impl<R: PlanarRegion> PlanarTransfer<R> {
    pub fn new(region: R, teacher: Arm, student: Arm, pool: PoolConfig) -> Self {
        Self { region, teacher, student, pool }
    }

    /// Both arms' step: joint speeds, q' = q + dt a.
    pub fn motion(&self) -> JointMotion {
        JointMotion::Velocity { dt: self.region.dt() }
    }

    /// `size` teacher starts: points drawn in the region, reached by the teacher's IK.
    fn teacher_starts(&self, size: usize, rng: &mut Rng) -> Result<Vec<f64>, TransferError> {
        let arm = &self.teacher;
        let points: Vec<[f64; 2]> = (0..size).map(|_| self.region.sample_point(arm.total_length(), rng)).collect();
        Ok(parallel_map(&points, |_, p| arm.reach(*p))?.concat())
    }
}

impl<R: PlanarRegion> tsl_arm_task::ArmTransfer for PlanarTransfer<R> {
    type Pool = PoolConfig;
    type Arm = Arm;
    fn student_arm(&self) -> &Arm {
        &self.student
    }
    fn with_pool(&self, pool: PoolConfig) -> Self {
        Self { pool, ..self.clone() }
    }
    /// Every pair starts on IK postures, as the evaluations' do.
    fn steering_pool(&self, phase: &SteeringTraining) -> PoolConfig {
        let steering =
            PoolSteering { share: 1.0 - phase.held_share, max_steps: phase.max_steps, hand: phase.hand.clone() };
        PoolConfig { size: phase.pool_size, posture_noise: 0.0, steering: Some(steering), ..self.pool.clone() }
    }
    fn teacher_dof(&self) -> usize {
        self.teacher.dof()
    }
    fn dt(&self) -> f64 {
        self.region.dt()
    }
    /// Teacher starts in the task region, and the student's IK posture on each one's effector
    /// point (a planar arm's IK within its reach does not miss).
    fn coinciding_starts(&self, samples: usize, rng: &mut Rng) -> Result<(Vec<f64>, Vec<f64>, usize), TransferError> {
        let (teacher_arm, student_arm) = (&self.teacher, &self.student);
        let mut teacher_starts = Vec::with_capacity(samples * teacher_arm.dof());
        let mut student_starts = Vec::with_capacity(samples * student_arm.dof());
        for _ in 0..samples {
            let q = self.region.sample_start(teacher_arm, rng)?;
            student_starts.extend(student_arm.reach(teacher_arm.chain.effector(&q))?);
            teacher_starts.extend(q);
        }
        Ok((teacher_starts, student_starts, 0))
    }
}

impl<R: PlanarRegion> TransferTask for PlanarTransfer<R> {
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

    /// The teacher's effector x, y.
    fn path_width(&self) -> usize {
        2
    }

    fn start_pairs(&self, teacher: &DenseMlp, horizon: usize, rng: &mut Rng) -> Result<StartPool, TransferError> {
        let (config, teacher_arm, student_arm) = (&self.pool, &self.teacher, &self.student);
        let (nt, ns) = (teacher_arm.dof(), student_arm.dof());
        let latent = teacher.input_dim() - nt;
        let steered = config.steering.as_ref().map_or(0, |s| (s.share * config.size as f64).round() as usize);
        let held = config.size - steered;
        // With steered pairs every pair carries a code per step (held pairs repeat theirs).
        let code_steps = if config.steering.is_some() { horizon } else { 1 };
        let pairs = TeacherPairs { arm: teacher_arm, teacher, motion: self.motion(), horizon };
        let steered_pairs = config.steering.as_ref().map(|s| SteeredPairs {
            size: steered,
            hand: &s.hand,
            dt: self.region.dt(),
            max_steps: s.max_steps,
            inside: |q: &[f64]| self.region.contains(teacher_arm.chain.effector(q), teacher_arm.total_length()),
        });
        let starts = |size, rng: &mut Rng| self.teacher_starts(size, rng);
        let part = pairs.draw(starts, (held, config.burn_in_steps, code_steps), steered_pairs, rng)?;
        let TeacherPart { states: teacher_states, codes, path: teacher_path, targets } = part;
        let noise: Vec<f64> = (0..config.size * ns).map(|_| rng.normal() * config.posture_noise).collect();
        let student_states = parallel_map(&targets, |b, target| -> Result<Vec<f64>, TransferError> {
            let q = student_arm.reach(*target)?;
            // Steered pairs start on the student's IK posture, as the steering evaluation does.
            if config.posture_noise == 0.0 || b >= held {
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
            code_steps,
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
