//! Whether another arm could make a recorded strike: touch the ball where and as a bat touched it.
//!
//! The bat's impulse is along the contact normal alone (no friction, see `physics.rs`), so a
//! ball leaves a strike with the same velocity from every bat whose surface touches it at the
//! strike's point with the strike's outward normal, that point moving along the normal at the
//! strike's speed ([`BatStrike`]). An arm may do so with any point of its bat's face, either way
//! along the face's line, or with either of its bat's round ends, whatever part of the striking
//! bat touched: an end touches with every normal that points away from the bat (the tip's normal
//! has a part along the bat, the inner end's a part against it). Its links before the bat must
//! reach the bat's inner end, and the normal speed must lie within what its joint-speed limit
//! gives at that point: sum over joints of |n . (e_z x r_i)| times the limit, r_i from joint i to
//! the point.
//!
//! Where the pose is concerned the search is complete: besides `ALONG_STEPS` places along the
//! bat (and `4 ANGLE_STEPS` bat angles at an end) it tries both sides of every place where the
//! inner end crosses the edge of the reach of the links before the bat (the annulus
//! `[max(0, 2 l_max - sum), sum]`) or an end's normal turns across the bat, so a strike any
//! posture can touch is found. Links before the last two before the bat take `ANGLE_STEPS`
//! absolute angles each (a grid), the last two both elbows exactly; the speed is tried at every
//! posture found, so for an arm of more than two links before the bat it is a lower bound, and
//! for one of two it is met to within the grid along the bat (checked against a brute-force
//! sampler of the joint space in the tests).

use std::f64::consts::PI;

use super::BatStrike;

