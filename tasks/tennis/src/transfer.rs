//! The Tennis task as a [`TransferTask`] (Sect. 5.1, 6.2 of the paper): the last link of each arm
//! is a bat, and the student learns to move its bat as the teacher moves its own.
//!
//! - Decoder state: joint angles and the ball's position and velocity (x, y, vx, vy), which are
//!   the same for both agents. The ball does not depend on the action except through bat
//!   contacts, which are not differentiable, so within a step it is a constant of the pair: the
//!   student's ball is taken from the teacher's recorded path at every step.
//! - Step: as the environment, q' = q + dt * clamp(a, -1, 1) * max_joint_speed with each robot's
//!   own limit ([`JointMotion::Limited`]).
//! - Terms (Eq. 13, see [`tennis_loss`]): the distance of a bat point ([`BatPoint`]: the paper's
//!   tip, or the bat's inner end), the wrapped bat orientation
//!   distance, and the gap between the magnitudes of the executed (clamped) actions.
//! - Start pairs: from states the teacher visited while playing, see [`TeacherVisits`].

use anyhow::{Result, bail};
use burn::tensor::{Device, Tensor};
use tsl_envs::Arm;
use tsl_kinematics::{PlanarChain, TensorChain};
use tsl_models::StepLoss;
use tsl_rng::Rng;
use tsl_transfer::{AnalyticLoss, JointMotion, StartPool, TransferError, TransferTask, effector_distance};

use crate::config::TennisRun;
pub use crate::config::loss::{BatPoint, TennisPairConfig};
use crate::env::TennisEnv;
use ball::{BallPhysics, BallTerms, Bat, STRIKE_WIDTH, ball_loss, strike_terms};
use loss::{TennisWeights, action_magnitude_gap, tennis_loss, wrapped_angle_distance};
use pairs::{TeacherVisits, build_pairs};

pub mod ball;
pub mod gradient;
#[cfg(test)]
mod gradient_tests;
pub mod loss;
pub mod own_states;
pub mod pairs;
pub mod stage;
#[cfg(test)]
mod task_tests;

/// Ball position and velocity: the part of the decoder state both agents share.
pub(crate) const BALL: usize = 4;
/// Per step of the teacher's path: its matched bat point ([`BatPoint`]) x, y, bat orientation,
/// the ball (4), and the magnitude of the executed action that led to the step (0 at the start).
pub(crate) const PATH_WIDTH: usize = 8;
pub(crate) const PATH_POINT: std::ops::Range<usize> = 0..2;
pub(crate) const PATH_ORIENTATION: std::ops::Range<usize> = 2..3;
pub(crate) const PATH_BALL: std::ops::Range<usize> = 3..7;
pub(crate) const PATH_ACTION: std::ops::Range<usize> = 7..8;

/// Names of the recorded parts: the three terms of Eq. 13 before their weights, the mean bat point
/// distance ([`BatPoint`]) after the horizon / L, and the mean bat orientation gap after the horizon (rad).
pub mod parts {
    pub const POSITION: &str = "position";
    pub const ORIENTATION: &str = "orientation";
    pub const ACTION: &str = "action";
    pub const DISTANCE_RATIO: &str = "distance_ratio";
    pub const ORIENTATION_GAP: &str = "orientation_gap";
    pub const POSTURE: &str = "posture";
    /// With the ball terms on (`transfer/ball.rs`): their means over the teacher's strikes.
    pub const BALL_CONTACT: &str = "ball_contact";
    pub const BALL_VELOCITY: &str = "ball_velocity";
}

impl BatPoint {
    /// How far back from the tip along `arm`'s bat (its last link) the point lies.
    pub fn back(self, arm: &Arm) -> f64 {
        match self {
            Self::Tip => 0.0,
            Self::Wrist => *arm.chain.links().last().expect("an arm has links"),
        }
    }

    /// The point and the bat angle of `arm` at joints `q`.
    pub fn pose(self, arm: &Arm, q: &[f64]) -> ([f64; 2], f64) {
        (arm.chain.point_before_effector(q, self.back(arm)), arm.chain.orientation(q))
    }

    /// The tip and bat angle that put `to`'s point where `from`'s is at joints `from_q`, with
    /// the same bat angle: the bat pose `to` must take to match `from`.
    pub fn carry(self, from: &Arm, from_q: &[f64], to: &Arm) -> ([f64; 2], f64) {
        let (point, orientation) = self.pose(from, from_q);
        let back = self.back(to);
        ([point[0] + back * orientation.cos(), point[1] + back * orientation.sin()], orientation)
    }

