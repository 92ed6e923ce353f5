//! How joint angles move under an action, in plain Rust (rollouts of the frozen teacher, the
//! evaluations) and on tensors (the student's differentiable step).
//!
//! A robot either takes its actions as joint speeds directly: q' = q + dt a, or, as an
//! environment with speed limits does, clamps each action to [-1, 1] and scales it by the
//! robot's joint-speed limit:
//! q' = q + dt * clamp(a, -1, 1) * max_joint_speed. The tensor version uses Burn's `clamp`,
//! whose gradient is zero outside [-1, 1] (a saturated command does not move the arm, so a
//! small change of it does not either).

use burn::tensor::Tensor;

/// One control step of a robot's joints in plain Rust, for the rollouts of `rollout.rs`: a
/// [`JointMotion`], or a task's own (per-joint limits, say).
pub trait JointStep: Sync {
    /// The next joint angles after `action`, in place.
    fn step(&self, q: &mut [f64], action: &[f32]);
}

impl JointStep for JointMotion {
    fn step(&self, q: &mut [f64], action: &[f32]) {
        self.apply(q, action);
    }
}

impl<T: JointStep + ?Sized> JointStep for &T {
    fn step(&self, q: &mut [f64], action: &[f32]) {
        (**self).step(q, action);
    }
}

/// The joint-space integrator of one robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointMotion {
    /// q' = q + dt a.
    Velocity { dt: f64 },
    /// q' = q + dt * clamp(a, -1, 1) * max_joint_speed (rad/s).
    Limited { dt: f64, max_joint_speed: f64 },
}

impl JointMotion {
    pub fn dt(&self) -> f64 {
        match *self {
            Self::Velocity { dt } | Self::Limited { dt, .. } => dt,
        }
    }

    /// The next joint angles, in place.
    pub fn apply(&self, q: &mut [f64], action: &[f32]) {
        assert_eq!(q.len(), action.len(), "one action per joint");
        match *self {
            // Written as before the enum existed, so velocity rollouts keep their exact values.
            Self::Velocity { dt } => q.iter_mut().zip(action).for_each(|(q, a)| *q += dt * f64::from(*a)),
            Self::Limited { dt, max_joint_speed } => {
                q.iter_mut().zip(action).for_each(|(q, a)| *q += dt * (f64::from(a.clamp(-1.0, 1.0)) * max_joint_speed))
            }
        }
    }

    /// The differentiable step of a batch: joint angles `[batch, n]` and actions `[batch, n]`.
    pub fn apply_tensor(&self, q: Tensor<2>, action: Tensor<2>) -> Tensor<2> {
        match *self {
            Self::Velocity { dt } => q + action.mul_scalar(dt),
            Self::Limited { dt, max_joint_speed } => q + action.clamp(-1.0, 1.0).mul_scalar(dt * max_joint_speed),
        }
    }

    /// How far a joint moves in one step per unit of (clamped) action: dt, or dt *
    /// max_joint_speed.
    pub fn action_scale(&self) -> f64 {
        match *self {
            Self::Velocity { dt } => dt,
            Self::Limited { dt, max_joint_speed } => dt * max_joint_speed,
        }
    }

    /// The action the robot executed between `q` and `next` (for `Limited`, the clamped one: a
    /// recorded path cannot tell a saturated command from a larger one).
    pub fn executed_action(&self, q: &[f64], next: &[f64]) -> Vec<f64> {
        let scale = self.action_scale();
        q.iter().zip(next).map(|(a, b)| (b - a) / scale).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tsl_models::{DeviceKind, matrix, to_vec};

    #[test]
    fn tensor_step_matches_the_plain_step_and_clamps() {
        let device = DeviceKind::Ndarray.device().unwrap();
        let q = [0.1, -0.4, 2.0];
        let a = [0.5f32, -3.0, 1.5];
        for motion in [JointMotion::Velocity { dt: 0.05 }, JointMotion::Limited { dt: 0.02, max_joint_speed: 5.0 }] {
            let mut plain = q.to_vec();
            motion.apply(&mut plain, &a);
            let qt = matrix(q.iter().map(|&v| v as f32).collect(), 1, 3, &device);
            let tensor = to_vec(motion.apply_tensor(qt, matrix(a.to_vec(), 1, 3, &device)));
            for (p, t) in plain.iter().zip(&tensor) {
                assert!((p - f64::from(*t)).abs() < 1e-6, "{plain:?} vs {tensor:?}");
            }
            let executed = motion.executed_action(&q, &plain);
            let expected: Vec<f64> = match motion {
                JointMotion::Velocity { .. } => a.iter().map(|&v| f64::from(v)).collect(),
                JointMotion::Limited { .. } => vec![0.5, -1.0, 1.0],
            };
            for (e, x) in executed.iter().zip(&expected) {
                assert!((e - x).abs() < 1e-9, "{executed:?} vs {expected:?}");
            }
        }
    }

    /// The clamp passes the gradient inside [-1, 1] and none outside.
    #[test]
    fn limited_step_gradient_is_zero_where_saturated() {
        let device = DeviceKind::Ndarray.device().unwrap().autodiff();
        let motion = JointMotion::Limited { dt: 0.02, max_joint_speed: 5.0 };
        let a = matrix(vec![0.3, -1.7, 1.2, -0.9], 1, 4, &device).require_grad();
        let q = matrix(vec![0.0; 4], 1, 4, &device);
        let grads = motion.apply_tensor(q, a.clone()).sum().backward();
        let g = to_vec(a.grad(&grads).unwrap());
        let expected = [0.1f32, 0.0, 0.0, 0.1];
        for (got, want) in g.iter().zip(expected) {
            assert!((got - want).abs() < 1e-6, "{g:?}");
        }
    }
}
