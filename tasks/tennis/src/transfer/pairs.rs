//! Tennis start pairs: the teacher's visited states, and a student that holds its bat as the
//! teacher holds its own.
//!
//! The caller plays the frozen teacher and hands in what it saw ([`TeacherVisits`]): for each
//! visited state the code z it played under and the states of the next `horizon` steps (the
//! teacher is frozen and the ball does not depend on the student, so that path is a constant of
//! the pair). For each visit:
//! 1. the student reaches the teacher's bat pose (its matched bat point, see [`BatPoint`], and
//!    the bat orientation) by damped-least-squares IK with its posture term, from its rest
//!    posture turned towards the tip (and from the mirror-image bend if that does not reach);
//! 2. a redundant student (more than 3 joints) gets Gaussian noise (`posture_noise`, radians) on
//!    its joints, and IK without the posture term moves the bat back onto the pose: the noise
//!    survives only in the null space, as in the Circle pairs;
//! 3. the student gets the same ball.
//!
//! With `pose_offset` > 0 the student's target pose is the teacher's moved by Gaussian noise
//! (`pose_offset` m on the tip, `pose_offset / L` rad on the bat), so pairs also start apart.
//!
//! A pose the student cannot reach (IK residual above `reach_tolerance` L) keeps the closest
//! configuration IK found and is counted in [`StartPool::unreachable`].

use tsl_envs::{Arm, ArmError};
use tsl_kinematics::{IkOptions, IkSolution, IkTarget, KinematicsError, MiddlePose, Posture, relative_angles};
use tsl_rng::Rng;
use tsl_transfer::TransferError;
use tsl_transfer::parallel_map;
use tsl_transfer::{StartPool, TransferTask};

use crate::env::BatStrike;
use crate::transfer::ball::strike_columns;
use crate::transfer::{BALL, BatPoint, TennisTransfer};

/// States the frozen teacher visited while it played, row-major, one row per visit.
#[derive(Debug, Clone, PartialEq)]
pub struct TeacherVisits {
    /// The teacher's joints.
    pub dof: usize,
    pub latent_dim: usize,
    /// Steps recorded after each visited state.
    pub horizon: usize,
    /// `[visits, (horizon + 1) * dof]`: the joint angles at the visit, then after each of the next
    /// `horizon` steps.
    pub joints: Vec<f64>,
    /// `[visits, (horizon + 1) * 4]`: the ball's x, y, vx, vy at the same steps.
    pub balls: Vec<f64>,
    /// `[visits, latent_dim]`: the code the teacher played under.
    pub codes: Vec<f32>,
    /// `[visits, horizon]`: the bat strike of each of the `horizon` steps after the visited state
    /// (`None`: none in that step); needed only by the ball terms (empty: not recorded).
    pub strikes: Vec<Option<BatStrike>>,
    /// Per visit: it is the step after the previous visit, in the same game (empty: none is).
    /// With `TennisPairConfig::track` the student's posture then follows on from the previous
    /// pair's instead of being solved afresh.
    pub follows: Vec<bool>,
}

