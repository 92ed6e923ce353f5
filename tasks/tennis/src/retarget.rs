//! The retargeter: a student arm's own joint path to the frozen teacher's strikes (issue 40).
//!
//! A ball leaves a strike with the same velocity from any bat that touches it at the strike's
//! point with its normal, that point moving along the normal at the strike's speed
//! (`env::strike_reach`). So a student that makes each of the teacher's strikes, at the
//! teacher's moments, keeps the ball on the teacher's path, and the teacher's game is the
//! student's too; only the arm's path differs. For each recorded strike the search of
//! `env::strike_postures` gives the student's postures. The swept contact of a sub-step sees the
//! bat's motion, not only its pose, so each posture gets the joint speeds that move its
//! touching part as the teacher's moved: a face turns at the teacher bat's rate with the
//! strike's normal speed at the point (the two lines then move alike), a round end's centre
//! moves with the teacher's touching point and turns at its rate. A face where the teacher
//! touched with an end, or the other way round, makes the strike only to first order, and the
//! programme takes it only where nothing exact reaches. Between two strikes the joints move at
//! constant speeds from one placement to the next; a dynamic programme over the placements picks
//! the sequence whose moves stay inside the speed limit with the least squared share of it.
//!
//! Only the frozen teacher's games, the simulation's constants and the student's kinematics go
//! in: no expert data, no reward.

use tsl_kinematics::{PlanarChain, wrap_angle};

use crate::env::{BatStrike, strike_postures};

pub mod ambiguity;
pub mod distill;
pub mod labels;

/// One of the teacher's strikes as the retargeter needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrikeTarget {
    /// The control step (from 0) whose sub-step made the strike.
    pub step: usize,
    pub strike: BatStrike,
    /// The velocity of the teacher bat's touching point (m/s) and the bat's turning rate (rad/s).
    pub point_velocity: [f64; 2],
    pub omega: f64,
}

/// A face placement keeps its point this share of the bat's length from either end: nearer, the
/// round end next to it meets the ball first when the motion is off by a little.
const FACE_MARGIN: f64 = 0.05;

/// A student posture of the other contact kind than the teacher's costs this much more in the
/// programme (its squared speed shares are at most 1 a move).
const INEXACT_COST: f64 = 10.0;

impl StrikeTarget {
    /// The target of `strike`, made in control step `step` by the teacher arm `teacher` whose
    /// joints started the step at `q` and moved at `speeds` (rad/s) through it.
    pub fn of_teacher(step: usize, strike: BatStrike, teacher: &PlanarChain, q: &[f64], speeds: &[f64]) -> Self {
        let at: Vec<f64> = q.iter().zip(speeds).map(|(q, v)| q + v * strike.time).collect();
        let point_velocity = point_velocity(&joint_points(teacher, &at), speeds, strike.point);
        Self { step, strike, point_velocity, omega: speeds.iter().sum() }
    }
}

/// A student arm: its chain (the last link the bat) and its joint-speed limit (rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct RetargetArm {
    pub chain: PlanarChain,
    pub max_joint_speed: f64,
}

/// One way for the student to make a strike: its joints at the start of the strike's step, and
/// its joint speeds through that step; where along its bat it touches, with its face or not, and
/// `exact` when that is the teacher's kind of contact.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    pub start: Vec<f64>,
    pub speeds: Vec<f64>,
    pub along: f64,
    pub on_face: bool,
    pub exact: bool,
}

/// The path [`RetargetArm::step_toward`] takes to a strike's placement, each arriving at the
/// strike's step: at constant speed; as a lag of n steps (each step covers 1/n of the way
/// left, the last n steps at constant speed); or with the speeds changing linearly into the
/// placement's own, so that the strike's step continues the approach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Approach {
    Constant,
    Lag(usize),
    Ramp,
}

/// A planned game: the student's action (joint speeds over the limit) at every step, and how
/// many of the given strikes the plan makes (a prefix: the first it cannot reach in time ends it).
#[derive(Debug, Clone, PartialEq)]
pub struct RetargetPlan {
    pub actions: Vec<Vec<f64>>,
    pub strikes_planned: usize,
}

