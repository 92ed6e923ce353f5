//! Damped-least-squares inverse kinematics of a [`SpatialChain`] for a weighted position and
//! orientation target, with a null-space pull towards a rest posture and the joint position
//! limits enforced by clamping every iterate.

use super::chain::SpatialChain;
use super::math::{Pose, norm, solve_spd, sub};
use crate::error::KinematicsError;

/// Regulariser of the null-space projector: small so the projector is nearly exact.
const NULL_SPACE_EPS: f64 = 1e-9;

/// What the tool frame should reach; a weight of 0 drops that part of the task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialIkTarget {
    pub pose: Pose,
    pub position_weight: f64,
    pub orientation_weight: f64,
}

impl SpatialIkTarget {
    /// Position and orientation, both weighted 1 (metres against radians).
    pub fn pose(pose: Pose) -> Self {
        Self { pose, position_weight: 1.0, orientation_weight: 1.0 }
    }
}

/// Solver settings; see [`SpatialIkOptions::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialIkOptions {
    /// Initial damping; adapted (Levenberg-Marquardt style) as steps succeed or fail.
    pub damping: f64,
    pub max_iterations: usize,
    /// Converged when the position error (m) is below this...
    pub position_tolerance: f64,
    /// ...and the orientation error (rad) below this (each checked only if its weight is > 0).
    pub orientation_tolerance: f64,
    /// Largest joint step (norm) per iteration, so linearisation stays valid far from the target.
    pub max_step: f64,
    /// Null-space posture: `(rest, weights, gain)`; the step adds `gain * W (rest - q)` projected
    /// into the null space of the task Jacobian. `None` for no posture term.
    pub posture: Option<(Vec<f64>, Vec<f64>, f64)>,
}

impl Default for SpatialIkOptions {
    fn default() -> Self {
        Self {
            damping: 1e-2,
            max_iterations: 500,
            position_tolerance: 1e-7,
            orientation_tolerance: 1e-7,
            max_step: 0.2,
            posture: None,
        }
    }
}

/// The last iterate and its residuals; `converged` says whether both tolerances were met.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialIkSolution {
    pub q: Vec<f64>,
    pub position_error: f64,
    pub orientation_error: f64,
    pub iterations: usize,
    pub converged: bool,
}

struct Residual {
    /// Weighted 6-vector: position error then rotation vector.
    e: [f64; 6],
    position: f64,
    orientation: f64,
    cost: f64,
}

impl SpatialChain {
    /// Solves for joint values whose tool frame reaches `target`, starting from `q0` (clamped into the limits).
    pub fn ik(
        &self,
        target: &SpatialIkTarget,
        q0: &[f64],
        options: &SpatialIkOptions,
    ) -> Result<SpatialIkSolution, KinematicsError> {
        self.check_dof(q0.len())?;
        if let Some((rest, weights, _)) = &options.posture {
            self.check_dof(rest.len())?;
            self.check_dof(weights.len())?;
        }
        let mut q = self.clamp(q0);
        let mut res = self.residual(target, &q)?;
        let mut damping = options.damping;
        // The posture pull is only first-order free of task error; it backs off with the damping.
        let mut pull_scale = 1.0;
        let mut iterations = 0;
        while iterations < options.max_iterations && !done(&res, target, options) {
            iterations += 1;
            let step = self.step(target, &q, &res, (damping, pull_scale), options)?;
            let candidate: Vec<f64> = q.iter().zip(&step).map(|(a, b)| a + b).collect();
            let candidate = self.clamp(&candidate);
            let cand_res = self.residual(target, &candidate)?;
            // Accept only steps that reduce the task error; otherwise damp harder and retry.
            if cand_res.cost < res.cost {
                q = candidate;
                res = cand_res;
                damping = (damping * 0.5).max(1e-9);
                pull_scale = (pull_scale * 2.0).min(1.0);
            } else {
                damping = (damping * 4.0).min(1e6);
                pull_scale *= 0.25;
            }
        }
        Ok(SpatialIkSolution {
            converged: done(&res, target, options),
            q,
            position_error: res.position,
            orientation_error: res.orientation,
            iterations,
        })
    }

