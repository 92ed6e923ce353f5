//! What the IK experts of the arm tasks share: the walk of the effector over an annular sector of
//! the plane (segments of one direction that mix radial and tangential motion and reflect at the
//! border), the checks of its settings, and the teacher's dataset of its rollouts. Each task
//! turns the walk's plane velocity into joint speeds with its own arm's IK.

use tsl_envs::{Dataset, DatasetMeta};
use tsl_rng::Rng;

use crate::settings::ArmBody;

/// The region an expert walks over: radii (in the arm's length unit) and polar angles (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sector {
    pub inner_radius: f64,
    pub outer_radius: f64,
    pub angle_min: f64,
    pub angle_max: f64,
}

/// The walk's segments: how long one direction is kept (`segment_steps`, drawn uniformly in the
/// range) and the share of segments that move purely along or between the arcs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentWalk {
    pub segment_steps: [usize; 2],
    pub pure_fraction: f64,
}

/// Checks the settings every sector expert has.
pub fn validate_walk(walk: SegmentWalk, trajectories: usize, steps_per_trajectory: usize) -> Result<(), String> {
    if trajectories == 0 || steps_per_trajectory == 0 {
        return Err("trajectories and steps_per_trajectory must be at least 1".into());
    }
    if walk.segment_steps[0] == 0 || walk.segment_steps[0] > walk.segment_steps[1] {
        return Err("segment_steps must be [min, max] with 1 <= min <= max".into());
    }
    if !(0.0..=1.0).contains(&walk.pure_fraction) {
        return Err("pure_fraction must lie in [0, 1]".into());
    }
    Ok(())
}

