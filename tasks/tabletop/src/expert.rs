//! The IK expert of the tabletop task: resolved-rate control of the teacher arm within its
//! limits, which writes the teacher's dataset.
//!
//! From a start drawn in the region (IK from the ready posture onto the pointing-down pose), it
//! commands a gripper velocity in the table's plane that mixes radial motion (between the arcs)
//! and tangential motion (along them), reflecting at the region's border, as Circle's expert
//! does; a proportional term holds the height and the orientation, and the null-space term pulls
//! the arm towards its ready posture. The joint speeds are scaled down together so that none
//! exceeds `speed_margin` of its velocity limit, and the arm steps by its [`ArmMotion`] (which
//! stops a joint at its position limit; the expert's record counts such steps). State = joint
//! angles, action = joint speeds over their velocity limits.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_envs::{Dataset, DatasetMeta};
use tsl_rng::Rng;
use tsl_transfer::JointStep;

use crate::arm::SpatialArm;
use crate::limits::{CountedMotion, LimitCounter};
use crate::region::TableRegion;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableExpert {
    /// Gripper speed in the plane, m/s.
    pub speed: f64,
    pub trajectories: usize,
    pub steps_per_trajectory: usize,
    /// A motion keeps its direction for this many steps (drawn in the range) unless it meets the
    /// border, where it reflects.
    pub segment_steps: [usize; 2],
    /// Share of segments that move purely along or between the arcs.
    pub pure_fraction: f64,
    /// Damping of the resolved-rate IK.
    pub damping: f64,
    /// Null-space pull towards the ready posture, 1/s.
    pub posture_gain: f64,
    /// Proportional correction of the height and the orientation, 1/s.
    pub hold_gain: f64,
    /// The largest share of a joint's velocity limit the expert commands.
    pub speed_margin: f64,
}

impl TableExpert {
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    pub fn validate(&self) -> Result<(), String> {
        if !(self.speed > 0.0 && self.speed.is_finite()) {
            return Err("speed must be a positive number of m/s".into());
        }
        if self.trajectories == 0 || self.steps_per_trajectory == 0 {
            return Err("trajectories and steps_per_trajectory must be at least 1".into());
        }
        if self.segment_steps[0] == 0 || self.segment_steps[0] > self.segment_steps[1] {
            return Err("segment_steps must be [min, max] with 1 <= min <= max".into());
        }
        if !(0.0..=1.0).contains(&self.pure_fraction) || !(self.speed_margin > 0.0 && self.speed_margin <= 1.0) {
            return Err("pure_fraction must lie in [0, 1] and speed_margin in (0, 1]".into());
        }
        let gains = [self.damping, self.posture_gain, self.hold_gain];
        if !gains.iter().all(|g| *g >= 0.0 && g.is_finite()) {
            return Err("damping, posture_gain and hold_gain must be numbers >= 0".into());
        }
        Ok(())
    }

    fn draw_direction(&self, rng: &mut Rng) -> f64 {
        if rng.next_f64() < self.pure_fraction {
            rng.below(4) as f64 * std::f64::consts::FRAC_PI_2
        } else {
            rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
        }
    }

    /// A start in the region: IK from the ready posture onto a drawn point (up to 20 draws).
    pub fn start(region: &TableRegion, arm: &SpatialArm, rng: &mut Rng) -> Result<Vec<f64>> {
        for _ in 0..20 {
            let placed = arm.place_near_ready(&region.target(region.sample_point(rng)));
            if placed.converged {
                return Ok(placed.q);
            }
        }
        bail!("arm `{}`: IK from its ready posture missed 20 points of the region in a row", arm.name)
    }