    fn residual(&self, target: &SpatialIkTarget, q: &[f64]) -> Result<Residual, KinematicsError> {
        let pose = self.fk(q)?;
        let dp = sub(target.pose.position, pose.position);
        let dr = pose.rotation_error_to(&target.pose);
        let (wp, wo) = (target.position_weight, target.orientation_weight);
        let e = [wp * dp[0], wp * dp[1], wp * dp[2], wo * dr[0], wo * dr[1], wo * dr[2]];
        Ok(Residual { e, position: norm(dp), orientation: norm(dr), cost: e.iter().map(|v| v * v).sum() })
    }

    /// One damped least-squares step `J^T (J J^T + d^2 I)^-1 e` plus the projected posture pull.
    fn step(
        &self,
        target: &SpatialIkTarget,
        q: &[f64],
        res: &Residual,
        (damping, pull_scale): (f64, f64),
        options: &SpatialIkOptions,
    ) -> Result<Vec<f64>, KinematicsError> {
        let mut jac = self.jacobian(q)?;
        for (r, row) in jac.iter_mut().enumerate() {
            let w = if r < 3 { target.position_weight } else { target.orientation_weight };
            row.iter_mut().for_each(|v| *v *= w);
        }
        // Active set: a joint on a limit that the step pushes outwards is frozen (its column
        // zeroed) and the step re-solved, so clamping does not stall the other joints.
        let limits = self.position_limits();
        let mut step = vec![0.0; q.len()];
        for _ in 0..=q.len() {
            step = jt_solve(&jac, &res.e, damping * damping).unwrap_or_else(|| vec![0.0; q.len()]);
            let mut frozen_any = false;
            for (c, (&(lo, hi), (&qc, sc))) in limits.iter().zip(q.iter().zip(&mut step)).enumerate() {
                if (qc <= lo && *sc < 0.0) || (qc >= hi && *sc > 0.0) {
                    *sc = 0.0;
                    if jac.iter().any(|row| row[c] != 0.0) {
                        jac.iter_mut().for_each(|row| row[c] = 0.0);
                        frozen_any = true;
                    }
                }
            }
            if !frozen_any {
                break;
            }
        }
        if let Some((rest, weights, gain)) = &options.posture {
            let pull: Vec<f64> =
                q.iter().zip(rest).zip(weights).map(|((qi, r), w)| pull_scale * gain * w * (r - qi)).collect();
            let jz: [f64; 6] = std::array::from_fn(|r| jac[r].iter().zip(&pull).map(|(a, b)| a * b).sum());
            let back = jt_solve(&jac, &jz, NULL_SPACE_EPS).unwrap_or_else(|| vec![0.0; q.len()]);
            for ((s, p), b) in step.iter_mut().zip(&pull).zip(&back) {
                *s += p - b;
            }
        }
        let len = step.iter().map(|v| v * v).sum::<f64>().sqrt();
        if len > options.max_step {
            step.iter_mut().for_each(|v| *v *= options.max_step / len);
        }
        Ok(step)
    }
}

fn done(res: &Residual, target: &SpatialIkTarget, options: &SpatialIkOptions) -> bool {
    (target.position_weight == 0.0 || res.position < options.position_tolerance)
        && (target.orientation_weight == 0.0 || res.orientation < options.orientation_tolerance)
}

/// `J^T (J J^T + reg I)^-1 v` for the 6 x n matrix `jac`.
fn jt_solve(jac: &[Vec<f64>; 6], v: &[f64; 6], reg: f64) -> Option<Vec<f64>> {
    let mut a = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            a[i][j] = jac[i].iter().zip(&jac[j]).map(|(x, y)| x * y).sum::<f64>() + if i == j { reg } else { 0.0 };
        }
    }
    let y = solve_spd(&a, v)?;
    let n = jac[0].len();
    Some((0..n).map(|c| (0..6).map(|r| jac[r][c] * y[r]).sum()).collect())
}