impl RetargetArm {
    /// The retargeter of a Tennis robot: its chain and its joint-speed limit.
    pub fn of(robot: &crate::transfer::TennisRobot) -> Self {
        Self { chain: robot.arm.chain.clone(), max_joint_speed: robot.max_joint_speed }
    }

    /// Every placement that makes `target` within the speed limit.
    pub fn placements(&self, target: &StrikeTarget) -> Vec<Placement> {
        let strike = &target.strike;
        let links = self.chain.links();
        let bat = links[links.len() - 1];
        let inside = |along: f64| (FACE_MARGIN * bat..=(1.0 - FACE_MARGIN) * bat).contains(&along);
        strike_postures(links, strike)
            .into_iter()
            .filter(|posture| !posture.on_face || inside(posture.along))
            .filter_map(|posture| {
                let speeds = self.strike_speeds(&posture.q, posture.on_face, target)?;
                let start = posture.q.iter().zip(&speeds).map(|(q, v)| q - v * strike.time).collect();
                let exact = posture.on_face == strike.on_face;
                Some(Placement { start, speeds, along: posture.along, on_face: posture.on_face, exact })
            })
            .collect()
    }

    /// The smallest joint speeds at `q` that move the touching part as the teacher's moved (the
    /// module doc): a face, its normal speed at the point and the turning rate; a round end, its
    /// centre's velocity and the turning rate. `None` beyond the limit or where no speeds do it.
    fn strike_speeds(&self, q: &[f64], on_face: bool, target: &StrikeTarget) -> Option<Vec<f64>> {
        let (p, n) = (target.strike.point, target.strike.normal);
        let columns: Vec<[f64; 2]> =
            joint_points(&self.chain, q).iter().map(|j| [-(p[1] - j[1]), p[0] - j[0]]).collect();
        let ones = vec![1.0; q.len()];
        let mut rows: Vec<Vec<f64>> = vec![ones];
        let mut wanted = vec![target.omega];
        if on_face {
            rows.push(columns.iter().map(|c| n[0] * c[0] + n[1] * c[1]).collect());
            wanted.push(target.strike.normal_speed);
        } else {
            rows.extend((0..2).map(|axis| columns.iter().map(|c| c[axis]).collect::<Vec<f64>>()));
            wanted.extend(target.point_velocity);
        }
        let speeds = min_norm(&rows, &wanted)?;
        speeds.iter().all(|v| v.abs() <= self.max_joint_speed).then_some(speeds)
    }

    /// Plans one game of `steps` steps from the joints `start` through `targets` (in step order):
    /// constant joint speeds between strikes, the placements chosen by the dynamic programme.
    /// Targets less than two steps after the one before are left out (no step between them to
    /// move in); the plan makes the longest prefix of the rest that it can reach in time.
    pub fn plan(&self, start: &[f64], targets: &[StrikeTarget], steps: usize, dt: f64) -> RetargetPlan {
        let mut kept: Vec<&StrikeTarget> = vec![];
        for t in targets {
            if kept.last().is_none_or(|last| t.step >= last.step + 2) && t.step < steps {
                kept.push(t);
            }
        }
        let candidates: Vec<Vec<Placement>> = kept.iter().map(|t| self.placements(t)).collect();
        // cost[k][c]: the least sum of squared speed shares to placement c of strike k; from[k][c]
        // the placement of strike k - 1 it came from.
        let (mut cost, mut from): (Vec<Vec<f64>>, Vec<Vec<usize>>) = (vec![], vec![]);
        for (k, options) in candidates.iter().enumerate() {
            let (mut best, mut back) = (vec![f64::INFINITY; options.len()], vec![usize::MAX; options.len()]);
            for (c, to) in options.iter().enumerate() {
                if k == 0 {
                    let share = self.speed_share(start, &to.start, kept[0].step as f64 * dt);
                    best[c] = if share <= 1.0 { share * share + penalty(to) } else { f64::INFINITY };
                    continue;
                }
                let moves = (kept[k].step - kept[k - 1].step - 1) as f64 * dt;
                for (b, before) in candidates[k - 1].iter().enumerate() {
                    if !cost[k - 1][b].is_finite() {
                        continue;
                    }
                    let after: Vec<f64> = before.start.iter().zip(&before.speeds).map(|(q, v)| q + v * dt).collect();
                    let share = self.speed_share(&after, &to.start, moves);
                    let total = cost[k - 1][b] + share * share + penalty(to);
                    if share <= 1.0 && total < best[c] {
                        (best[c], back[c]) = (total, b);
                    }
                }
            }
            if best.iter().all(|c| !c.is_finite()) {
                break;
            }
            cost.push(best);
            from.push(back);
        }
        let made = cost.len();
        let mut chosen = vec![0; made];
        if made > 0 {
            let last = &cost[made - 1];
            chosen[made - 1] = (0..last.len()).min_by(|a, b| last[*a].total_cmp(&last[*b])).expect("a finite cost");
            for k in (1..made).rev() {
                chosen[k - 1] = from[k][chosen[k]];
            }
        }
        let path: Vec<(&StrikeTarget, &Placement)> = (0..made).map(|k| (kept[k], &candidates[k][chosen[k]])).collect();
        RetargetPlan { actions: self.actions(start, &path, steps, dt), strikes_planned: made }
    }

