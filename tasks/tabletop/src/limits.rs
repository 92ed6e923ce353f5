//! How an arm's joints move under an action, within its limits, in plain Rust (rollouts,
//! evaluations) and on tensors (the student's differentiable step); and the count of the
//! commands that met a limit.
//!
//! Every arm's action is its joint speed as a fraction of the joint's velocity limit (the
//! action clamp, as in Tennis): q' = clip(q + dt * v_max * clamp(a, -1, 1), lower, upper). A
//! command beyond +-1 is a *velocity event*, a step that the position limits stopped is a
//! *position event*; the evaluation reports both as limit violations (a well-trained decoder has
//! none, it never asks for what the arm cannot do).

use std::sync::atomic::{AtomicUsize, Ordering};

use burn::tensor::{Device, Tensor};
use tsl_models::matrix;
use tsl_transfer::JointStep;

/// The joint step of one arm: its control period and its limits, per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmMotion {
    pub dt: f64,
    /// Velocity limits, rad/s (m/s for a prismatic joint).
    pub speed: Vec<f64>,
    /// Position limits; infinite for continuous joints.
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// Velocity and position events counted over a rollout (see the module doc).
#[derive(Debug, Default)]
pub struct LimitCounter {
    pub velocity: AtomicUsize,
    pub position: AtomicUsize,
}

impl LimitCounter {
    pub fn counts(&self) -> (usize, usize) {
        (self.velocity.load(Ordering::Relaxed), self.position.load(Ordering::Relaxed))
    }
}

/// An [`ArmMotion`] that counts its limit events as it steps, for the evaluations.
#[derive(Clone, Copy)]
pub struct CountedMotion<'a> {
    pub motion: &'a ArmMotion,
    pub counter: &'a LimitCounter,
}

impl ArmMotion {
    pub fn dof(&self) -> usize {
        self.speed.len()
    }

    /// The step of one joint: the next value, and whether the velocity and position limits acted.
    fn joint_step(&self, j: usize, q: f64, action: f32) -> (f64, bool, bool) {
        let a = f64::from(action);
        let next = q + self.dt * self.speed[j] * a.clamp(-1.0, 1.0);
        let limited = next.clamp(self.lower[j], self.upper[j]);
        (limited, a.abs() > 1.0, limited != next)
    }

    /// The velocity and position events of one step of `action` from `q`.
    pub fn events(&self, q: &[f64], action: &[f32]) -> (usize, usize) {
        (0..q.len()).fold((0, 0), |(v, p), j| {
            let (_, velocity, position) = self.joint_step(j, q[j], action[j]);
            (v + usize::from(velocity), p + usize::from(position))
        })
    }

    /// The action of joint speeds `qdot` (each over its joint's velocity limit).
    pub fn action_of(&self, qdot: &[f64]) -> Vec<f64> {
        qdot.iter().zip(&self.speed).map(|(v, s)| v / s).collect()
    }

    /// The tensors of the differentiable step on `device`.
    pub fn tensors(&self, device: &Device) -> MotionTensors {
        let row = |values: Vec<f64>| {
            let n = values.len();
            matrix(values.into_iter().map(|v| v as f32).collect(), 1, n, device)
        };
        // Continuous joints clamp at +-1e9 rad: never reached, and exact in f32.
        let finite = |v: &[f64]| v.iter().map(|x| x.clamp(-1e9, 1e9)).collect::<Vec<_>>();
        MotionTensors {
            scale: row(self.speed.iter().map(|s| s * self.dt).collect()),
            lower: row(finite(&self.lower)),
            upper: row(finite(&self.upper)),
        }
    }
}

impl JointStep for ArmMotion {
    fn step(&self, q: &mut [f64], action: &[f32]) {
        assert_eq!(q.len(), action.len(), "one action per joint");
        for (j, (q, a)) in q.iter_mut().zip(action).enumerate() {
            *q = self.joint_step(j, *q, *a).0;
        }
    }
}

impl JointStep for CountedMotion<'_> {
    fn step(&self, q: &mut [f64], action: &[f32]) {
        let (mut velocity, mut position) = (0, 0);
        for (j, (q, a)) in q.iter_mut().zip(action).enumerate() {
            let (next, v, p) = self.motion.joint_step(j, *q, *a);
            *q = next;
            velocity += usize::from(v);
            position += usize::from(p);
        }
        self.counter.velocity.fetch_add(velocity, Ordering::Relaxed);
        self.counter.position.fetch_add(position, Ordering::Relaxed);
    }
}

/// [`ArmMotion`]'s constants on a device: `[1, dof]` rows.
#[derive(Debug, Clone)]
pub struct MotionTensors {
    scale: Tensor<2>,
    lower: Tensor<2>,
    upper: Tensor<2>,
}

impl MotionTensors {
    /// The next joint values of a batch `[batch, dof]`; the clamps pass no gradient where they act.
    pub fn step(&self, q: Tensor<2>, action: Tensor<2>) -> Tensor<2> {
        let dims = q.dims();
        let next = q + action.clamp(-1.0, 1.0) * self.scale.clone();
        next.max_pair(self.lower.clone().expand(dims)).min_pair(self.upper.clone().expand(dims))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tsl_models::{DeviceKind, to_vec};

    fn motion() -> ArmMotion {
        ArmMotion {
            dt: 0.1,
            speed: vec![2.0, 1.0, 0.5],
            lower: vec![-1.0, f64::NEG_INFINITY, 0.0],
            upper: vec![1.0, f64::INFINITY, 0.3],
        }
    }

    #[test]
    fn the_step_clamps_speed_and_position_and_counts_both() {
        let motion = motion();
        let counter = LimitCounter::default();
        let counted = CountedMotion { motion: &motion, counter: &counter };
        let mut q = vec![0.95, 5.0, 0.28];
        counted.step(&mut q, &[0.5, -3.0, 1.0]);
        // 0.95 + 0.1 = 1.05 stops at 1; -3 clamps to -1: 5 - 0.1; 0.28 + 0.05 stops at 0.3.
        assert_eq!(q, vec![1.0, 4.9, 0.3]);
        assert_eq!(counter.counts(), (1, 2));
        let mut free = vec![0.0, 0.0, 0.1];
        counted.step(&mut free, &[0.5, 0.5, -0.5]);
        assert_eq!(counter.counts(), (1, 2));
        assert!((free[0] - 0.1).abs() < 1e-12 && (free[1] - 0.05).abs() < 1e-12 && (free[2] - 0.075).abs() < 1e-12);
    }

    #[test]
    fn the_tensor_step_is_the_plain_step() {
        let device = DeviceKind::Ndarray.device().unwrap();
        let motion = motion();
        let (q, a) = (vec![0.95, 5.0, 0.28, -0.5, 0.0, 0.1], vec![0.5f32, -3.0, 1.0, -0.2, 0.7, -0.9]);
        let got = to_vec(
            motion
                .tensors(&device)
                .step(matrix(q.iter().map(|&v| v as f32).collect(), 2, 3, &device), matrix(a.clone(), 2, 3, &device)),
        );
        let mut plain = q.clone();
        motion.step(&mut plain[..3], &a[..3]);
        motion.step(&mut plain[3..], &a[3..]);
        for (g, p) in got.iter().zip(&plain) {
            assert!((f64::from(*g) - p).abs() < 1e-6, "{got:?} vs {plain:?}");
        }
    }
}
