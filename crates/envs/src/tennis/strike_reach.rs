//! Whether another arm could make a recorded strike: touch the ball where and as a bat touched it.
//!
//! The bat's impulse is along the contact normal alone (no friction, see `physics.rs`), so a
//! ball leaves a strike with the same velocity from every bat whose surface touches it at the
//! strike's point with the strike's outward normal, that point moving along the normal at the
//! strike's speed ([`BatStrike`]). An arm may do so with any point of its bat's face and either
//! way along the face's line; a strike on a round end may be met by the face or by either of the
//! arm's own ends. Its links before the bat must reach the bat's inner end, and the normal speed
//! must lie within what its joint-speed limit gives at that point: sum over joints of
//! |n . (e_z x r_i)| times the limit, r_i from joint i to the point.
//!
//! The search puts the contact at `ALONG_STEPS` places along the bat (and the ends at
//! `4 ANGLE_STEPS` bat angles); links before the last two before the bat take `ANGLE_STEPS`
//! absolute angles each (a grid: a redundant arm's answer is a lower bound), the last two both
//! elbows exactly.

use std::f64::consts::PI;

use super::BatStrike;

const ALONG_STEPS: usize = 33;
const ANGLE_STEPS: usize = 36;

/// What an arm can do of one strike.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StrikeReach {
    /// Some posture puts the arm's bat surface at the strike's point with its normal.
    pub pose: bool,
    /// One of those also moves that point along the normal at the strike's speed.
    pub speed: bool,
}

/// Whether the arm of `links` (its last link the bat, at least two links before it), joints
/// limited to `max_joint_speed` rad/s, can make `strike`.
///
/// # Panics
/// With fewer than three links.
pub fn strike_reach(links: &[f64], max_joint_speed: f64, strike: &BatStrike) -> StrikeReach {
    assert!(links.len() >= 3, "strike_reach needs at least two links before the bat, got {links:?}");
    let (&bat, before) = links.split_last().expect("checked above");
    let (n, p) = (strike.normal, strike.point);
    let mut reach = StrikeReach { pose: false, speed: false };
    for (wrist, dir, along) in placements(bat, strike) {
        for joints in reaching_postures(before, wrist) {
            reach.pose = true;
            let point = [wrist[0] + along * dir[0], wrist[1] + along * dir[1]];
            debug_assert!((point[0] - p[0]).hypot(point[1] - p[1]) < 1e-9);
            if strike.normal_speed.abs() <= normal_speed_capacity(&joints, wrist, point, n) * max_joint_speed {
                reach.speed = true;
                return reach;
            }
        }
    }
    reach
}

/// Bat placements that touch the strike's point with its normal: (the bat's inner end, its unit
/// direction, the contact's distance from the inner end).
fn placements(bat: f64, strike: &BatStrike) -> Vec<([f64; 2], [f64; 2], f64)> {
    let (n, p) = (strike.normal, strike.point);
    let mut placements = vec![];
    // The face's line through the point, across the normal, either way along it.
    for dir in [[-n[1], n[0]], [n[1], -n[0]]] {
        for k in 0..ALONG_STEPS {
            let s = bat * k as f64 / (ALONG_STEPS - 1) as f64;
            placements.push(([p[0] - s * dir[0], p[1] - s * dir[1]], dir, s));
        }
    }
    if !strike.on_face {
        // A round end at the point: the tip with the ball beyond it along the bat, or the inner
        // end with the ball behind it.
        for k in 0..4 * ANGLE_STEPS {
            let a = 2.0 * PI * k as f64 / (4 * ANGLE_STEPS) as f64;
            let dir = [a.cos(), a.sin()];
            let along_normal = dir[0] * n[0] + dir[1] * n[1];
            if along_normal >= 0.0 {
                placements.push(([p[0] - bat * dir[0], p[1] - bat * dir[1]], dir, bat));
            }
            if along_normal <= 0.0 {
                placements.push((p, dir, 0.0));
            }
        }
    }
    placements
}

/// The point's speed along `n` per rad/s of every joint at full speed in its best direction:
/// sum over the joints (`joints` from the base, then the bat's inner end `wrist`) of
/// |n . (e_z x (point - joint))|.
fn normal_speed_capacity(joints: &[[f64; 2]], wrist: [f64; 2], point: [f64; 2], n: [f64; 2]) -> f64 {
    joints
        .iter()
        .chain([&wrist])
        .map(|j| {
            let r = [point[0] - j[0], point[1] - j[1]];
            (-n[0] * r[1] + n[1] * r[0]).abs()
        })
        .sum()
}