    /// The retargeter's action at joints `q` with `steps_left` steps before the strike's step
    /// (0: it is the strike's step), over the strike's `placements`, along the path `approach`
    /// gives toward the cheapest placement reachable in time (the programme's choice for one
    /// strike), or where none is, toward the nearest at up to full speed. `None` only without
    /// placements.
    pub fn step_toward(
        &self,
        q: &[f64],
        placements: &[Placement],
        steps_left: usize,
        approach: Approach,
        dt: f64,
    ) -> Option<Vec<f64>> {
        let left = steps_left as f64 * dt;
        // The speeds (rad/s) of the next step toward `p`, and their largest share of the limit.
        let next = |p: &Placement| -> (Vec<f64>, f64) {
            let speeds: Vec<f64> = match approach {
                _ if steps_left == 0 => p.speeds.clone(),
                Approach::Constant => q.iter().zip(&p.start).map(|(a, b)| wrap_angle(b - a) / left).collect(),
                Approach::Lag(steps) => {
                    let moves = steps.clamp(1, steps_left) as f64 * dt;
                    q.iter().zip(&p.start).map(|(a, b)| wrap_angle(b - a) / moves).collect()
                }
                Approach::Ramp => {
                    // q(u) = start - speeds u + c u^2 with u the time left; the step's mean speed.
                    let mean = |(a, (b, v)): (&f64, (&f64, &f64))| {
                        let c = (-wrap_angle(b - a) + v * left) / (left * left);
                        v - c * (2.0 * left - dt)
                    };
                    q.iter().zip(p.start.iter().zip(&p.speeds)).map(mean).collect()
                }
            };
            let most = speeds.iter().fold(0.0f64, |m, v| m.max(v.abs())) / self.max_joint_speed;
            (speeds, most)
        };
        let cost = |p: &Placement| next(p).1.powi(2) + penalty(p);
        let distance = |p: &Placement| self.speed_share(q, &p.start, 1.0);
        let nearest = || placements.iter().min_by(|a, b| distance(a).total_cmp(&distance(b)));
        // In the strike's step the student is where it got to: the placement nearest it.
        let in_time = placements.iter().filter(|p| steps_left > 0 && next(p).1 <= 1.0);
        let best = in_time.min_by(|a, b| cost(a).total_cmp(&cost(b))).or_else(nearest)?;
        Some(next(best).0.iter().map(|v| (v / self.max_joint_speed).clamp(-1.0, 1.0)).collect())
    }

    /// The largest joint move from `a` to `b` (angles wrapped) in `seconds`, as a share of the
    /// limit.
    fn speed_share(&self, a: &[f64], b: &[f64], seconds: f64) -> f64 {
        let most = a.iter().zip(b).map(|(x, y)| wrap_angle(y - x).abs()).fold(0.0, f64::max);
        if most == 0.0 { 0.0 } else { most / (seconds * self.max_joint_speed) }
    }

