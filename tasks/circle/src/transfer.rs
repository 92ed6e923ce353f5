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
use tsl_envs::Arm;
use tsl_kinematics::TensorChain;
use tsl_models::{DenseMlp, StepLoss};
use tsl_rng::Rng;
use tsl_transfer::HandConfig;
use tsl_transfer::JointMotion;
use tsl_transfer::TransferError;
use tsl_transfer::{StartPool, TransferTask};
use tsl_transfer::{effector_distance, tsl_loss};
use tsl_transfer::{parallel_map, parallel_rollout, parallel_steered};

use crate::env::CircleTask;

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

/// The teacher's side of a batch of pairs: its states, the codes (`code_steps` per pair), its
/// effector path over the horizon, and the effector points the students must reach.
#[derive(Default)]
struct TeacherPart {
    states: Vec<f64>,
    codes: Vec<f32>,
    path: Vec<f32>,
    targets: Vec<[f64; 2]>,
}

impl TeacherPart {
    fn extend(&mut self, other: TeacherPart) {
        self.states.extend(other.states);
        self.codes.extend(other.codes);
        self.path.extend(other.path);
        self.targets.extend(other.targets);
    }

    /// Records pair `b` of `path` (rollout blocks) taken at `step`, with `codes` for its steps.
    fn push(&mut self, arm: &Arm, path: &[Vec<f64>], b: usize, step: usize, horizon: usize, codes: &[f32]) {
        let n = arm.dof();
        let q = &path[step][b * n..(b + 1) * n];
        self.states.extend_from_slice(q);
        self.targets.push(arm.chain.effector(q));
        for later in &path[step..=step + horizon] {
            let e = arm.chain.effector(&later[b * n..(b + 1) * n]);
            self.path.extend([e[0] as f32, e[1] as f32]);
        }
        self.codes.extend_from_slice(codes);
    }
}

impl CircleTransfer {
    /// `size` teacher starts: points drawn in the region, reached by the teacher's IK.
    fn teacher_starts(&self, size: usize, rng: &mut Rng) -> Result<Vec<f64>, TransferError> {
        let arm = &self.teacher;
        let points: Vec<[f64; 2]> = (0..size).map(|_| self.region.sample_point(arm.total_length(), rng)).collect();
        Ok(parallel_map(&points, |_, p| arm.reach(*p))?.concat())
    }

    /// Teacher starts in the region, each decoding one code held for 0..=`burn_in_steps` steps
    /// and the horizon (the paper's pairs).
    fn held_pairs(
        &self,
        teacher: &DenseMlp,
        size: usize,
        horizon: usize,
        code_steps: usize,
        rng: &mut Rng,
    ) -> Result<TeacherPart, TransferError> {
        let (arm, burn_in) = (&self.teacher, self.pool.burn_in_steps);
        let nt = arm.dof();
        let latent = teacher.input_dim() - nt;
        let starts = self.teacher_starts(size, rng)?;
        let codes = rng.normals_f32(size * latent);
        let path = parallel_rollout(teacher, &starts, &codes, nt, latent, burn_in + horizon, self.motion());
        let mut part = TeacherPart::default();
        for b in 0..size {
            let step = rng.below(burn_in + 1);
            let code = &codes[b * latent..(b + 1) * latent];
            part.push(arm, &path, b, step, horizon, &code.repeat(code_steps));
        }
        Ok(part)
    }

    /// Teacher starts in the region steered by the hand for up to `max_steps` steps and the
    /// horizon; each pair starts at a step drawn among those with the effector in the region.
    fn steered_pairs(
        &self,
        teacher: &DenseMlp,
        steering: &PoolSteering,
        size: usize,
        horizon: usize,
        rng: &mut Rng,
    ) -> Result<TeacherPart, TransferError> {
        let arm = &self.teacher;
        let (nt, length) = (arm.dof(), arm.total_length());
        let latent = teacher.input_dim() - nt;
        let starts = self.teacher_starts(size, rng)?;
        let steps = steering.max_steps + horizon;
        let codes = steering.hand.codes(size, steps, latent, self.region.dt, rng);
        let path = parallel_steered(teacher, &starts, &codes, nt, latent, self.motion());
        let mut part = TeacherPart::default();
        for b in 0..size {
            let inside: Vec<usize> = (0..=steering.max_steps)
                .filter(|&t| self.region.contains(arm.chain.effector(&path[t][b * nt..(b + 1) * nt]), length))
                .collect();
            let step = if inside.is_empty() { 0 } else { inside[rng.below(inside.len())] };
            let pair_codes: Vec<f32> =
                (step..step + horizon).flat_map(|t| codes[t][b * latent..(b + 1) * latent].iter().copied()).collect();
            part.push(arm, &path, b, step, horizon, &pair_codes);
        }
        Ok(part)
    }
}

impl tsl_arm_task::ArmTransfer for CircleTransfer {
    type Pool = PoolConfig;
    fn pool(&self) -> &PoolConfig {
        &self.pool
    }
    fn with_pool(&self, pool: PoolConfig) -> Self {
        Self { pool, ..self.clone() }
    }
    fn teacher_dof(&self) -> usize {
        self.teacher.dof()
    }
    fn dt(&self) -> f64 {
        self.region.dt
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
        let steered = config.steering.as_ref().map_or(0, |s| (s.share * config.size as f64).round() as usize);
        let held = config.size - steered;
        // With steered pairs every pair carries a code per step (held pairs repeat theirs).
        let code_steps = if config.steering.is_some() { horizon } else { 1 };
        let mut part = self.held_pairs(teacher, held, horizon, code_steps, rng)?;
        if let Some(steering) = &config.steering {
            part.extend(self.steered_pairs(teacher, steering, steered, horizon, rng)?);
        }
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