    /// [`Self::pose`]'s point from `arm`'s tips `[batch, 2]` and bat angles `[batch, 1]`.
    pub fn on_tensor(self, arm: &Arm, tip: Tensor<2>, orientation: Tensor<2>) -> Tensor<2> {
        let back = self.back(arm);
        if back == 0.0 {
            return tip;
        }
        let direction = Tensor::cat(vec![orientation.clone().cos(), orientation.sin()], 1);
        tip - direction.mul_scalar(back)
    }
}

/// An arm and its joint-speed limit (rad/s at a full action).
#[derive(Debug, Clone, PartialEq)]
pub struct TennisRobot {
    pub arm: Arm,
    pub max_joint_speed: f64,
}

/// The Tennis robots and transfer tasks of a run's config.
impl TennisRun {
    /// The teacher as a Tennis robot.
    pub fn teacher_robot(&self) -> Result<TennisRobot> {
        let arm = Self::arm(&self.teacher.robot, &self.teacher.links, "teacher")?;
        Ok(TennisRobot { arm, max_joint_speed: self.tennis.max_joint_speed })
    }

    /// Student `name` as a Tennis robot.
    pub fn student_robot(&self, name: &str) -> Result<TennisRobot> {
        let Some(s) = self.students.get(name) else {
            let known: Vec<_> = self.students.keys().map(String::as_str).collect();
            bail!("no student `{name}` in the config (it has: {})", known.join(", "));
        };
        let arm = Self::arm(name, &s.links, &format!("students.{name}"))?;
        Ok(TennisRobot { arm, max_joint_speed: s.max_joint_speed })
    }

    /// The TSL task (Eq. 13) from the teacher to student `name`.
    pub fn transfer_task(&self, name: &str) -> Result<TennisTransfer> {
        Ok(TennisTransfer::new(
            self.teacher_robot()?,
            self.student_robot(name)?,
            self.tennis.dt,
            self.student_loss(name),
            self.pool.pairs.clone(),
        )?
        .with_ball_physics(BallPhysics { restitution: self.tennis.bat_restitution, radius: self.tennis.ball_radius }))
    }

    /// `num_envs` games of student `name`, cut at `max_steps`: the same task with the student's
    /// joint-speed limit, its ready pose holding the bat as the teacher's ready pose does.
    /// Returns the env and the IK residual of that pose (/ L).
    pub fn student_env(&self, name: &str, num_envs: usize, max_steps: usize) -> Result<(TennisEnv, f64)> {
        let robot = self.student_robot(name)?;
        let (start, residual) = self.transfer_task(name)?.student_posture(&self.teacher_ready())?;
        let mut task = self.tennis.clone();
        task.max_steps = max_steps;
        task.max_joint_speed = robot.max_joint_speed;
        task.start_posture = start;
        let chain = PlanarChain::new(robot.arm.chain.links().to_vec())?;
        let env = TennisEnv::new(chain, task, num_envs).map_err(|e| anyhow::anyhow!("[students.{name}] {e}"))?;
        Ok((env, residual))
    }
}

/// The Tennis transfer from `teacher` to `student`.
#[derive(Debug, Clone, PartialEq)]
pub struct TennisTransfer {
    pub teacher: Arm,
    pub student: Arm,
    pub teacher_motion: JointMotion,
    pub student_motion: JointMotion,
    pub weights: TennisWeights,
    pub pairs: TennisPairConfig,
    /// The contact law of the ball terms (`weights.ball_contact`, `ball_velocity`).
    pub ball: BallPhysics,
}

/// The Eq. 13 terms of one step, `[batch, 1]` each.
pub struct TennisTerms {
    pub position: Tensor<2>,
    pub orientation: Tensor<2>,
    /// `None` at the start, where no action has been taken.
    pub action: Option<Tensor<2>>,
    /// The mean wrapped angle distance of the middle links (`None` without posture correspondence).
    pub posture: Option<Tensor<2>>,
    /// The ball terms (`None` at the start, or with them off).
    pub ball: Option<BallTerms>,
}

impl TennisTransfer {
    /// `dt` is the control period (s) of the environment.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    pub fn new(
        teacher: TennisRobot,
        student: TennisRobot,
        dt: f64,
        weights: TennisWeights,
        pairs: TennisPairConfig,
    ) -> Result<Self, TransferError> {
        let bad = |what: &str| Err(TransferError::Config(format!("tennis transfer: {what}")));
        if !(dt > 0.0 && dt.is_finite()) {
            return bad("dt must be a positive number of seconds");
        }
        for r in [&teacher, &student] {
            if !(r.max_joint_speed > 0.0 && r.max_joint_speed.is_finite()) {
                return bad(&format!("robot `{}`: max_joint_speed must be positive", r.arm.name));
            }
        }
        if let Err(e) = weights.validate().and_then(|()| pairs.validate()) {
            return bad(&e);
        }
        let motion = |r: &TennisRobot| JointMotion::Limited { dt, max_joint_speed: r.max_joint_speed };
        Ok(Self {
            teacher_motion: motion(&teacher),
            student_motion: motion(&student),
            teacher: teacher.arm,
            student: student.arm,
            weights,
            pairs,
            ball: BallPhysics::default(),
        })
    }

    /// The same transfer with the ball terms' contact law `ball` (the environment's constants).
    pub fn with_ball_physics(self, ball: BallPhysics) -> Self {
        Self { ball, ..self }
    }
}