    /// The actions of a chosen path: constant speeds into each strike's step, the placement's
    /// speeds through it, still after the last.
    fn actions(&self, start: &[f64], path: &[(&StrikeTarget, &Placement)], steps: usize, dt: f64) -> Vec<Vec<f64>> {
        let n = self.chain.dof();
        let mut actions = vec![vec![0.0; n]; steps];
        let (mut at, mut free_from) = (start.to_vec(), 0);
        for (target, placement) in path {
            let moves = target.step - free_from;
            if moves > 0 {
                let speed: Vec<f64> =
                    at.iter().zip(&placement.start).map(|(a, b)| wrap_angle(b - a) / (moves as f64 * dt)).collect();
                for action in &mut actions[free_from..target.step] {
                    *action = speed.iter().map(|v| v / self.max_joint_speed).collect();
                }
            }
            actions[target.step] = placement.speeds.iter().map(|v| v / self.max_joint_speed).collect();
            at = placement.start.iter().zip(&placement.speeds).map(|(q, v)| q + v * dt).collect();
            free_from = target.step + 1;
        }
        actions
    }
}

/// The joints' positions of `chain` at `q` (the base first, the bat's inner end last).
fn joint_points(chain: &PlanarChain, q: &[f64]) -> Vec<[f64; 2]> {
    let mut points = chain.joint_positions(q);
    points.pop();
    points
}

fn penalty(placement: &Placement) -> f64 {
    if placement.exact { 0.0 } else { INEXACT_COST }
}

/// The velocity of `point` on a bat whose joints (at `joints`, the base first) turn at `speeds`.
fn point_velocity(joints: &[[f64; 2]], speeds: &[f64], point: [f64; 2]) -> [f64; 2] {
    joints.iter().zip(speeds).fold([0.0, 0.0], |v, (j, w)| [v[0] - w * (point[1] - j[1]), v[1] + w * (point[0] - j[0])])
}

