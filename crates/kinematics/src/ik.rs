//! Damped-least-squares inverse kinematics and resolved-rate control.
//!
//! The task space has 2 (position) or 3 (pose) rows, so every linear solve is
//! a tiny dense system handled by hand; the task dimension is a const generic.

use std::f64::consts::PI;

use crate::chain::PlanarChain;
use crate::error::KinematicsError;

/// Regulariser of the null-space projector: small enough that the projector is
/// nearly exact (the posture term leaves no task residual), large enough to keep
/// the solve finite at singular configurations.
const NULL_SPACE_EPS: f64 = 1e-9;
/// Below this error the damping is scaled down, since damping limits precision.
const DAMPING_FADE: f64 = 1e-2;
/// Floor on the damped regulariser so a singular J J^T never reaches the solver.
const MIN_REG: f64 = 1e-12;

/// A secondary objective for redundant arms: `0.5 * sum_j weights[j] * (q_j - rest[j])^2`, descended in the
/// null space of the task Jacobian so a redundant arm keeps a consistent posture.
///
/// `q_j - rest[j]` is taken modulo a full turn (wrapped to (-pi, pi]). The objective is
/// not convex: the mirror-image curl of the arm can be a second local minimum.
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    pub rest: Vec<f64>,
    pub weights: Vec<f64>,
    pub gain: f64,
}

impl Posture {
    /// rest = [0, bend, bend, ...], weights = [0, 1, 1, ...] (the base joint is free), gain given.
    pub fn uniform_bend(dof: usize, bend: f64, gain: f64) -> Self {
        let mut rest = vec![bend; dof];
        let mut weights = vec![1.0; dof];
        if dof > 0 {
            rest[0] = 0.0;
            weights[0] = 0.0;
        }
        Self { rest, weights, gain }
    }

    /// Descent direction gain * W (rest - q) of the posture objective.
    ///
    /// The difference is wrapped to (-pi, pi]: a joint at rest + 2 pi is in the
    /// rest posture, and pulling it back a full turn would drag the arm through
    /// folded (singular) configurations.
    fn step(&self, q: &[f64]) -> Vec<f64> {
        q.iter().zip(&self.rest).zip(&self.weights).map(|((qi, r), w)| self.gain * w * wrap_angle(r - qi)).collect()
    }

    fn check(&self, dof: usize) -> Result<(), KinematicsError> {
        for got in [self.rest.len(), self.weights.len()] {
            if got != dof {
                return Err(KinematicsError::WrongDof { expected: dof, got });
            }
        }
        Ok(())
    }
}

/// What the effector should reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkTarget {
    Position([f64; 2]),
    /// Position and the last link's absolute orientation; orientation_weight scales the angle error against the position error.
    Pose {
        position: [f64; 2],
        orientation: f64,
        orientation_weight: f64,
    },
}

/// Solver settings; see [`IkOptions::default`] for the usual values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    pub damping: f64,
    pub max_iterations: usize,
    /// Absolute, in length units (for poses: norm of position and weighted angle error).
    pub tolerance: f64,
    /// Largest per-joint change in one iteration (radians); the whole step is scaled.
    pub max_step: f64,
}

impl Default for IkOptions {
    /// Damping 1e-2, 200 iterations, tolerance 1e-6, at most 0.2 rad per joint and step.
    fn default() -> Self {
        Self { damping: 1e-2, max_iterations: 200, tolerance: 1e-6, max_step: 0.2 }
    }
}

/// A converged IK result.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Joint angles, not wrapped (so warm-started solutions stay continuous).
    pub q: Vec<f64>,
    /// Task error norm at `q`.
    pub residual: f64,
    /// Number of updates applied.
    pub iterations: usize,
}

impl PlanarChain {
    /// Damped-least-squares IK from q0 with an optional null-space posture term.
    /// Returns Err(NotConverged) when the task residual is still above tolerance after max_iterations
    /// (for example an unreachable target); Err(WrongDof) on bad input sizes.
    pub fn solve_ik(
        &self,
        target: IkTarget,
        q0: &[f64],
        posture: Option<&Posture>,
        options: &IkOptions,
    ) -> Result<IkSolution, KinematicsError> {
        let solution = self.solve_ik_closest(target, q0, posture, options)?;
        if solution.residual < options.tolerance {
            Ok(solution)
        } else {
            Err(KinematicsError::NotConverged { residual: solution.residual, iterations: solution.iterations })
        }
    }

