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
use tsl_arm_task::expert_walk::{ExpertRun, Sector, WalkState, expert_dataset};
use tsl_envs::Dataset;
use tsl_rng::Rng;
use tsl_transfer::JointStep;

use crate::arm::SpatialArm;
use crate::limits::{CountedMotion, LimitCounter};
use crate::region::TableRegion;

tsl_arm_task::ik_expert_settings! {
    /// The resolved-rate IK expert's settings.
    pub struct TableExpert (speed in "m/s") {
        /// Null-space pull towards the ready posture, 1/s.
        pub posture_gain: f64,
        /// Proportional correction of the height and the orientation, 1/s.
        pub hold_gain: f64,
        /// The largest share of a joint's velocity limit the expert commands.
        pub speed_margin: f64,
    }
}

impl TableExpert {
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    pub fn validate(&self) -> Result<(), String> {
        self.validate_walk_keys()?;
        if !(self.speed_margin > 0.0 && self.speed_margin <= 1.0) {
            return Err("speed_margin must lie in (0, 1]".into());
        }
        let gains = [self.damping, self.posture_gain, self.hold_gain];
        if !gains.iter().all(|g| *g >= 0.0 && g.is_finite()) {
            return Err("damping, posture_gain and hold_gain must be numbers >= 0".into());
        }
        Ok(())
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
        let (walk, mut state) = (self.walk(), WalkState::default());
        let sector = Sector {
            inner_radius: region.inner_radius,
            outer_radius: region.outer_radius,
            angle_min: region.angle_min_deg.to_radians(),
            angle_max: region.angle_max_deg.to_radians(),
        };
        let motion = CountedMotion { motion: &arm.motion, counter };
        for _ in 0..steps {
            let pose = arm.pose(&q);
            let v =
                walk.velocity(&mut state, &sector, ([pose.position[0], pose.position[1]], self.speed, region.dt), rng);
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
        let counter = LimitCounter::default();
        let run = ExpertRun { task: "tabletop", arm, dt: region.dt, seed, config_hash };
        let rollout = |rng: &mut Rng| self.rollout(region, arm, rng, &counter);
        let data = expert_dataset(run, (self.trajectories, self.steps_per_trajectory), rollout)?;
        Ok((data, counter.counts()))
    }
}