/// Declares a sector expert's settings struct: the walk's keys every arm task has (`speed` in
/// `$unit`, `trajectories`, `steps_per_trajectory`, `segment_steps`, `pure_fraction`,
/// `damping`, in this order, which is part of the config hash), then the task's own fields. It
/// also gives the struct `walk()` and `validate_walk_keys()`; the calling crate depends on
/// `serde`. A macro for the reason
/// [`impl_arm_settings`](crate::impl_arm_settings) gives.
#[macro_export]
macro_rules! ik_expert_settings {
    (
        $(#[$meta:meta])*
        pub struct $name:ident (speed in $unit:literal) {
            $($(#[$field_meta:meta])* pub $field:ident: $ty:ty,)*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, ::serde::Serialize, ::serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            #[doc = concat!("Effector speed in the plane, ", $unit, ".")]
            pub speed: f64,
            /// How many trajectories the expert walks.
            pub trajectories: usize,
            pub steps_per_trajectory: usize,
            /// A motion keeps its direction for this many steps (drawn uniformly in the range)
            /// unless it meets the region's border, where it reflects.
            pub segment_steps: [usize; 2],
            /// Share of segments that move purely along or between the arcs; the rest mix the two
            /// at a uniformly drawn angle.
            pub pure_fraction: f64,
            /// Damping of the resolved-rate IK.
            pub damping: f64,
            $($(#[$field_meta])* pub $field: $ty,)*
        }

        impl $name {
            /// The walk these settings describe.
            pub fn walk(&self) -> $crate::expert_walk::SegmentWalk {
                $crate::expert_walk::SegmentWalk { segment_steps: self.segment_steps, pure_fraction: self.pure_fraction }
            }

            /// The checks of the walk's keys; a task's `validate` adds its own.
            pub fn validate_walk_keys(&self) -> Result<(), String> {
                if !(self.speed > 0.0 && self.speed.is_finite()) {
                    return Err(concat!("speed must be a positive number of ", $unit).into());
                }
                $crate::expert_walk::validate_walk(self.walk(), self.trajectories, self.steps_per_trajectory)
            }
        }
    };
}

/// Where a walk is: its direction, as an angle in the effector's (radial, tangential) frame, and
/// the steps left in its segment.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WalkState {
    pub direction: f64,
    pub left: usize,
}

impl SegmentWalk {
    /// A new segment's direction: a multiple of 90 degrees for `pure_fraction` of them, else any.
    pub fn draw_direction(&self, rng: &mut Rng) -> f64 {
        if rng.next_f64() < self.pure_fraction {
            rng.below(4) as f64 * std::f64::consts::FRAC_PI_2
        } else {
            rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
        }
    }

    /// The plane velocity of one step from effector point `p` at `speed` (length unit per s) over
    /// `dt` s: a new segment starts when the last one ended, and the direction reflects where
    /// the step would leave `sector` (its radial part at the arcs, its tangential part at the
    /// ends).
    pub fn velocity(
        &self,
        state: &mut WalkState,
        sector: &Sector,
        (p, speed, dt): ([f64; 2], f64, f64),
        rng: &mut Rng,
    ) -> [f64; 2] {
        if state.left == 0 {
            state.direction = self.draw_direction(rng);
            state.left = self.segment_steps[0] + rng.below(self.segment_steps[1] - self.segment_steps[0] + 1);
        }
        state.left -= 1;
        let (r, a) = (p[0].hypot(p[1]), p[1].atan2(p[0]));
        let step = speed * dt;
        let (mut radial, mut tangential) = (state.direction.cos(), state.direction.sin());
        let next_r = r + step * radial;
        if (next_r > sector.outer_radius && radial > 0.0) || (next_r < sector.inner_radius && radial < 0.0) {
            radial = -radial;
        }
        let next_a = a + step * tangential / r;
        if (next_a > sector.angle_max && tangential > 0.0) || (next_a < sector.angle_min && tangential < 0.0) {
            tangential = -tangential;
        }
        state.direction = tangential.atan2(radial);
        let (ur, ut) = ([p[0] / r, p[1] / r], [-p[1] / r, p[0] / r]);
        [speed * (radial * ur[0] + tangential * ut[0]), speed * (radial * ur[1] + tangential * ut[1])]
    }
}

/// What an expert's dataset is of: the task's name, the arm, its control period (s), the seed of
/// its rollouts and the config's hash.
pub struct ExpertRun<'a, A> {
    pub task: &'a str,
    pub arm: &'a A,
    pub dt: f64,
    pub seed: u64,
    pub config_hash: &'a str,
}

/// The expert dataset: `trajectories` rollouts of `steps_per_trajectory` steps, the t-th drawn
/// from the t-th fork of the seed's stream; `rollout` gives one's states and actions, row-major.
pub fn expert_dataset<A: ArmBody, E>(
    run: ExpertRun<'_, A>,
    (trajectories, steps_per_trajectory): (usize, usize),
    mut rollout: impl FnMut(&mut Rng) -> Result<(Vec<f64>, Vec<f64>), E>,
) -> Result<Dataset, E> {
    let root = Rng::seed_from(run.seed);
    let (mut states, mut actions) = (Vec::new(), Vec::new());
    for t in 0..trajectories {
        let (s, a) = rollout(&mut root.fork(t as u64))?;
        states.extend(s.into_iter().map(|v| v as f32));
        actions.extend(a.into_iter().map(|v| v as f32));
    }
    let meta = DatasetMeta {
        task: run.task.into(),
        robot: run.arm.name().to_string(),
        links: run.arm.body(),
        dt: run.dt,
        seed: run.seed,
        trajectories,
        steps_per_trajectory,
        state_dim: run.arm.dof(),
        action_dim: run.arm.dof(),
        config_hash: run.config_hash.to_string(),
        segments: Vec::new(),
        segment_labels: Vec::new(),
    };
    Ok(Dataset { meta, states, actions })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point walked at the walk's velocities stays in the sector (each step reflects before it
    /// would leave), moves at `speed`, and mixes radial and tangential motion.
    #[test]
    fn the_walk_reflects_at_the_sectors_border_and_keeps_its_speed() {
        let sector = Sector { inner_radius: 0.5, outer_radius: 0.8, angle_min: 0.0, angle_max: 1.5 };
        let walk = SegmentWalk { segment_steps: [10, 40], pure_fraction: 0.5 };
        let (speed, dt) = (0.3, 0.05);
        let mut rng = Rng::seed_from(3);
        let (mut radial, mut tangential) = (0.0f64, 0.0f64);
        for start in 0..20 {
            let angle = 0.07 * start as f64 + 0.05;
            let mut p = [0.65 * angle.cos(), 0.65 * angle.sin()];
            let mut state = WalkState::default();
            for _ in 0..400 {
                let v = walk.velocity(&mut state, &sector, (p, speed, dt), &mut rng);
                assert!((v[0].hypot(v[1]) - speed).abs() < 1e-12, "speed {v:?}");
                let r = p[0].hypot(p[1]);
                radial += ((v[0] * p[0] + v[1] * p[1]) / r).abs();
                tangential += ((v[1] * p[0] - v[0] * p[1]) / r).abs();
                p = [p[0] + dt * v[0], p[1] + dt * v[1]];
                let (r, a) = (p[0].hypot(p[1]), p[1].atan2(p[0]));
                // One step may overshoot a border by its curvature only, far below a step.
                let slack = 1e-3;
                assert!((sector.inner_radius - slack..=sector.outer_radius + slack).contains(&r), "r {r}");
                assert!((sector.angle_min - slack..=sector.angle_max + slack).contains(&a), "angle {a}");
            }
        }
        assert!(radial > 0.2 * tangential && tangential > 0.2 * radial, "radial {radial}, tangential {tangential}");
    }

    #[test]
    fn a_walk_with_empty_segments_or_a_share_outside_0_1_is_refused() {
        let walk = |segment_steps, pure_fraction| SegmentWalk { segment_steps, pure_fraction };
        assert!(validate_walk(walk([10, 40], 0.5), 1, 1).is_ok());
        assert!(validate_walk(walk([0, 40], 0.5), 1, 1).unwrap_err().contains("segment_steps"));
        assert!(validate_walk(walk([41, 40], 0.5), 1, 1).unwrap_err().contains("segment_steps"));
        assert!(validate_walk(walk([10, 40], 1.5), 1, 1).unwrap_err().contains("pure_fraction"));
        assert!(validate_walk(walk([10, 40], 0.5), 0, 1).unwrap_err().contains("trajectories"));
    }
}