/// Joint positions (the base first, the end's joint not included) of postures of `links` (at
/// least two) that put their end at `target`: the links before the last two on a grid of
/// absolute angles, both elbows of the last two.
fn reaching_postures(links: &[f64], target: [f64; 2]) -> Vec<Vec<[f64; 2]>> {
    let free = links.len() - 2;
    let (l1, l2) = (links[free], links[free + 1]);
    let mut postures = vec![];
    for combo in 0..ANGLE_STEPS.pow(free as u32) {
        let (mut joints, mut at, mut c) = (vec![[0.0, 0.0]], [0.0, 0.0], combo);
        for &l in &links[..free] {
            let a = 2.0 * PI * (c % ANGLE_STEPS) as f64 / ANGLE_STEPS as f64;
            c /= ANGLE_STEPS;
            at = [at[0] + l * a.cos(), at[1] + l * a.sin()];
            joints.push(at);
        }
        let d = [target[0] - at[0], target[1] - at[1]];
        let r = d[0].hypot(d[1]);
        if r > l1 + l2 || r < (l1 - l2).abs() {
            continue;
        }
        let (base, inner) = (d[1].atan2(d[0]), ((l1 * l1 + r * r - l2 * l2) / (2.0 * l1 * r)).clamp(-1.0, 1.0).acos());
        for a in [base + inner, base - inner] {
            let mut posture = joints.clone();
            posture.push([at[0] + l1 * a.cos(), at[1] + l1 * a.sin()]);
            postures.push(posture);
        }
    }
    postures
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tennis::{TennisConfig, TennisEnv, TennisState};
    use crate::{StepOutput, VecEnv};
    use tsl_kinematics::PlanarChain;

    /// A 3R bat swinging into a ball, gravity off: the strike the environment records.
    fn swing(links: Vec<f64>, q: Vec<f64>, speeds: [f32; 3], ball: [f64; 2]) -> BatStrike {
        let cfg = TennisConfig { gravity: 0.0, start_posture: q.clone(), ..TennisConfig::default() };
        let mut env = TennisEnv::new(PlanarChain::new(links).unwrap(), cfg, 1).unwrap();
        let state = TennisState { q, ball, ball_velocity: [0.0, 0.0], target: 1.0, steps: 0, bounces: 0 };
        env.set_state(0, &state);
        let mut out = StepOutput::new(1, env.obs_dim());
        for _ in 0..20 {
            env.step(&speeds, &mut out);
            if let Some(strike) = env.info()[0].bat_strike {
                return strike;
            }
        }
        panic!("the bat never reached the ball");
    }

    const LINKS: [f64; 3] = [0.4, 0.3, 0.3];

    /// The arm that made a strike can make it again (the search finds its pose and speed), and
    /// so can an arm of other links that reaches there; one whose links before the bat cannot
    /// reach that far cannot.
    #[test]
    fn the_striking_arm_can_and_a_short_arm_cannot() {
        let strike = swing(LINKS.to_vec(), vec![0.3, -0.4, 0.2], [0.0, 0.0, 1.0], [0.83, 0.25]);
        assert!(strike.on_face, "{strike:?}");
        let yes = StrikeReach { pose: true, speed: true };
        assert_eq!(strike_reach(&LINKS, 5.0, &strike), yes);
        assert_eq!(strike_reach(&[0.35, 0.35, 0.3], 5.0, &strike), yes);
        let r = strike.point[0].hypot(strike.point[1]);
        // Links before the bat of 0.2 in all reach 0.2 from the base; the bat's 0.3 ends 0.5 out.
        assert!(r > 0.55, "the strike should be beyond the short arm's reach: {r}");
        assert_eq!(strike_reach(&[0.1, 0.1, 0.3], 5.0, &strike), StrikeReach { pose: false, speed: false });
    }

    /// A slow arm holds the pose but cannot move the point fast enough; a still bat's strike
    /// needs no speed at all.
    #[test]
    fn the_speed_limit_binds_only_when_the_strike_is_fast() {
        let strike = swing(LINKS.to_vec(), vec![0.3, -0.4, 0.2], [0.0, 0.0, 1.0], [0.83, 0.25]);
        assert!(strike.normal_speed.abs() > 0.5, "{strike:?}");
        assert_eq!(strike_reach(&LINKS, 0.01, &strike), StrikeReach { pose: true, speed: false });
        let still = BatStrike { normal_speed: 0.0, ..strike };
        assert_eq!(strike_reach(&LINKS, 0.0, &still), StrikeReach { pose: true, speed: true });
    }

    /// The capacity is the point's normal speed with every joint at 1 rad/s in its best
    /// direction: checked against finite differences of the forward kinematics.
    #[test]
    fn capacity_matches_finite_differences() {
        let chain = PlanarChain::new(LINKS.to_vec()).unwrap();
        let q = [0.7, -1.1, 0.5];
        let (n, along) = ([0.6, 0.8], 0.17);
        let point_of = |q: &[f64]| chain.point_before_effector(q, LINKS[2] - along);
        let joints = chain.joint_positions(&q);
        let point = point_of(&q);
        let capacity = normal_speed_capacity(&joints[..2], joints[2], point, n);
        let h = 1e-6;
        let mut by_differences = 0.0;
        for i in 0..3 {
            let (mut up, mut down) = (q, q);
            up[i] += h;
            down[i] -= h;
            let (a, b) = (point_of(&up), point_of(&down));
            by_differences += ((a[0] - b[0]) * n[0] + (a[1] - b[1]) * n[1]).abs() / (2.0 * h);
        }
        assert!((capacity - by_differences).abs() < 1e-7, "{capacity} vs {by_differences}");
    }
}