    /// The gripper velocity of one step at position `p`: the segment's direction in the plane,
    /// reflected at the border (the direction is updated).
    fn plane_velocity(&self, region: &TableRegion, p: [f64; 3], direction: &mut f64) -> [f64; 2] {
        let (r, a) = (p[0].hypot(p[1]), p[1].atan2(p[0]));
        let step = self.speed * region.dt;
        let (mut radial, mut tangential) = (direction.cos(), direction.sin());
        let next_r = r + step * radial;
        if (next_r > region.outer_radius && radial > 0.0) || (next_r < region.inner_radius && radial < 0.0) {
            radial = -radial;
        }
        let next_a = a + step * tangential / r;
        let (a0, a1) = (region.angle_min_deg.to_radians(), region.angle_max_deg.to_radians());
        if (next_a > a1 && tangential > 0.0) || (next_a < a0 && tangential < 0.0) {
            tangential = -tangential;
        }
        *direction = tangential.atan2(radial);
        let (ur, ut) = ([p[0] / r, p[1] / r], [-p[1] / r, p[0] / r]);
        [self.speed * (radial * ur[0] + tangential * ut[0]), self.speed * (radial * ur[1] + tangential * ut[1])]
    }

    /// One trajectory: states (joint angles) and actions, row-major.
    pub fn rollout(
        &self,
        region: &TableRegion,
        arm: &SpatialArm,
        rng: &mut Rng,
        counter: &LimitCounter,
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let mut q = Self::start(region, arm, rng)?;
        let (n, steps) = (arm.dof(), self.steps_per_trajectory);
        let (mut states, mut actions) = (Vec::with_capacity(steps * n), Vec::with_capacity(steps * n));
        let (mut direction, mut left) = (0.0, 0);
        let motion = CountedMotion { motion: &arm.motion, counter };
        for _ in 0..steps {
            if left == 0 {
                direction = self.draw_direction(rng);
                left = self.segment_steps[0] + rng.below(self.segment_steps[1] - self.segment_steps[0] + 1);
            }
            left -= 1;
            let pose = arm.pose(&q);
            let v = self.plane_velocity(region, pose.position, &mut direction);
            let w = pose.rotation_error_to(&region.target(pose.position));
            let g = self.hold_gain;
            let twist = [v[0], v[1], g * (region.z() - pose.position[2]), g * w[0], g * w[1], g * w[2]];
            let qdot = arm.chain.joint_velocity(&q, twist, Some((&arm.ready, self.posture_gain)), self.damping)?;
            let mut action = arm.motion.action_of(&qdot);
            let peak = action.iter().fold(0.0f64, |m, a| m.max(a.abs())) / self.speed_margin;
            if peak > 1.0 {
                action.iter_mut().for_each(|a| *a /= peak);
            }
            let action: Vec<f32> = action.into_iter().map(|a| a as f32).collect();
            states.extend_from_slice(&q);
            actions.extend(action.iter().map(|&a| f64::from(a)));
            motion.step(&mut q, &action);
        }
        Ok((states, actions))
    }

    /// The expert dataset of `arm`: `trajectories` rollouts from seed `seed`, and the limit
    /// events (velocity, position) of its steps.
    pub fn dataset(
        &self,
        region: &TableRegion,
        arm: &SpatialArm,
        seed: u64,
        config_hash: &str,
    ) -> Result<(Dataset, (usize, usize))> {
        let root = Rng::seed_from(seed);
        let counter = LimitCounter::default();
        let (mut states, mut actions) = (Vec::new(), Vec::new());
        for t in 0..self.trajectories {
            let (s, a) = self.rollout(region, arm, &mut root.fork(t as u64), &counter)?;
            states.extend(s.into_iter().map(|v| v as f32));
            actions.extend(a.into_iter().map(|v| v as f32));
        }
        let meta = DatasetMeta {
            task: "tabletop".into(),
            robot: arm.name.clone(),
            links: arm.body(),
            dt: region.dt,
            seed,
            trajectories: self.trajectories,
            steps_per_trajectory: self.steps_per_trajectory,
            state_dim: arm.dof(),
            action_dim: arm.dof(),
            config_hash: config_hash.to_string(),
            segments: Vec::new(),
            segment_labels: Vec::new(),
        };
        Ok((Dataset { meta, states, actions }, counter.counts()))
    }
}