impl TennisTransfer {
    /// The student's links between its first two and its bat, whose absolute angles follow the
    /// teacher's in posture correspondence (`pairs.lead`); 0 without it.
    pub fn middle_links(&self) -> usize {
        if self.pairs.lead { self.student.dof().saturating_sub(3) } else { 0 }
    }

    /// Where the ball terms' columns start in a step of the teacher's path, if the loss has them
    /// (after [`PATH_WIDTH`] and the middle links').
    pub(crate) fn strike_range(&self) -> Option<std::ops::Range<usize>> {
        let start = PATH_WIDTH + self.middle_links();
        self.weights.on_ball().then_some(start..start + STRIKE_WIDTH)
    }
}

impl TransferTask for TennisTransfer {
    type Source = TeacherVisits;
    type Terms = TennisTerms;
    type Model = TensorChain;

    fn student_name(&self) -> &str {
        &self.student.name
    }

    /// Joint angles, then the ball.
    fn student_state_dim(&self) -> usize {
        self.student.dof() + BALL
    }

    fn student_action_dim(&self) -> usize {
        self.student.dof()
    }

    /// [`PATH_WIDTH`], then with posture correspondence the teacher's absolute angles of the
    /// links the student's middle links follow, then with the ball terms the teacher's strike.
    fn path_width(&self) -> usize {
        PATH_WIDTH + self.middle_links() + self.strike_range().map_or(0, |c| c.len())
    }

    /// One pair per visit; see [`TeacherVisits`].
    fn start_pairs(&self, visits: &TeacherVisits, horizon: usize, rng: &mut Rng) -> Result<StartPool, TransferError> {
        build_pairs(self, visits, horizon, rng)
    }

    fn model(&self, device: &Device) -> TensorChain {
        TensorChain::new(&self.student.chain, device)
    }

    fn step(&self, _: &TensorChain, state: Tensor<2>, action: Tensor<2>, next: &Tensor<2>) -> Tensor<2> {
        let (batch, n) = (state.dims()[0], self.student.dof());
        // The step clamps again; a straight-through action is already inside the limit, so that
        // clamp passes its gradient.
        let action = self.weights.clamp_gradient.clamp(action);
        let q = self.student_motion.apply_tensor(state.slice([0..batch, 0..n]), action);
        Tensor::cat(vec![q, next.clone().slice([0..batch, PATH_BALL])], 1)
    }

    fn terms(&self, fk: &TensorChain, state: Tensor<2>, action: Option<Tensor<2>>, teacher: Tensor<2>) -> TennisTerms {
        let (batch, n) = (state.dims()[0], self.student.dof());
        let q = state.slice([0..batch, 0..n]);
        let (tip, orientation) = fk.pose(q.clone());
        let point = self.weights.bat_point.on_tensor(&self.student, tip, orientation.clone());
        let column = |range: std::ops::Range<usize>| teacher.clone().slice([0..batch, range]);
        let middle = self.middle_links();
        let posture = (middle > 0).then(|| {
            let theta = fk.link_angles(q.clone()).slice([0..batch, 2..2 + middle]);
            wrapped_angle_distance(theta, column(PATH_WIDTH..PATH_WIDTH + middle)).mean_dim(1)
        });
        let ball = self.strike_range().zip(action.clone()).map(|(columns, a)| {
            // The step's joint speed (rad/s): the executed action times the limit.
            let speed = self.student_motion.action_scale() / self.student_motion.dt();
            let qdot = self.weights.clamp_gradient.clamp(a).mul_scalar(speed);
            strike_terms(Bat { fk, physics: self.ball, arm: &self.student }, q, qdot, column(columns))
        });
        TennisTerms {
            position: effector_distance(point, column(PATH_POINT)),
            orientation: wrapped_angle_distance(orientation, column(PATH_ORIENTATION)),
            // The executed action, as the teacher's magnitude is of its executed action.
            action: action.map(|a| action_magnitude_gap(a.clamp(-1.0, 1.0), column(PATH_ACTION))),
            posture,
            ball,
        }
    }