    /// [`solve_ik`](Self::solve_ik) that also returns where it stopped when the residual is still
    /// above tolerance (an unreachable target: the closest configuration the descent found, with
    /// its `residual`). Err(NotConverged) only when the iteration went non-finite;
    /// Err(WrongDof) on bad input sizes.
    pub fn solve_ik_closest(
        &self,
        target: IkTarget,
        q0: &[f64],
        posture: Option<&Posture>,
        options: &IkOptions,
    ) -> Result<IkSolution, KinematicsError> {
        self.check_dof(q0)?;
        if let Some(p) = posture {
            p.check(self.dof())?;
        }
        match target {
            IkTarget::Position(t) => iterate(q0, posture, options, |q| (self.position_error(t, q), self.jacobian(q))),
            IkTarget::Pose { position, orientation, orientation_weight: w } => iterate(q0, posture, options, |q| {
                // Weighting both the error and the Jacobian row keeps them consistent.
                let cols = self.pose_jacobian(q).into_iter().map(|[a, b, c]| [a, b, w * c]).collect();
                (self.pose_error(position, orientation, w, q), cols)
            }),
        }
    }

    /// The task error IK minimises, as a length: the effector's distance from a position target,
    /// or for a pose the norm of that distance and the weighted wrapped angle error. Panics on a
    /// wrong `q` length.
    pub fn residual(&self, target: IkTarget, q: &[f64]) -> f64 {
        match target {
            IkTarget::Position(t) => norm(&self.position_error(t, q)),
            IkTarget::Pose { position, orientation, orientation_weight: w } => {
                norm(&self.pose_error(position, orientation, w, q))
            }
        }
    }

    fn position_error(&self, target: [f64; 2], q: &[f64]) -> [f64; 2] {
        let e = self.effector(q);
        [target[0] - e[0], target[1] - e[1]]
    }

    fn pose_error(&self, position: [f64; 2], orientation: f64, weight: f64, q: &[f64]) -> [f64; 3] {
        let [dx, dy] = self.position_error(position, q);
        [dx, dy, weight * wrap_angle(orientation - self.orientation(q))]
    }

    /// Resolved-rate control: joint speeds qdot = J# v + (I - J# J) * gain * W (rest - q), with J# the damped
    /// pseudo-inverse J^T (J J^T + damping^2 I)^-1. `task_velocity` has 2 entries (position) or 3 (position, orientation rate).
    ///
    /// Panics on a wrong `q` or posture length or a task velocity that is not 2 or 3 long.
    pub fn joint_velocity(
        &self,
        q: &[f64],
        task_velocity: &[f64],
        posture: Option<&Posture>,
        damping: f64,
    ) -> Vec<f64> {
        self.assert_dof(q);
        if let Some(p) = posture {
            assert!(p.check(self.dof()).is_ok(), "posture size must match dof");
        }
        let reg = (damping * damping).max(MIN_REG);
        match *task_velocity {
            [vx, vy] => rate(&self.jacobian(q), [vx, vy], q, posture, reg),
            [vx, vy, w] => rate(&self.pose_jacobian(q), [vx, vy, w], q, posture, reg),
            _ => panic!("task velocity needs 2 or 3 entries, got {}", task_velocity.len()),
        }
    }
}

