//! The Circle task (Sect. 5.1 of the paper, Fig. 5): the effector moves along and between two
//! quarter circles of different radii centred on the base.
//!
//! The expert is inverse kinematics: from a start sampled in the region it commands an effector
//! velocity that mixes radial motion (between the circles) and tangential motion (along them),
//! turns it into joint speeds with resolved-rate IK (whose null-space posture term keeps a
//! redundant arm's posture consistent), and integrates s' = s + dt * a. State = joint angles,
//! action = joint speeds.

use serde::{Deserialize, Serialize};
use tsl_arm_task::expert_walk::{ExpertRun, Sector, WalkState, expert_dataset};
use tsl_assist::Window;
use tsl_envs::{Arm, ArmError, Dataset};
use tsl_planar_task::PlanarRegion;
use tsl_report::Arc;
use tsl_rng::Rng;

/// The task region and motion; lengths are fractions of the arm's total length L.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleTask {
    pub inner_radius: f64,
    pub outer_radius: f64,
    /// Angular extent of the quarter circles (radians).
    pub angle_min: f64,
    pub angle_max: f64,
    /// Control period (s).
    pub dt: f64,
}

impl CircleTask {
    /// The paper's setting: radii 0.5 L and 0.8 L, angle 0 to pi/2, dt 0.05 s.
    pub fn paper() -> Self {
        Self { inner_radius: 0.5, outer_radius: 0.8, angle_min: 0.0, angle_max: std::f64::consts::FRAC_PI_2, dt: 0.05 }
    }
}

impl PlanarRegion for CircleTask {
    const NAME: &'static str = "circle";
    const TITLE: &'static str = "Circle";

    /// A description of the first thing wrong, naming the field.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    fn validate(&self) -> Result<(), String> {
        if !(self.inner_radius > 0.0 && self.inner_radius < self.outer_radius && self.outer_radius < 1.0) {
            return Err("inner_radius and outer_radius must satisfy 0 < inner_radius < outer_radius < 1".into());
        }
        if !(self.angle_min < self.angle_max) {
            return Err("angle_min must be below angle_max".into());
        }
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return Err("dt must be a positive number of seconds".into());
        }
        Ok(())
    }

    /// The radius half-way between the circles, in units of L: where rest postures should reach.
    fn middle_radius(&self) -> f64 {
        0.5 * (self.inner_radius + self.outer_radius)
    }

    /// A point drawn uniformly (by area) in the region between the circles, for an arm of length `l`.
    fn sample_point(&self, l: f64, rng: &mut Rng) -> [f64; 2] {
        let (r1, r2) = (self.inner_radius * l, self.outer_radius * l);
        let r = rng.uniform(r1 * r1, r2 * r2).sqrt();
        let a = rng.uniform(self.angle_min, self.angle_max);
        [r * a.cos(), r * a.sin()]
    }

    /// Whether `p` lies in the region (boundary included), for an arm of length `l`.
    fn contains(&self, p: [f64; 2], l: f64) -> bool {
        let (r, a) = (p[0].hypot(p[1]), p[1].atan2(p[0]));
        (self.inner_radius * l..=self.outer_radius * l).contains(&r) && (self.angle_min..=self.angle_max).contains(&a)
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    /// The two arcs and the two radial edges.
    fn outline(&self) -> Vec<Vec<[f64; 2]>> {
        let arc = |radius: f64| -> Vec<[f64; 2]> {
            (0..=48)
                .map(|i| {
                    let a = self.angle_min + (self.angle_max - self.angle_min) * f64::from(i) / 48.0;
                    [radius * a.cos(), radius * a.sin()]
                })
                .collect()
        };
        let mut lines = vec![arc(self.inner_radius), arc(self.outer_radius)];
        for a in [self.angle_min, self.angle_max] {
            let (c, s) = (a.cos(), a.sin());
            lines.push(vec![
                [self.inner_radius * c, self.inner_radius * s],
                [self.outer_radius * c, self.outer_radius * s],
            ]);
        }
        lines
    }

    /// The two circles.
    fn arcs(&self, l: f64) -> Vec<Arc> {
        [self.inner_radius, self.outer_radius]
            .iter()
            .map(|r| Arc { centre: [0.0, 0.0], radius: r * l, from: self.angle_min, to: self.angle_max })
            .collect()
    }

    fn window(&self) -> Window {
        Window::Centred { centre: [0.45, 0.4], height: 1.25 }
    }
}

tsl_arm_task::ik_expert_settings! {
    /// The IK expert's settings (0.3 L/s at dt 0.05 s moves 0.15 L in 10 actions).
    pub struct CircleExpert (speed in "L/s") {}
}

impl Default for CircleExpert {
    fn default() -> Self {
        Self {
            speed: 0.3,
            trajectories: 400,
            steps_per_trajectory: 128,
            segment_steps: [10, 40],
            pure_fraction: 0.5,
            damping: 1e-3,
        }
    }
}

impl CircleExpert {
    pub fn validate(&self) -> Result<(), String> {
        self.validate_walk_keys()
    }