impl TeacherVisits {
    pub fn len(&self) -> usize {
        self.codes.len() / self.latent_dim.max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bat strike of step `i` after visit `v`, if recorded.
    fn strike(&self, v: usize, i: usize) -> Option<&BatStrike> {
        self.strikes.get(v * self.horizon + i).and_then(Option::as_ref)
    }

    fn check(&self) -> Result<(), String> {
        let n = self.len();
        let steps = self.horizon + 1;
        if self.latent_dim == 0 || self.codes.len() != n * self.latent_dim {
            return Err(format!("{} code values do not make rows of {}", self.codes.len(), self.latent_dim));
        }
        if !self.follows.is_empty() && self.follows.len() != n {
            return Err(format!("{} `follows` flags for {n} visits", self.follows.len()));
        }
        if !self.strikes.is_empty() && self.strikes.len() != n * self.horizon {
            return Err(format!("{} strike entries for {n} visits of {} steps", self.strikes.len(), self.horizon));
        }
        if self.joints.len() != n * steps * self.dof || self.balls.len() != n * steps * BALL {
            return Err(format!(
                "{n} visits of {steps} steps need {} joint and {} ball values, not {} and {}",
                n * steps * self.dof,
                n * steps * BALL,
                self.joints.len(),
                self.balls.len()
            ));
        }
        Ok(())
    }
}

/// The pairs of [`TennisTransfer::start_pairs`](crate::TransferTask::start_pairs).
pub(crate) fn build_pairs(
    task: &TennisTransfer,
    visits: &TeacherVisits,
    horizon: usize,
    rng: &mut Rng,
) -> Result<StartPool, TransferError> {
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    check_visits(task, visits, horizon)?;
    let teacher = teacher_side(task, visits, horizon);
    let reached = student_starts(task, visits, teacher.poses, &teacher.shapes, rng)?;
    let tolerance = task.pairs.reach_tolerance * task.student.total_length();
    let recorded = visits.horizon + 1;
    let mut student_states = Vec::with_capacity(visits.len() * (ns + BALL));
    let mut unreachable = 0;
    for (v, solution) in reached.iter().enumerate() {
        unreachable += usize::from(solution.residual > tolerance);
        let ball = &visits.balls[v * recorded * BALL..(v * recorded + 1) * BALL];
        student_states.extend(solution.q.iter().chain(ball).map(|&x| x as f32));
    }
    Ok(StartPool {
        teacher: teacher.states,
        student: student_states,
        codes: visits.codes.clone(),
        teacher_path: teacher.path,
        teacher_state_dim: nt + BALL,
        student_state_dim: ns + BALL,
        latent_dim: visits.latent_dim,
        code_steps: 1,
        horizon,
        path_width: task.path_width(),
        unreachable,
    })
}

/// Refuses visits of another teacher, too short for the horizon, or without the strikes the ball
/// terms need.
fn check_visits(task: &TennisTransfer, visits: &TeacherVisits, horizon: usize) -> Result<(), TransferError> {
    let nt = task.teacher.dof();
    visits.check().map_err(|e| TransferError::Config(format!("teacher visits: {e}")))?;
    if task.weights.on_ball() && visits.strikes.is_empty() && !visits.is_empty() {
        return Err(TransferError::Config(
            "the ball terms ([loss] ball_contact, ball_velocity) need the teacher's bat strikes, \
             and these visits have none recorded"
                .into(),
        ));
    }
    if visits.dof != nt || visits.horizon < horizon {
        return Err(TransferError::Config(format!(
            "the teacher visits are of a {}-joint teacher with {} steps recorded; \
             the transfer needs {nt} joints and {horizon}",
            visits.dof, visits.horizon
        )));
    }
    Ok(())
}

/// The teacher's half of the pairs: its start states and paths, and the bat poses (and, with
/// `pairs.shape`, the postures) the student starts from.
struct TeacherSide {
    states: Vec<f32>,
    path: Vec<f32>,
    poses: Vec<([f64; 2], f64)>,
    shapes: Vec<Vec<f64>>,
}

fn teacher_side(task: &TennisTransfer, visits: &TeacherVisits, horizon: usize) -> TeacherSide {
    let (teacher, student, point) = (&task.teacher, &task.student, task.weights.bat_point);
    let nt = teacher.dof();
    let size = visits.len();
    let recorded = visits.horizon + 1;
    let mut states = Vec::with_capacity(size * (nt + BALL));
    let mut path = Vec::with_capacity(size * (horizon + 1) * task.path_width());
    let mut poses = Vec::with_capacity(size);
    let mut shapes = Vec::new();
    for v in 0..size {
        let q = |i: usize| &visits.joints[(v * recorded + i) * nt..(v * recorded + i + 1) * nt];
        let ball = |i: usize| &visits.balls[(v * recorded + i) * BALL..(v * recorded + i + 1) * BALL];
        states.extend(q(0).iter().chain(ball(0)).map(|&x| x as f32));
        for i in 0..=horizon {
            let strike = (i > 0).then(|| visits.strike(v, i - 1)).flatten();
            path.extend(path_row(task, (i > 0).then(|| q(i - 1)), q(i), ball(i), strike));
        }
        poses.push(point.carry(teacher, q(0), student));
        if task.pairs.shape {
            shapes.push(shape_posture(teacher, student, q(0)));
        }
    }
    TeacherSide { states, path, poses, shapes }
}

/// The student's start joints at each teacher bat pose, as `[pool.pairs]` asks: in posture
/// correspondence, laid along the teacher, tracked along each game, or by IK with posture noise
/// (and the pose itself offset by `pose_offset`).
fn student_starts(
    task: &TennisTransfer,
    visits: &TeacherVisits,
    mut poses: Vec<([f64; 2], f64)>,
    shapes: &[Vec<f64>],
    rng: &mut Rng,
) -> Result<Vec<IkSolution>, TransferError> {
    let (teacher, student, point) = (&task.teacher, &task.student, task.weights.bat_point);
    let (nt, ns, size) = (teacher.dof(), student.dof(), visits.len());
    let recorded = visits.horizon + 1;
    let noise: Vec<f64> = (0..size * ns).map(|_| rng.normal() * task.pairs.posture_noise).collect();
    let offset = task.pairs.pose_offset;
    if offset > 0.0 {
        // The student starts a little off the teacher's bat pose, so it learns to move as the
        // teacher does from where its own errors put it (d_0 > 0), not only from a perfect match.
        let angle = offset / student.total_length();
        for (tip, orientation) in &mut poses {
            *tip = [tip[0] + offset * rng.normal(), tip[1] + offset * rng.normal()];
            *orientation += angle * rng.normal();
        }
    }
    let tolerance = task.pairs.reach_tolerance * student.total_length();
    let reached = if task.pairs.lead {
        let teacher_q = |v: usize| &visits.joints[v * recorded * nt..(v * recorded + 1) * nt];
        Ok((0..size).map(|v| lead_solution(teacher, teacher_q(v), student, point)).collect())
    } else if task.pairs.shape {
        parallel_map(&poses, |v, &(tip, orientation)| shaped_pose(student, &shapes[v], tip, orientation, tolerance))
    } else if task.pairs.track && !visits.follows.is_empty() {
        track_poses(student, &poses, &visits.follows, tolerance)
    } else {
        parallel_map(&poses, |v, &(tip, orientation)| -> Result<IkSolution, KinematicsError> {
            let target = pose_target(student, tip, orientation);
            let solution = reach_pose(student, target, tip, tolerance)?;
            if ns <= 3 || task.pairs.posture_noise == 0.0 || solution.residual > tolerance {
                return Ok(solution);
            }
            let noisy: Vec<f64> = solution.q.iter().zip(&noise[v * ns..(v + 1) * ns]).map(|(a, n)| a + n).collect();
            let moved = student.chain.solve_ik_closest(target, &noisy, None, &ik_options(student))?;
            // Noise that pushed the arm out of reach of the pose is dropped rather than the pair.
            Ok(if moved.residual <= tolerance { moved } else { solution })
        })
    };
    Ok(reached.map_err(|source| ArmError::Kinematics { robot: student.name.clone(), source })?)
}

/// One step of the teacher's path (`path_width` values, see [`PATH_WIDTH`](crate::transfer::PATH_WIDTH)): its bat pose at
/// joints `q`, the ball, the magnitude of the executed action from `previous` (0 at a pair's
/// start), with posture correspondence the absolute angles the student's middle links follow,
/// and with the ball terms the bat `strike` of the step that led to `q` (`transfer/ball.rs`).
pub(crate) fn path_row(
    task: &TennisTransfer,
    previous: Option<&[f64]>,
    q: &[f64],
    ball: &[f64],
    strike: Option<&BatStrike>,
) -> Vec<f32> {
    let bat_point = task.weights.bat_point;
    let (point, orientation) = bat_point.pose(&task.teacher, q);
    let action = previous.map_or(0.0, |p| norm(&task.teacher_motion.executed_action(p, q)));
    let mut row: Vec<f64> =
        [point[0], point[1], orientation].into_iter().chain(ball.iter().copied()).chain([action]).collect();
    let middle = task.middle_links();
    if middle > 0 {
        let student = &task.student.chain;
        let posture = lead_posture(&task.teacher, q, &task.student, bat_point).q;
        row.extend(&student.link_angles(&posture)[2..2 + middle]);
    }
    if task.strike_range().is_some() {
        row.extend(strike_columns(strike, task.teacher_motion.dt()));
    }
    row.into_iter().map(|v| v as f32).collect()
}

/// The student posture whose links lie along the teacher's arm: each student link takes the mean
/// absolute angle of the teacher's arm over the same stretch of arc length (both arms have the
/// same length L), the bat the teacher's bat angle. Its null-space posture then follows the
/// teacher's, so what the teacher's decision depends on shows in the student's own joints.
pub(crate) fn shape_posture(teacher: &Arm, student: &Arm, teacher_q: &[f64]) -> Vec<f64> {
    let (tl, sl) = (teacher.chain.links(), student.chain.links());
    let absolute = teacher.chain.link_angles(teacher_q);
    let scale = teacher.total_length() / student.total_length();
    let mean_angle = |lo: f64, hi: f64| {
        let (mut start, mut sum) = (0.0, 0.0);
        for (l, a) in tl.iter().zip(&absolute) {
            let overlap = (hi.min(start + l) - lo.max(start)).max(0.0);
            sum += overlap * a;
            start += l;
        }
        sum / (hi - lo)
    };
    let mut start = 0.0;
    let mut angles: Vec<f64> = sl
        .iter()
        .map(|l| {
            let a = mean_angle(start * scale, (start + l) * scale);
            start += l;
            a
        })
        .collect();
    *angles.last_mut().expect("an arm has links") = *absolute.last().expect("an arm has joints");
    relative_angles(&angles)
}

/// Arm `to` holding its bat as arm `from` at joints `from_q` holds its own (`point` of the two
/// bats together, the same bat angle), its links laid along `from`'s arm ([`shape_posture`]); a
/// pose it cannot take within `tolerance` (m) gets the closest configuration IK finds.
pub fn lay_along(
    from: &Arm,
    from_q: &[f64],
    to: &Arm,
    point: BatPoint,
    tolerance: f64,
) -> Result<IkSolution, KinematicsError> {
    let (tip, orientation) = point.carry(from, from_q, to);
    shaped_pose(to, &shape_posture(from, to, from_q), tip, orientation, tolerance)
}

/// Arm `to` holding its bat as arm `from` at joints `from_q` holds its own (`point` of the two
/// bats together, the same bat angle), with the postures in one-to-one correspondence: `to`'s
/// links between its first two and its bat take the absolute angles of as many of `from`'s links
/// before its bat, its first two links bend as `from`'s do (the sign of joint 1), and the bat
/// takes the pose ([`PlanarChain::pose_with_middle_angles`]).
/// Needs n_to >= 3 and n_from >= n_to - 2.
///
/// Between an nR (n >= 4) and an (n+1)R the map is continuous both ways and its reverse undoes it
/// exactly, so the longer arm's own joints tell all of the shorter one's posture:
/// - to the (n+1)R: its links 2 to n take the nR's links 1 to n-1 and its first two links always
///   bend counter-clockwise ([`LONGER_ARM_BEND`]);
/// - back to the nR: its links after the first take the (n+1)R's links from 2 on, and its first
///   link points where they start ([`PlanarChain::pose_with_trailing_angles`]).
///
/// A bend that followed the sign of the nR's joint 1 (the rule of the other pairs of arms) would
/// flip the longer arm's first two links whenever that joint crosses 0, which a 4R expert's arm
/// may do often; with that rule the 5R oracle of `oracle --lead` kept almost none of its teacher's
/// contacts, with this map far more (and more again with the bats' inner ends matched,
/// [`BatPoint::Wrist`]). The measurements: docs/method.md, "Tennis: the students, the transfer
/// of Eq. 13" (design 1, posture correspondence).
///
/// [`PlanarChain::pose_with_middle_angles`]: tsl_kinematics::PlanarChain::pose_with_middle_angles
/// [`PlanarChain::pose_with_trailing_angles`]: tsl_kinematics::PlanarChain::pose_with_trailing_angles
pub fn lead_posture(from: &Arm, from_q: &[f64], to: &Arm, point: BatPoint) -> MiddlePose {
    let (nf, nt) = (from.dof(), to.dof());
    assert!(nt >= 3 && nf + 2 >= nt, "lead_posture: a {nf}R cannot lead a {nt}R");
    let absolute = from.chain.link_angles(from_q);
    let (tip, orientation) = point.carry(from, from_q, to);
    if nt >= 4 && nf == nt + 1 {
        return to.chain.pose_with_trailing_angles(&absolute[2..], tip);
    }
    let bend = if nf >= 4 && nt == nf + 1 { LONGER_ARM_BEND } else { from_q[1] };
    let middle = &absolute[nf - 1 - (nt - 3)..nf - 1];
    to.chain.pose_with_middle_angles(middle, tip, orientation, bend)
}

/// The sign of joint 1 of the longer arm in [`lead_posture`] between an nR and an (n+1)R.
pub const LONGER_ARM_BEND: f64 = 1.0;

/// [`lead_posture`] as an IK solution, with the IK residual of the bat pose it missed.
fn lead_solution(from: &Arm, from_q: &[f64], to: &Arm, point: BatPoint) -> IkSolution {
    let pose = lead_posture(from, from_q, to, point);
    let (tip, orientation) = point.carry(from, from_q, to);
    let target = pose_target(to, tip, orientation);
    IkSolution { residual: to.chain.residual(target, &pose.q), q: pose.q, iterations: 0 }
}

/// IK to the bat pose from the shape posture `shape`, pulled towards it in the null space; the
/// ordinary [`reach_pose`] when that does not reach.
fn shaped_pose(
    student: &Arm,
    shape: &[f64],
    tip: [f64; 2],
    orientation: f64,
    tolerance: f64,
) -> Result<IkSolution, KinematicsError> {
    let target = pose_target(student, tip, orientation);
    let posture = Posture { rest: shape.to_vec(), weights: vec![1.0; shape.len()], gain: student.posture.gain };
    let solution = student.chain.solve_ik_closest(target, shape, Some(&posture), &ik_options(student))?;
    if solution.residual <= tolerance { Ok(solution) } else { reach_pose(student, target, tip, tolerance) }
}

/// The student's postures along runs of consecutive visits: the first of a run by
/// [`reach_pose`] (with the posture term, as the ready pose), each next one by IK from the
/// previous solution without it, so that the student's null-space posture moves on continuously
/// as it would while following the teacher's bat, rather than jumping back to its IK posture.
fn track_poses(
    student: &Arm,
    poses: &[([f64; 2], f64)],
    follows: &[bool],
    tolerance: f64,
) -> Result<Vec<IkSolution>, KinematicsError> {
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    for (v, &f) in follows.iter().enumerate() {
        match runs.last_mut() {
            Some(run) if f => run.end = v + 1,
            _ => runs.push(v..v + 1),
        }
    }
    let solved = parallel_map(&runs, |_, run| -> Result<Vec<IkSolution>, KinematicsError> {
        let mut out: Vec<IkSolution> = Vec::with_capacity(run.len());
        for &(tip, orientation) in &poses[run.clone()] {
            let target = pose_target(student, tip, orientation);
            let solution = match out.last() {
                None => reach_pose(student, target, tip, tolerance)?,
                Some(previous) => student.chain.solve_ik_closest(target, &previous.q, None, &ik_options(student))?,
            };
            out.push(solution);
        }
        Ok(out)
    })?;
    Ok(solved.into_iter().flatten().collect())
}

/// The bat pose as an IK target; the orientation weighs L per radian, so the residual is in L.
fn pose_target(arm: &Arm, position: [f64; 2], orientation: f64) -> IkTarget {
    IkTarget::Pose { position, orientation, orientation_weight: arm.total_length() }
}

fn ik_options(arm: &Arm) -> IkOptions {
    IkOptions { max_iterations: 500, tolerance: 1e-6 * arm.total_length(), ..IkOptions::default() }
}

/// IK to `target` (a pose with its tip at `tip`) with the posture term, from the rest posture
/// turned towards the tip, then from its mirror image if that does not reach (the pose may need
/// the other elbow); the closer of the two.
fn reach_pose(arm: &Arm, target: IkTarget, tip: [f64; 2], tolerance: f64) -> Result<IkSolution, KinematicsError> {
    let n = arm.dof();
    let bend = arm.posture.rest.get(1).copied().unwrap_or(0.0);
    let mut best: Option<IkSolution> = None;
    for sign in [1.0, -1.0] {
        let mut guess = vec![sign * bend; n];
        guess[0] = tip[1].atan2(tip[0]) - sign * bend * (n as f64 - 1.0) / 2.0;
        let solution = arm.chain.solve_ik_closest(target, &guess, Some(&arm.posture), &ik_options(arm))?;
        if best.as_ref().is_none_or(|b| solution.residual < b.residual) {
            best = Some(solution);
        }
        if best.as_ref().is_some_and(|b| b.residual <= tolerance) {
            break;
        }
    }
    Ok(best.expect("two attempts were made"))
}

impl TennisTransfer {
    /// The student's joints that hold its bat as the teacher holds its own at `teacher_q` (the IK
    /// of the pairs, without noise), and the IK residual in units of the student's length L
    /// (orientation counting L per radian). Used for the student's ready pose at a serve.
    pub fn student_posture(&self, teacher_q: &[f64]) -> Result<(Vec<f64>, f64), TransferError> {
        let (teacher, student, point) = (&self.teacher, &self.student, self.weights.bat_point);
        let (tip, orientation) = point.carry(teacher, teacher_q, student);
        let tolerance = self.pairs.reach_tolerance * student.total_length();
        let solution = if self.pairs.lead {
            Ok(lead_solution(teacher, teacher_q, student, point))
        } else if self.pairs.shape {
            lay_along(teacher, teacher_q, student, point, tolerance)
        } else {
            reach_pose(student, pose_target(student, tip, orientation), tip, tolerance)
        }
        .map_err(|source| ArmError::Kinematics { robot: student.name.clone(), source })?;
        Ok((solution.q, solution.residual / student.total_length()))
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