/// The smallest v with rows . v = wanted (at most as many rows as v has entries), by the normal
/// equations; `None` when the rows are dependent.
fn min_norm(rows: &[Vec<f64>], wanted: &[f64]) -> Option<Vec<f64>> {
    let k = rows.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    // Gaussian elimination with partial pivoting on (A A^T | b).
    let mut m: Vec<Vec<f64>> =
        (0..k).map(|i| (0..k).map(|j| dot(&rows[i], &rows[j])).chain([wanted[i]]).collect()).collect();
    let scale = m.iter().map(|r| r[..k].iter().fold(0.0f64, |a, x| a.max(x.abs()))).fold(0.0, f64::max).max(1e-300);
    for col in 0..k {
        let pivot = (col..k).max_by(|a, b| m[*a][col].abs().total_cmp(&m[*b][col].abs()))?;
        if m[pivot][col].abs() < 1e-10 * scale {
            return None;
        }
        m.swap(col, pivot);
        for r in 0..k {
            if r != col {
                let f = m[r][col] / m[col][col];
                for c in col..=k {
                    m[r][c] -= f * m[col][c];
                }
            }
        }
    }
    let y: Vec<f64> = (0..k).map(|i| m[i][k] / m[i][i]).collect();
    Some((0..rows[0].len()).map(|j| (0..k).map(|i| y[i] * rows[i][j]).sum()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{TennisConfig, TennisEnv, TennisState};
    use tsl_envs::{StepOutput, VecEnv};
    use tsl_kinematics::PlanarChain;

    const TEACHER: [f64; 4] = [0.25; 4];
    const THIRD: f64 = 1.0 / 3.0;

    /// A game of one arm from `q` with the ball at `ball` moving at `velocity`, gravity off.
    fn env(links: &[f64], q: &[f64], ball: [f64; 2], velocity: [f64; 2], speed: f64) -> TennisEnv {
        let cfg =
            TennisConfig { gravity: 0.0, max_joint_speed: speed, start_posture: q.to_vec(), ..TennisConfig::default() };
        let mut env = TennisEnv::new(PlanarChain::new(links.to_vec()).unwrap(), cfg, 1).unwrap();
        let state = TennisState { q: q.to_vec(), ball, ball_velocity: velocity, target: 1.0, steps: 0, bounces: 0 };
        env.set_state(0, &state);
        env
    }

    /// Steps `env` through `actions`; returns the step and the strike of its first bat contact.
    fn first_strike(env: &mut TennisEnv, actions: &[Vec<f64>]) -> Option<(usize, BatStrike)> {
        let mut out = StepOutput::new(1, env.obs_dim());
        for (step, a) in actions.iter().enumerate() {
            env.step(&a.iter().map(|v| *v as f32).collect::<Vec<_>>(), &mut out);
            if let Some(strike) = env.info()[0].bat_strike {
                return Some((step, strike));
            }
        }
        None
    }

    /// The 4R teacher swings into a ball; the 3R, planned from its own posture to that strike,
    /// touches the ball in the same step, at the teacher's point with its normal and normal
    /// speed, and sends it off as the teacher did, while its own joints move inside its limit.
    #[test]
    fn the_student_planned_to_a_teachers_strike_sends_the_ball_off_as_the_teacher_did() {
        let (ball, velocity) = ([1.25, 0.40], [-2.0, 0.0]);
        let teacher_q = vec![0.9, -0.5, -0.4, -0.3];
        let swing = vec![0.1f64, 0.2, 0.4, 0.6];
        let mut teacher = env(&TEACHER, &teacher_q, ball, velocity, 5.0);
        let (step, strike) =
            first_strike(&mut teacher, &vec![swing.clone(); 40]).expect("the teacher's bat meets the ball");
        assert!(step >= 4, "a few steps to move in: {step}");
        let speeds: Vec<f64> = swing.iter().map(|a| a * 5.0).collect();
        let q_at_step: Vec<f64> = teacher_q.iter().zip(&speeds).map(|(q, v)| q + v * 0.02 * step as f64).collect();
        let target =
            StrikeTarget::of_teacher(step, strike, &PlanarChain::new(TEACHER.to_vec()).unwrap(), &q_at_step, &speeds);
        let arm = RetargetArm { chain: PlanarChain::new(vec![THIRD; 3]).unwrap(), max_joint_speed: 10.0 };
        let start = vec![1.2, -0.9, -0.6];
        let plan = arm.plan(&start, &[target], step + 1, 0.02);
        assert_eq!(plan.strikes_planned, 1);
        assert!(plan.actions.iter().flatten().all(|a| a.abs() <= 1.0 + 1e-12), "{:?}", plan.actions);
        let mut student = env(arm.chain.links(), &start, ball, velocity, 10.0);
        let (s_step, s_strike) = first_strike(&mut student, &plan.actions).expect("the student strikes");
        assert_eq!(s_step, step);
        let gap = (s_strike.ball_out[0] - strike.ball_out[0]).hypot(s_strike.ball_out[1] - strike.ball_out[1]);
        assert!(gap < 2e-3, "ball off at {:?} against the teacher's {:?}", s_strike.ball_out, strike.ball_out);
        let apart = |x: [f64; 2], y: [f64; 2]| (x[0] - y[0]).hypot(x[1] - y[1]);
        assert!(apart(s_strike.point, strike.point) < 1e-3 && apart(s_strike.normal, strike.normal) < 1e-3);
        assert!((s_strike.normal_speed - strike.normal_speed).abs() < 1e-3, "{s_strike:?} against {strike:?}");
    }

    /// Stepping the joints by `step_toward`'s labels reaches the placement's posture exactly at
    /// the strike's step, whatever the path: at constant speed all the way, on a ramp whose speeds
    /// change by the same amount each step, or as a lag; in the
    /// strike's step the label is the placement's speeds. A placement out of reach in time is
    /// still approached, at full speed.
    #[test]
    fn each_approach_reaches_the_placement_at_the_strikes_step_within_the_limit() {
        let arm = RetargetArm { chain: PlanarChain::new(vec![THIRD; 3]).unwrap(), max_joint_speed: 10.0 };
        let placement = Placement {
            start: vec![0.6, -0.4, 0.9],
            speeds: vec![2.0, -1.0, 3.0],
            along: 0.2,
            on_face: true,
            exact: true,
        };
        let (dt, steps) = (0.02, 12);
        for approach in [Approach::Constant, Approach::Ramp, Approach::Lag(4)] {
            let mut q = vec![0.2, 0.1, 0.3];
            let mut labels = vec![];
            for left in (1..=steps).rev() {
                let label = arm.step_toward(&q, std::slice::from_ref(&placement), left, approach, dt).unwrap();
                assert!(label.iter().all(|a| a.abs() <= 1.0), "{approach:?}: {label:?}");
                q.iter_mut().zip(&label).for_each(|(q, a)| *q += a * 10.0 * dt);
                labels.push(label);
            }
            let off = q.iter().zip(&placement.start).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(off < 1e-9, "{approach:?} ends {off} rad off");
            let strike = arm.step_toward(&q, std::slice::from_ref(&placement), 0, approach, dt).unwrap();
            assert_eq!(strike, vec![0.2, -0.1, 0.3], "{approach:?}");
            let first_change: Vec<f64> = labels[1].iter().zip(&labels[0]).map(|(b, a)| b - a).collect();
            for pair in labels.windows(2) {
                let change: Vec<f64> = pair[1].iter().zip(&pair[0]).map(|(b, a)| b - a).collect();
                match approach {
                    Approach::Constant => assert!(change.iter().all(|c| c.abs() < 1e-9), "{change:?}"),
                    Approach::Ramp => {
                        assert!(change.iter().zip(&first_change).all(|(c, f)| (c - f).abs() < 1e-9), "{change:?}")
                    }
                    Approach::Lag(_) => {}
                }
            }
            if let Approach::Lag(n) = approach {
                // A quarter of the way left each step, so the speeds fall to 3/4, up to the last n.
                for pair in labels[..=steps - n].windows(2) {
                    assert!(pair[1].iter().zip(&pair[0]).all(|(b, a)| (b - 0.75 * a).abs() < 1e-9), "{pair:?}");
                }
            }
            if approach == Approach::Ramp {
                let last = labels.last().unwrap();
                assert!(last.iter().zip(&strike).all(|(a, s)| (a - s).abs() < 0.1), "into the strike: {last:?}");
            }
        }
        let far = arm.step_toward(&[0.2, 0.1, -2.0], std::slice::from_ref(&placement), 2, Approach::Constant, dt);
        assert_eq!(far.unwrap()[2], 1.0, "out of reach in time: full speed toward it");
        // In the strike's step, the placement the student is at gives the speeds, not a slower one.
        let slower = Placement { start: vec![-1.0, 1.0, -1.0], speeds: vec![0.0; 3], ..placement.clone() };
        let at = arm.step_toward(&placement.start, &[slower, placement.clone()], 0, Approach::Constant, dt);
        assert_eq!(at.unwrap(), vec![0.2, -0.1, 0.3]);
    }

    /// A face placement never touches within 5 % of the bat's length of either end, where the
    /// round end beside the point would meet the ball first; the ends themselves still touch as
    /// round ends.
    #[test]
    fn face_placements_keep_their_point_off_the_bats_ends() {
        let arm = RetargetArm { chain: PlanarChain::new(vec![THIRD; 3]).unwrap(), max_joint_speed: 10.0 };
        let strike = BatStrike {
            point: [0.45, 0.35],
            normal: [0.6, 0.8],
            along: 0.1,
            on_face: true,
            normal_speed: 0.5,
            time: 0.012,
            ..BatStrike::default()
        };
        let target = StrikeTarget { step: 10, strike, point_velocity: [0.3, 0.4], omega: 2.0 };
        let placements = arm.placements(&target);
        let faces: Vec<f64> = placements.iter().filter(|p| p.on_face).map(|p| p.along).collect();
        assert!(faces.len() > 20, "{} face placements", faces.len());
        let (low, high) = (FACE_MARGIN * THIRD, (1.0 - FACE_MARGIN) * THIRD);
        assert!(faces.iter().all(|a| (low..=high).contains(a)), "{faces:?}");
        assert!(faces.iter().any(|a| *a < low + 0.01) && faces.iter().any(|a| *a > high - 0.01), "{faces:?}");
        assert!(placements.iter().any(|p| !p.on_face), "the round ends touch too");
    }
}