const ALONG_STEPS: usize = 129;
const ANGLE_STEPS: usize = 36;
/// How far inside an edge of the reach the search steps (m, rad).
const EDGE_STEP: f64 = 1e-9;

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
    let annulus = reach_annulus(before);
    for (wrist, dir, along) in placements(bat, annulus, strike) {
        // Every inner end in the annulus is some posture's: the pose needs no grid.
        let r = wrist[0].hypot(wrist[1]);
        reach.pose |= r <= annulus[1] + 1e-12 && r >= annulus[0] - 1e-12;
        for joints in reaching_postures(before, wrist) {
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

/// One posture that touches a strike's point with its normal: the joint angles (relative, as
/// the chain's `q`), where the bat touches (the distance from its inner end) and whether with
/// its face.
#[derive(Debug, Clone, PartialEq)]
pub struct StrikePosture {
    pub q: Vec<f64>,
    pub along: f64,
    pub on_face: bool,
}

/// Every posture of the search (see the module doc) that touches `strike` with the arm of
/// `links`, whatever its speed: the retargeter's candidates.
pub fn strike_postures(links: &[f64], strike: &BatStrike) -> Vec<StrikePosture> {
    assert!(links.len() >= 3, "strike_postures needs at least two links before the bat, got {links:?}");
    let (&bat, before) = links.split_last().expect("checked above");
    let mut found = vec![];
    for (wrist, dir, along) in placements(bat, reach_annulus(before), strike) {
        let on_face = (dir[0] * strike.normal[0] + dir[1] * strike.normal[1]).abs() < 1e-9;
        for mut joints in reaching_postures(before, wrist) {
            joints.push(wrist);
            let mut absolute: Vec<f64> =
                joints.windows(2).map(|w| (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0])).collect();
            absolute.push(dir[1].atan2(dir[0]));
            let q = (0..absolute.len()).map(|k| absolute[k] - if k == 0 { 0.0 } else { absolute[k - 1] }).collect();
            found.push(StrikePosture { q, along, on_face });
        }
    }
    found
}

/// The distances from the base that a planar chain of `links` reaches with its end.
fn reach_annulus(links: &[f64]) -> [f64; 2] {
    let sum: f64 = links.iter().sum();
    let longest = links.iter().copied().fold(0.0, f64::max);
    [(2.0 * longest - sum).max(0.0), sum]
}

/// Bat placements that touch the strike's point with its normal: (the bat's inner end, its unit
/// direction, the contact's distance from the inner end). `reach` is the annulus the inner end
/// must lie in: the places where it crosses an edge are tried on both sides.
fn placements(bat: f64, reach: [f64; 2], strike: &BatStrike) -> Vec<([f64; 2], [f64; 2], f64)> {
    let (n, p) = (strike.normal, strike.point);
    let mut placements = vec![];
    // The face's line through the point, across the normal, either way along it: the inner end
    // at p - s dir, whose distance from the base is R where s^2 - 2 s (p . dir) + |p|^2 - R^2 = 0.
    for dir in [[-n[1], n[0]], [n[1], -n[0]]] {
        let pd = p[0] * dir[0] + p[1] * dir[1];
        let mut along: Vec<f64> = (0..ALONG_STEPS).map(|k| bat * k as f64 / (ALONG_STEPS - 1) as f64).collect();
        for r in reach {
            let disc = pd * pd - (p[0] * p[0] + p[1] * p[1]) + r * r;
            if disc >= 0.0 {
                for root in [pd - disc.sqrt(), pd + disc.sqrt()] {
                    along.extend([root - EDGE_STEP, root + EDGE_STEP].into_iter().filter(|s| (0.0..=bat).contains(s)));
                }
            }
        }
        placements.extend(along.into_iter().map(|s| ([p[0] - s * dir[0], p[1] - s * dir[1]], dir, s)));
    }
    // A round end at the point: the tip with the ball beyond it along the bat (dir . n >= 0), or
    // the inner end with the ball behind it (dir . n <= 0). The tip's inner end p - bat u(a) lies
    // R from the base where cos(a - atan2(p)) = (|p|^2 + bat^2 - R^2) / (2 bat |p|); the normal
    // turns across the bat at a = atan2(n) +- pi / 2.
    let mut angles: Vec<f64> = (0..4 * ANGLE_STEPS).map(|k| 2.0 * PI * k as f64 / (4 * ANGLE_STEPS) as f64).collect();
    let (pr, pa, na) = (p[0].hypot(p[1]), p[1].atan2(p[0]), n[1].atan2(n[0]));
    let mut edges = vec![na + PI / 2.0, na - PI / 2.0];
    for r in reach {
        let c = (pr * pr + bat * bat - r * r) / (2.0 * bat * pr);
        if c.abs() <= 1.0 {
            edges.extend([pa + c.acos(), pa - c.acos()]);
        }
    }
    angles.extend(edges.into_iter().flat_map(|a| [a - EDGE_STEP, a + EDGE_STEP]));
    for a in angles {
        let dir = [a.cos(), a.sin()];
        let along_normal = dir[0] * n[0] + dir[1] * n[1];
        if along_normal >= 0.0 {
            placements.push(([p[0] - bat * dir[0], p[1] - bat * dir[1]], dir, bat));
        }
        if along_normal <= 0.0 {
            placements.push((p, dir, 0.0));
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
        // Within rounding of an edge of the reach counts as reached (the search steps 1e-9 in).
        if r > l1 + l2 + 1e-12 || r < (l1 - l2).abs() - 1e-12 {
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
    use crate::env::{TennisConfig, TennisEnv, TennisState};
    use tsl_envs::{StepOutput, VecEnv};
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

    /// The worked case: the 4R's wrist at (0.7, 0), its bat up, a face strike at
    /// (0.7, 0.19) with n = (1, 0). No face placement of the 3R (links 1/3) reaches it, as every
    /// inner end on the face's line lies at least 0.7 from the base, beyond the 3R's 2/3; the 3R's
    /// tip there with its bat along p / |p| needs an inner end only 0.39 out, and returns the
    /// ball as the face did.
    #[test]
    fn a_face_strike_is_made_with_the_tip_where_no_face_reaches() {
        let third = 1.0 / 3.0;
        let strike = BatStrike {
            point: [0.7, 0.19],
            normal: [1.0, 0.0],
            along: 0.19,
            on_face: true,
            normal_speed: 0.5,
            ..BatStrike::default()
        };
        let faces = (0..=100).flat_map(|k| [0.19 - third * k as f64 / 100.0, 0.19 + third * k as f64 / 100.0]);
        assert!(faces.map(|y: f64| 0.7f64.hypot(y)).all(|r| r > 2.0 * third + 0.03));
        let dir = [0.7 / 0.7f64.hypot(0.19), 0.19 / 0.7f64.hypot(0.19)];
        let wrist = [0.7 - third * dir[0], 0.19 - third * dir[1]];
        assert!((wrist[0].hypot(wrist[1]) - 0.392).abs() < 1e-3 && dir[0] > 0.96);
        assert_eq!(strike_reach(&[third; 3], 10.0, &strike), StrikeReach { pose: true, speed: true });
    }

    /// A face strike whose inner ends within reach lie on a stretch of the face's line shorter
    /// than the grid's step, between two of its places: the places where the line crosses the
    /// edge of the reach are tried, so the face placement is found.
    #[test]
    fn a_face_placement_between_the_grid_places_is_found_at_the_edge_of_the_reach() {
        let third = 1.0 / 3.0;
        let step = third / (ALONG_STEPS - 1) as f64;
        // Inner ends (2/3 - 1e-6, y - s): within the 3R's reach 2/3 for |y - s| < 1.15e-3 only,
        // around s = y, half a step from the nearest place.
        let y = 40.5 * step;
        let strike = BatStrike {
            point: [2.0 * third - 1e-6, y],
            normal: [1.0, 0.0],
            along: 0.1,
            on_face: true,
            normal_speed: 0.0,
            ..BatStrike::default()
        };
        let annulus = reach_annulus(&[third; 2]);
        let on_face_within_reach = placements(third, annulus, &strike)
            .into_iter()
            .filter(|(_, dir, _)| (dir[0] * strike.normal[0] + dir[1] * strike.normal[1]).abs() < 1e-12)
            .filter(|(wrist, _, _)| wrist[0].hypot(wrist[1]) <= annulus[1] + 1e-12)
            .count();
        assert!(on_face_within_reach > 0, "no face placement within reach");
        let grid_only =
            (0..ALONG_STEPS).map(|k| y - k as f64 * step).filter(|d| (2.0 * third - 1e-6f64).hypot(*d) <= 2.0 * third);
        assert_eq!(grid_only.count(), 0, "the case should fall between the grid's places");
    }

    /// Strikes that postures drawn at random in an arm's joint space make (any point of the face,
    /// either end with any outward normal, joint speeds anywhere in the box, a third of them near
    /// its corners, where the normal speed is largest): the search finds every one of them.
    #[test]
    fn the_search_finds_every_strike_a_sampler_of_the_joint_space_makes() {
        let mut rng = tsl_rng::Rng::seed_from(11);
        for links in [vec![1.0 / 3.0; 3], LINKS.to_vec()] {
            let chain = PlanarChain::new(links.clone()).unwrap();
            let bat = links[2];
            for i in 0..300 {
                let q: Vec<f64> = (0..3).map(|_| rng.uniform(-PI, PI)).collect();
                let joints = chain.joint_positions(&q);
                let wrist = joints[2];
                let a: f64 = q.iter().sum();
                let dir = [a.cos(), a.sin()];
                let side = if rng.uniform(0.0, 1.0) < 0.5 { 1.0 } else { -1.0 };
                let (along, normal, on_face) = match i % 3 {
                    0 => (rng.uniform(0.0, bat), [-side * dir[1], side * dir[0]], true),
                    end => {
                        let tip = end == 1;
                        let turn = rng.uniform(-PI / 2.0, PI / 2.0) + if tip { 0.0 } else { PI };
                        (if tip { bat } else { 0.0 }, [(a + turn).cos(), (a + turn).sin()], false)
                    }
                };
                let point = [wrist[0] + along * dir[0], wrist[1] + along * dir[1]];
                let limit = 10.0;
                let lever = |j: &[f64; 2]| -normal[0] * (point[1] - j[1]) + normal[1] * (point[0] - j[0]);
                // At a corner of the box the normal speed is the posture's capacity: taken 0.5 %
                // under it, the grid along the bat must still find it.
                let normal_speed: f64 = if rng.uniform(0.0, 1.0) < 1.0 / 3.0 {
                    side * 0.995 * limit * joints[..3].iter().map(|j| lever(j).abs()).sum::<f64>()
                } else {
                    joints[..3].iter().map(|j| rng.uniform(-limit, limit) * lever(j)).sum()
                };
                // The contact law does not see which part of the striking bat touched: neither
                // may the search.
                for label in [on_face, !on_face] {
                    let strike =
                        BatStrike { point, normal, along, on_face: label, normal_speed, ..BatStrike::default() };
                    let found = strike_reach(&links, limit, &strike);
                    assert_eq!(
                        found,
                        StrikeReach { pose: true, speed: true },
                        "{links:?} strike {i}: {strike:?}, q {q:?}"
                    );
                }
            }
        }
    }

    /// The other side of the search: strikes just out of reach are refused. At the stretched
    /// arm's tip one posture alone touches (a face, or the bat's inner end, would need that end
    /// beyond the reach of the links before the bat), so the strike's pose is reached
    /// to within 1e-6 of its edge and its speed to within 0.5 % of that posture's capacity: just
    /// inside is accepted, just beyond in pose or in speed is refused.
    #[test]
    fn strikes_just_out_of_reach_in_pose_or_in_speed_are_refused() {
        let chain = PlanarChain::new(LINKS.to_vec()).unwrap();
        let stretched = [0.0; 3];
        let total: f64 = LINKS.iter().sum();
        let tip = chain.point_before_effector(&stretched, 0.0);
        assert!((tip[0] - total).abs() < 1e-12 && tip[1].abs() < 1e-12, "FK of the stretched arm: {tip:?}");
        let normal = [0.6f64.cos(), 0.6f64.sin()];
        let joints = chain.joint_positions(&stretched);
        let capacity = normal_speed_capacity(&joints[..2], joints[2], tip, normal);
        // Every joint on the x axis: each lever is n_y times the joint's distance to the tip.
        let levers = normal[1] * (total + (total - LINKS[0]) + LINKS[2]);
        assert!((capacity - levers).abs() < 1e-12, "{capacity} vs {levers}");
        let limit = 2.0;
        let strike = |x: f64, normal_speed: f64| BatStrike {
            point: [x, 0.0],
            normal,
            along: LINKS[2],
            on_face: false,
            normal_speed,
            ..BatStrike::default()
        };
        let (yes, pose_only, no) = (
            StrikeReach { pose: true, speed: true },
            StrikeReach { pose: true, speed: false },
            StrikeReach { pose: false, speed: false },
        );
        let within = total * (1.0 - 1e-9);
        assert_eq!(strike_reach(&LINKS, limit, &strike(within, 0.995 * capacity * limit)), yes);
        assert_eq!(strike_reach(&LINKS, limit, &strike(within, -0.995 * capacity * limit)), yes);
        assert_eq!(strike_reach(&LINKS, limit, &strike(total + 1e-6, 0.0)), no);
        assert_eq!(strike_reach(&LINKS, limit, &strike(within, 1.005 * capacity * limit)), pose_only);
        // No posture of a sampler of the joint space gets its bat's tip beyond the reach.
        let mut rng = tsl_rng::Rng::seed_from(5);
        for _ in 0..2000 {
            let q: Vec<f64> = (0..3).map(|_| rng.uniform(-PI, PI)).collect();
            let p = chain.point_before_effector(&q, 0.0);
            assert!(p[0].hypot(p[1]) <= total + 1e-12, "{q:?} reaches {p:?}");
        }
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
