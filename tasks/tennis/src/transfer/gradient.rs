//! Eq. 13 for a horizon of one step in plain Rust, with its gradient in the student's action
//! written out: the [`AnalyticLoss`] of [`TennisTransfer`].
//!
//! Per pair, with link angles theta_i = q_1 + ... + q_i of the student's joints q:
//! - the step q' = q + dt * max_joint_speed * clamp(a, -1, 1), whose gradient is dt *
//!   max_joint_speed through the clamp (straight through) or zero beyond it;
//! - the bat point p(q) = sum over the point's links of l_i (cos theta_i, sin theta_i), so
//!   dp/dtheta_i = l_i (-sin theta_i, cos theta_i), and a link angle's gradient reaches every
//!   joint before it (dL/dq_j = sum over i >= j of dL/dtheta_i);
//! - d = ||p - p_T|| (dd/dp = (p - p_T) / d), the wrapped bat angle distance |wrap(theta_n -
//!   theta_T)| (gradient its sign), the posture term's mean wrapped distance of the middle links;
//! - each term weighted by exp(-alpha_task d_0), a constant of the pair, and taken as d_1 (`gap =
//!   "close"`) or |d_1 - d_0| (`"keep"`, Eq. 8); the action term | ||clamp(a)|| - ||a_T|| |.
//!
//! The same formulas as the tensor loss of `tennis.rs` and `tsl_loss.rs` (tested against its
//! autodiff and against finite differences), in f64 per pair.

use tsl_transfer::TransferTask;
use tsl_transfer::{AnalyticLoss, StepRows};

use crate::transfer::loss::{ClampGradient, GapTerm};
use crate::transfer::{BatPoint, PATH_ACTION, PATH_ORIENTATION, PATH_POINT, PATH_WIDTH, TennisTransfer, parts};

/// |wrap(d)| to (-pi, pi] as `wrapped_angle_distance` wraps it, and the sign of the wrapped value.
fn wrapped(difference: f64) -> (f64, f64) {
    let turn = 2.0 * std::f64::consts::PI;
    let w = difference - ((difference - std::f64::consts::PI) / turn).ceil() * turn;
    (w.abs(), sign(w))
}

/// The sign as the gradient of `abs` takes it (0 at 0).
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The student's pose terms at joints `q` against one step of the teacher's path.
struct Pose {
    /// (sin, cos) of each link angle of the bat point.
    sin_cos: Vec<(f64, f64)>,
    /// Bat point minus the teacher's, and its norm.
    offset: [f64; 2],
    distance: f64,
    /// The wrapped bat angle distance and its sign.
    orientation: (f64, f64),
    /// Per middle link, the wrapped distance and its sign.
    middle: Vec<(f64, f64)>,
}

impl Pose {
    fn posture(&self) -> f64 {
        if self.middle.is_empty() {
            0.0
        } else {
            self.middle.iter().map(|m| m.0).sum::<f64>() / self.middle.len() as f64
        }
    }
}

impl TennisTransfer {
    fn analytic_pose(&self, q: &[f64], path: &[f32]) -> Pose {
        let links = self.student.chain.links();
        let theta = self.student.chain.link_angles(q);
        let sin_cos: Vec<(f64, f64)> = theta.iter().take(self.point_links()).map(|t| t.sin_cos()).collect();
        let mut point = [0.0, 0.0];
        for (l, (sin, cos)) in links.iter().zip(&sin_cos) {
            point[0] += l * cos;
            point[1] += l * sin;
        }
        let target = &path[PATH_POINT];
        let offset = [point[0] - f64::from(target[0]), point[1] - f64::from(target[1])];
        let distance = (offset[0] * offset[0] + offset[1] * offset[1] + 1e-12).sqrt();
        let n = q.len();
        let orientation = wrapped(theta[n - 1] - f64::from(path[PATH_ORIENTATION][0]));
        let middle =
            (0..self.middle_links()).map(|k| wrapped(theta[2 + k] - f64::from(path[PATH_WIDTH + k]))).collect();
        Pose { sin_cos, offset, distance, orientation, middle }
    }

    /// The links summed for the matched bat point: all of them for the tip, all but the bat for
    /// the wrist.
    fn point_links(&self) -> usize {
        match self.weights.bat_point {
            BatPoint::Tip => self.student.dof(),
            BatPoint::Wrist => self.student.dof() - 1,
        }
    }
}