/// The DLS loop, shared by position and pose targets. `task` returns the task
/// error (target - current) and the Jacobian columns at q. Stops converged or after
/// `max_iterations`, returning the last iterate either way.
fn iterate<const M: usize>(
    q0: &[f64],
    posture: Option<&Posture>,
    options: &IkOptions,
    task: impl Fn(&[f64]) -> ([f64; M], Vec<[f64; M]>),
) -> Result<IkSolution, KinematicsError> {
    let mut q = q0.to_vec();
    let mut iterations = 0;
    loop {
        let (e, cols) = task(&q);
        let residual = norm(&e);
        let posture_step = match posture {
            Some(p) => null_project(&cols, &p.step(&q), NULL_SPACE_EPS),
            None => vec![0.0; q.len()],
        };
        let settled = norm(&posture_step) < options.tolerance;
        if (residual < options.tolerance && settled) || iterations >= options.max_iterations {
            return Ok(IkSolution { q, residual, iterations });
        }
        if !residual.is_finite() || q.iter().any(|v| !v.is_finite()) {
            return Err(KinematicsError::NotConverged { residual: f64::NAN, iterations });
        }
        let damping = options.damping * (residual / DAMPING_FADE).min(1.0);
        let reg = (damping * damping).max(MIN_REG);
        let mut dq = pinv_apply(&cols, &e, reg);
        for (d, p) in dq.iter_mut().zip(&posture_step) {
            *d += p;
        }
        let largest = dq.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        let scale = if largest > options.max_step { options.max_step / largest } else { 1.0 };
        for (qi, d) in q.iter_mut().zip(&dq) {
            *qi += scale * d;
        }
        iterations += 1;
    }
}

/// qdot = J# v + (I - J# J) g with the same damped J# in both terms.
fn rate<const M: usize>(cols: &[[f64; M]], v: [f64; M], q: &[f64], posture: Option<&Posture>, reg: f64) -> Vec<f64> {
    let mut qdot = pinv_apply(cols, &v, reg);
    if let Some(p) = posture {
        for (d, n) in qdot.iter_mut().zip(null_project(cols, &p.step(q), reg)) {
            *d += n;
        }
    }
    qdot
}

/// An angle wrapped to (-pi, pi]: a difference of angles taken the short way round.
pub fn wrap_angle(a: f64) -> f64 {
    let r = a.rem_euclid(2.0 * PI);
    if r > PI { r - 2.0 * PI } else { r }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// J x for J given by its columns.
fn apply<const M: usize>(cols: &[[f64; M]], x: &[f64]) -> [f64; M] {
    let mut out = [0.0; M];
    for (c, xj) in cols.iter().zip(x) {
        for r in 0..M {
            out[r] += c[r] * xj;
        }
    }
    out
}

/// J^T (J J^T + reg I)^-1 v.
fn pinv_apply<const M: usize>(cols: &[[f64; M]], v: &[f64; M], reg: f64) -> Vec<f64> {
    let mut a = [[0.0; M]; M];
    for c in cols {
        for r in 0..M {
            for s in 0..M {
                a[r][s] += c[r] * c[s];
            }
        }
    }
    for (r, row) in a.iter_mut().enumerate() {
        row[r] += reg;
    }
    let y = solve(a, *v);
    cols.iter().map(|c| c.iter().zip(&y).map(|(a, b)| a * b).sum()).collect()
}

/// (I - J^T (J J^T + reg I)^-1 J) g: the part of g that (almost) does not move the task.
fn null_project<const M: usize>(cols: &[[f64; M]], g: &[f64], reg: f64) -> Vec<f64> {
    let jg = apply(cols, g);
    let back = pinv_apply(cols, &jg, reg);
    g.iter().zip(back).map(|(a, b)| a - b).collect()
}

/// Gaussian elimination with partial pivoting; the matrix is SPD by construction,
/// but pivoting costs nothing at this size and tolerates a near-singular one.
fn solve<const M: usize>(mut a: [[f64; M]; M], mut b: [f64; M]) -> [f64; M] {
    for k in 0..M {
        let p = (k..M).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs())).unwrap_or(k);
        a.swap(k, p);
        b.swap(k, p);
        if a[k][k] == 0.0 {
            continue; // singular direction: leave it out rather than divide by zero
        }
        let pivot = a[k];
        for i in k + 1..M {
            let f = a[i][k] / pivot[k];
            for (x, p) in a[i][k..].iter_mut().zip(&pivot[k..]) {
                *x -= f * p;
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = [0.0; M];
    for k in (0..M).rev() {
        if a[k][k] == 0.0 {
            continue;
        }
        let s: f64 = (k + 1..M).map(|j| a[k][j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

// The tests live in their own file to keep this one short.
#[cfg(test)]
mod tests;