    /// One trajectory: states (joint angles) and actions (joint speeds), row-major.
    pub fn rollout(&self, task: &CircleTask, arm: &Arm, rng: &mut Rng) -> Result<(Vec<f64>, Vec<f64>), ArmError> {
        let l = arm.total_length();
        let sector = Sector {
            inner_radius: task.inner_radius * l,
            outer_radius: task.outer_radius * l,
            angle_min: task.angle_min,
            angle_max: task.angle_max,
        };
        let mut q = task.sample_start(arm, rng)?;
        let mut states = Vec::with_capacity(self.steps_per_trajectory * arm.dof());
        let mut actions = Vec::with_capacity(states.capacity());
        let walk = self.walk();
        // A first direction is drawn and replaced by the first segment's: the teacher's datasets
        // were drawn with it, so it stays.
        let mut state = WalkState { direction: walk.draw_direction(rng), left: 0 };
        for _ in 0..self.steps_per_trajectory {
            let v = walk.velocity(&mut state, &sector, (arm.chain.effector(&q), self.speed * l, task.dt), rng);
            let qdot = arm.chain.joint_velocity(&q, &v, Some(&arm.posture), self.damping);
            states.extend_from_slice(&q);
            actions.extend_from_slice(&qdot);
            for (qi, vi) in q.iter_mut().zip(&qdot) {
                *qi += task.dt * vi;
            }
        }
        Ok((states, actions))
    }

    /// The expert dataset of `arm` on `task`: `trajectories` rollouts from seed `seed`.
    pub fn dataset(&self, task: &CircleTask, arm: &Arm, seed: u64, config_hash: &str) -> Result<Dataset, ArmError> {
        let run = ExpertRun { task: "circle", arm, dt: task.dt, seed, config_hash };
        expert_dataset(run, (self.trajectories, self.steps_per_trajectory), |rng| self.rollout(task, arm, rng))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn teacher() -> Arm {
        Arm::new("5r", vec![0.2; 5], None, CircleTask::paper().middle_radius(), 1.0).unwrap()
    }

    #[test]
    fn sampled_points_fill_the_region() {
        let task = CircleTask::paper();
        let mut rng = Rng::seed_from(1);
        let pts: Vec<_> = (0..2000).map(|_| task.sample_point(1.0, &mut rng)).collect();
        for p in &pts {
            let r = p[0].hypot(p[1]);
            assert!((0.5..=0.8).contains(&r) && p[0] >= 0.0 && p[1] >= 0.0);
            assert!(task.contains(*p, 1.0));
        }
        // Outside: too close, too far, below the x axis, beyond the angle; scaled with L.
        for p in [[0.3, 0.3], [0.7, 0.7], [0.6, -0.05], [-0.05, 0.6]] {
            assert!(!task.contains(p, 1.0), "{p:?}");
        }
        assert!(task.contains([1.3, 0.0], 2.0) && !task.contains([1.3, 0.0], 1.0));
        // Area-uniform: the outer half of the annulus by area holds about half the points.
        let r_mid = ((0.25f64 + 0.64) / 2.0).sqrt();
        let outer = pts.iter().filter(|p| p[0].hypot(p[1]) > r_mid).count();
        assert!((900..1100).contains(&outer), "{outer}");
    }

    #[test]
    fn expert_moves_at_the_commanded_speed_and_stays_near_the_region() {
        let task = CircleTask::paper();
        let expert = CircleExpert { trajectories: 1, steps_per_trajectory: 200, ..Default::default() };
        let arm = teacher();
        let (states, actions) = expert.rollout(&task, &arm, &mut Rng::seed_from(2)).unwrap();
        let n = arm.dof();
        let mut travelled = 0.0;
        for t in 0..199 {
            let e0 = arm.chain.effector(&states[t * n..(t + 1) * n]);
            let e1 = arm.chain.effector(&states[(t + 1) * n..(t + 2) * n]);
            travelled += (e1[0] - e0[0]).hypot(e1[1] - e0[1]);
            let r = e1[0].hypot(e1[1]);
            assert!((0.48..=0.82).contains(&r), "left the region: r = {r}");
            // The next state is the Euler step of the recorded action.
            for j in 0..n {
                let expected = states[t * n + j] + task.dt * actions[t * n + j];
                assert!((states[(t + 1) * n + j] - expected).abs() < 1e-12);
            }
        }
        let mean_step = travelled / 199.0;
        assert!((mean_step - 0.015).abs() < 0.0015, "mean step {mean_step} L, expected 0.3 L/s * 0.05 s");
    }

    #[test]
    fn datasets_are_reproducible_from_the_seed() {
        let task = CircleTask::paper();
        let expert = CircleExpert { trajectories: 3, steps_per_trajectory: 20, ..Default::default() };
        let a = expert.dataset(&task, &teacher(), 9, "h").unwrap();
        let b = expert.dataset(&task, &teacher(), 9, "h").unwrap();
        let c = expert.dataset(&task, &teacher(), 10, "h").unwrap();
        assert_eq!(a.states, b.states);
        assert_eq!(a.actions, b.actions);
        assert_ne!(a.states, c.states);
        assert_eq!(a.len(), 60);
    }
}