/// A term's value from d_0 and d_1 and the factor of d_1's gradient in it, before the weight
/// exp(-alpha d_0).
fn gap_term(gap: GapTerm, d0: f64, d1: f64) -> (f64, f64) {
    match gap {
        GapTerm::Close => (d1, 1.0),
        GapTerm::Keep => ((d1 - d0).abs(), sign(d1 - d0)),
    }
}

impl AnalyticLoss for TennisTransfer {
    fn part_names(&self) -> Vec<&'static str> {
        vec![
            parts::POSITION,
            parts::ORIENTATION,
            parts::ACTION,
            parts::DISTANCE_RATIO,
            parts::ORIENTATION_GAP,
            parts::POSTURE,
        ]
    }

    fn sums(&self, step: StepRows<'_>, alpha_task: f64, action_grad: &mut [f32]) -> (f64, Vec<f64>) {
        let StepRows { start, path, action } = step;
        let (n, ns, width) = (self.student.dof(), self.student_state_dim(), self.path_width());
        let rows = start.len() / ns;
        assert_eq!(action.len(), rows * n, "one action per joint and pair");
        assert_eq!(path.len(), rows * 2 * width, "the teacher's path at steps 0 and 1 per pair");
        let w = &self.weights;
        let (scale, length) = (self.student_motion.action_scale(), self.student.total_length());
        let mut sums = vec![0.0f64; 6];
        let mut total = 0.0;
        let (mut q, mut next) = (vec![0.0f64; n], vec![0.0f64; n]);
        let mut clamped = vec![0.0f64; n];
        let mut d_theta = vec![0.0f64; n];
        for r in 0..rows {
            let (path0, path1) =
                (&path[r * 2 * width..(r * 2 + 1) * width], &path[(r * 2 + 1) * width..(r * 2 + 2) * width]);
            let a = &action[r * n..(r + 1) * n];
            for j in 0..n {
                q[j] = f64::from(start[r * ns + j]);
                clamped[j] = f64::from(a[j].clamp(-1.0, 1.0));
                next[j] = q[j] + scale * clamped[j];
            }
            let before = self.analytic_pose(&q, path0);
            let after = self.analytic_pose(&next, path1);
            let weight = |d0: f64| (-alpha_task * d0).exp();
            let (position, g_position) = gap_term(w.gap, before.distance, after.distance);
            let (orientation, g_orientation) = gap_term(w.gap, before.orientation.0, after.orientation.0);
            let (posture, g_posture) = gap_term(w.gap, before.posture(), after.posture());
            let (w_position, w_orientation) = (weight(before.distance), weight(before.orientation.0));
            let w_posture = if after.middle.is_empty() { 0.0 } else { weight(before.posture()) };
            let magnitude = (clamped.iter().map(|c| c * c).sum::<f64>() + 1e-12).sqrt();
            let action_gap = magnitude - f64::from(path1[PATH_ACTION][0]);
            let row = [
                w_position * position,
                w_orientation * orientation,
                action_gap.abs(),
                after.distance / length,
                after.orientation.0,
                w_posture * posture,
            ];
            total += w.position * row[0] + w.orientation * row[1] + w.action * row[2] + w.posture * row[5];
            sums.iter_mut().zip(row).for_each(|(s, v)| *s += v);

            // Back through the link angles of the pose after the step.
            d_theta.fill(0.0);
            let point = w.position * w_position * g_position / after.distance;
            let links = self.student.chain.links();
            for (i, (sin, cos)) in after.sin_cos.iter().enumerate() {
                d_theta[i] += point * links[i] * (-sin * after.offset[0] + cos * after.offset[1]);
            }
            d_theta[n - 1] += w.orientation * w_orientation * g_orientation * after.orientation.1;
            let middle = after.middle.len().max(1) as f64;
            for (k, m) in after.middle.iter().enumerate() {
                d_theta[2 + k] += w.posture * w_posture * g_posture * m.1 / middle;
            }
            let mut suffix = 0.0;
            for j in (0..n).rev() {
                suffix += d_theta[j];
                let inside = (-1.0..=1.0).contains(&a[j]);
                let through_clamp = match w.clamp_gradient {
                    ClampGradient::StraightThrough => 1.0,
                    ClampGradient::Zero => f64::from(u8::from(inside)),
                };
                let mut g = suffix * scale * through_clamp;
                if inside {
                    g += w.action * sign(action_gap) * clamped[j] / magnitude;
                }
                action_grad[r * n + j] = g as f32;
            }
        }
        (total, sums)
    }
}