    fn loss(&self, terms: Vec<TennisTerms>, alpha_task: f64) -> StepLoss {
        let last = terms.last().expect("horizon >= 1");
        let distance_ratio = last.position.clone().mean().div_scalar(self.student.total_length());
        let orientation_gap = last.orientation.clone().mean();
        let (mut position, mut orientation, mut actions, mut posture, mut ball) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for t in terms {
            position.push(t.position);
            orientation.push(t.orientation);
            actions.extend(t.action);
            posture.extend(t.posture);
            ball.extend(t.ball);
        }
        let loss = tennis_loss(&position, &orientation, &actions, &posture, &self.weights, alpha_task);
        let mut total = loss.total;
        let mut ball_parts = Vec::new();
        if self.weights.on_ball() {
            let (contact, velocity) = ball_loss(&ball);
            total = total
                + contact.clone().mul_scalar(self.weights.ball_contact)
                + velocity.clone().mul_scalar(self.weights.ball_velocity);
            ball_parts = vec![(parts::BALL_CONTACT, contact), (parts::BALL_VELOCITY, velocity)];
        }
        StepLoss {
            total,
            parts: vec![
                (parts::POSITION, loss.position),
                (parts::ORIENTATION, loss.orientation),
                (parts::ACTION, loss.action),
                (parts::DISTANCE_RATIO, distance_ratio),
                (parts::ORIENTATION_GAP, orientation_gap),
                (parts::POSTURE, loss.posture),
            ]
            .into_iter()
            .chain(ball_parts)
            .collect(),
        }
    }

    /// The same loss for a horizon of one step, in plain Rust (`transfer/gradient.rs`), which does
    /// not cover the ball terms.
    fn analytic_loss(&self) -> Option<&dyn AnalyticLoss> {
        (!self.weights.on_ball()).then_some(self as &dyn AnalyticLoss)
    }
}

#[cfg(test)]
mod tests {
    use tsl_models::{DeviceKind, matrix, to_vec};

    use super::*;

    /// The batched point is the scalar one, and the wrist is the last joint: a bat length back from
    /// the tip, where the chain without its bat ends.
    #[test]
    fn bat_points_of_the_tensor_chain_are_the_arms() {
        let device = DeviceKind::Ndarray.device().unwrap();
        let arm = Arm::new("5r", vec![0.2; 5], None, 0.65, 1.0).unwrap();
        let qs = [[0.3, -0.4, 0.9, -1.2, 0.5], [2.0, 0.7, -0.3, 0.1, -2.4]];
        let fk = TensorChain::new(&arm.chain, &device);
        let (tip, orientation) = fk.pose(matrix(qs.concat().iter().map(|&v| v as f32).collect(), 2, 5, &device));
        for point in [BatPoint::Tip, BatPoint::Wrist] {
            let batched = to_vec(point.on_tensor(&arm, tip.clone(), orientation.clone()));
            for (b, q) in qs.iter().enumerate() {
                let (p, _) = point.pose(&arm, q);
                for k in 0..2 {
                    assert!(
                        (f64::from(batched[2 * b + k]) - p[k]).abs() < 1e-5,
                        "{point:?}, row {b}: {batched:?} {p:?}"
                    );
                }
            }
        }
        let q = qs[1];
        let wrist = tsl_kinematics::PlanarChain::new(vec![0.2; 4]).unwrap().effector(&q[..4]);
        let (p, _) = BatPoint::Wrist.pose(&arm, &q);
        assert!((p[0] - wrist[0]).hypot(p[1] - wrist[1]) < 1e-12, "{p:?} is not the last joint {wrist:?}");
    }

    /// Carried between bats of different lengths, the wrist stays put and the tip moves along the
    /// bat by the difference; the tip carried is the tip.
    #[test]
    fn a_carried_wrist_keeps_the_inner_end_and_the_bat_angle() {
        let teacher = Arm::new("4r", vec![0.25; 4], None, 0.65, 1.0).unwrap();
        let student = Arm::new("5r", vec![0.2; 5], None, 0.65, 1.0).unwrap();
        let q = [1.1, -0.3, -0.5, -0.6];
        let (tip, orientation) = (teacher.chain.effector(&q), teacher.chain.orientation(&q));
        assert_eq!(BatPoint::Tip.carry(&teacher, &q, &student), (tip, orientation));
        let (carried, angle) = BatPoint::Wrist.carry(&teacher, &q, &student);
        assert_eq!(angle, orientation);
        let shift = [carried[0] - tip[0], carried[1] - tip[1]];
        let (along, across) = (
            shift[0] * orientation.cos() + shift[1] * orientation.sin(),
            -shift[0] * orientation.sin() + shift[1] * orientation.cos(),
        );
        assert!((along + 0.05).abs() < 1e-12 && across.abs() < 1e-12, "moved {along} along, {across} across");
    }
}
