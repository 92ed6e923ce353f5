//! A loss on the ball (beyond the paper): at each bat strike the frozen teacher made, what the
//! student's bat would do to the same ball, against what the teacher's did.
//!
//! Eq. 13 asks the student's bat to take the teacher's pose. A bat that cannot (a 3R of links
//! 1/3 cannot reach most of the 4R's face placements) learns nothing useful from it where it
//! matters, at the strike. The ball's outgoing velocity is what the task needs, and the
//! environment's contact law (no friction) is differentiable in the bat's pose and speed:
//!
//! - c: the ball's centre at the teacher's contact, v: its velocity just before, v'_T: just
//!   after (recorded by the environment, [`BatStrike`]);
//! - the student's joints at the contact's time tau in the step, q_c = q' - (dt - tau) qdot
//!   (its joints move at the constant speed qdot of its executed action over the step);
//! - P: the point of the student's bat (its last link, a segment) nearest c, n = (c - P) / |c - P|,
//!   v_P: the bat's velocity at P (sum over joints j of qdot_j perp(P - p_j));
//! - v'_S = v - (1 + e) m((v - v_P) . n) n, with m the smooth minimum of x and 0,
//!   m(x) = (x - sqrt(x^2 + delta^2)) / 2 (delta = [`IMPULSE_SMOOTHING`]), so that a bat that
//!   moves away from the ball still learns which way to move;
//! - the contact term | |c - P| - r | / L (the bat's surface must touch the ball there) and the
//!   velocity term |v'_S - v'_T| (m/s), each averaged over the strikes of the batch and weighted
//!   by `[loss] ball_contact` and `ball_velocity` ([`TennisWeights`](crate::config::loss::TennisWeights)).
//!
//! A student bat that is the teacher's at the contact gives 0 for both; any bat surface touching
//! c with normal n and the same normal speed also gives 0, so the student may strike its own way.
//! Only the frozen teacher's recorded games and the simulation's law are used: no expert data, no
//! reward. Autodiff only: the analytic gradient of `transfer/gradient.rs` does not cover it.

use burn::tensor::{Int, Tensor, TensorData};
use tsl_envs::Arm;
use tsl_kinematics::TensorChain;

use crate::env::BatStrike;

/// Values per step of the teacher's path for the ball terms: a strike flag (1 or 0), the ball's
/// centre at the contact (2), its velocity before (2) and after (2), and the time from the
/// contact to the end of its step (s).
pub(crate) const STRIKE_WIDTH: usize = 8;

/// m/s: the smoothing of the impulse's minimum; 1 % of a slow strike's normal speed.
pub const IMPULSE_SMOOTHING: f64 = 0.01;

/// The constants of the contact law: the bat's restitution and the ball's radius (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallPhysics {
    pub restitution: f64,
    pub radius: f64,
}

/// The environment's defaults.
impl Default for BallPhysics {
    fn default() -> Self {
        let tennis = crate::env::TennisConfig::default();
        Self { restitution: tennis.bat_restitution, radius: tennis.ball_radius }
    }
}

/// The [`STRIKE_WIDTH`] path values of the step that `strike` (if any) happened in, of a step of
/// `dt` seconds.
pub(crate) fn strike_columns(strike: Option<&BatStrike>, dt: f64) -> [f64; STRIKE_WIDTH] {
    match strike {
        None => [0.0; STRIKE_WIDTH],
        Some(s) => {
            [1.0, s.centre[0], s.centre[1], s.ball_in[0], s.ball_in[1], s.ball_out[0], s.ball_out[1], dt - s.time]
        }
    }
}

/// The ball terms of one step, `[rows, 1]` each, 0 on a row where the teacher did not strike.
pub struct BallTerms {
    /// 1 at a strike of the teacher's, else 0.
    pub strikes: Tensor<2>,
    /// | |c - P| - r | / L.
    pub contact: Tensor<2>,
    /// |v'_S - v'_T|, m/s.
    pub velocity: Tensor<2>,
}

impl BallTerms {
    /// The terms of a batch without a strike of the teacher's: one row of zeros each.
    fn none(device: &burn::tensor::Device) -> Self {
        let zero = || Tensor::zeros([1, 1], device);
        Self { strikes: zero(), contact: zero(), velocity: zero() }
    }
}

/// [`ball_terms`] on the rows of the teacher's strikes alone (`[strikes, 1]` each; one row of
/// zeros when the batch holds none). The terms are 0 on every other row and [`ball_loss`]
/// averages over the strikes, so the loss is the whole batch's; strikes are a few percent of a
/// batch, and a Tennis step takes 0.88x its time on all 4096 rows (docs/method.md, "Speed").
pub(crate) fn strike_terms(bat: Bat<'_>, q: Tensor<2>, qdot: Tensor<2>, columns: Tensor<2>) -> BallTerms {
    let batch = columns.dims()[0];
    let flags = tsl_models::to_vec(columns.clone().slice([0..batch, 0..1]));
    let rows: Vec<i32> = (0..batch).filter(|&i| flags[i] > 0.5).map(|i| i as i32).collect();
    if rows.is_empty() {
        return BallTerms::none(&columns.device());
    }
    let count = rows.len();
    let rows: Tensor<1, Int> = Tensor::from_ints(TensorData::new(rows, [count]), &columns.device());
    let pick = |t: Tensor<2>| t.select(0, rows.clone());
    ball_terms(bat, pick(q), pick(qdot), pick(columns))
}

/// The student's bat as the ball terms read it: its arm, the arm's batched FK and the contact law.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bat<'a> {
    pub fk: &'a TensorChain,
    pub physics: BallPhysics,
    pub arm: &'a Arm,
}

/// The student's bat against the teacher's strikes `columns` (`[batch, STRIKE_WIDTH]`), from its
/// joints `q` after the step and its joint speeds `qdot` over it (`[batch, n]`, rad/s).
pub(crate) fn ball_terms(bat: Bat<'_>, q: Tensor<2>, qdot: Tensor<2>, columns: Tensor<2>) -> BallTerms {
    let Bat { fk, physics, arm } = bat;
    let (batch, n) = (q.dims()[0], fk.dof());
    let column = |range: std::ops::Range<usize>| columns.clone().slice([0..batch, range]);
    let strikes = column(0..1);
    let (centre, ball_in, ball_out, before_end) = (column(1..3), column(3..5), column(5..7), column(7..8));
    let at_contact = q - qdot.clone() * before_end;
    let theta = fk.link_angles(at_contact);
    let (jx, jy) = fk.joint_positions(theta.clone());
    let last = |t: Tensor<2>| t.slice([0..batch, n - 1..n]);
    let wrist = Tensor::cat(vec![last(jx.clone()), last(jy.clone())], 1);
    let bat = last(theta);
    let direction = Tensor::cat(vec![bat.clone().cos(), bat.sin()], 1);
    let length = *arm.chain.links().last().expect("an arm has links");
    let along = ((centre.clone() - wrist.clone()) * direction.clone()).sum_dim(1).clamp(0.0, length);
    let point = wrist + direction * along;
    let offset = centre - point.clone();
    let distance = offset.clone().square().sum_dim(1).add_scalar(1e-12).sqrt();
    let normal = offset / distance.clone();
    // v_P = sum_j qdot_j perp(P - p_j), perp(x, y) = (-y, x).
    let px = point.clone().slice([0..batch, 0..1]);
    let py = point.slice([0..batch, 1..2]);
    let vx = -(qdot.clone() * (py - jy)).sum_dim(1);
    let vy = (qdot * (px - jx)).sum_dim(1);
    let bat_velocity = Tensor::cat(vec![vx, vy], 1);
    let approach = ((ball_in.clone() - bat_velocity) * normal.clone()).sum_dim(1);
    let delta2 = IMPULSE_SMOOTHING * IMPULSE_SMOOTHING;
    let impulse = (approach.clone() - approach.square().add_scalar(delta2).sqrt()).div_scalar(2.0);
    let out = ball_in - normal * impulse.mul_scalar(1.0 + physics.restitution);
    let velocity = (out - ball_out).square().sum_dim(1).add_scalar(1e-12).sqrt();
    let contact = (distance.sub_scalar(physics.radius)).abs().div_scalar(arm.total_length());
    BallTerms { contact: contact * strikes.clone(), velocity: velocity * strikes.clone(), strikes }
}

/// The mean contact and velocity terms over the strikes of every step (`[1]` each; 0 without
/// strikes).
pub(crate) fn ball_loss(terms: &[BallTerms]) -> (Tensor<1>, Tensor<1>) {
    let sum = |f: &dyn Fn(&BallTerms) -> Tensor<2>| Tensor::cat(terms.iter().map(|t| f(t).sum()).collect(), 0).sum();
    let count = sum(&|t| t.strikes.clone()).add_scalar(1e-6);
    (sum(&|t| t.contact.clone()) / count.clone(), sum(&|t| t.velocity.clone()) / count)
}

#[cfg(test)]
mod tests {
    use crate::env::{TennisConfig, TennisEnv};
    use burn::tensor::Device;
    use tsl_envs::{StepOutput, VecEnv};
    use tsl_kinematics::PlanarChain;
    use tsl_models::{DeviceKind, matrix, to_vec};
    use tsl_rng::Rng;

    use super::*;

    const SPEED: f64 = 5.0;

    fn device() -> Device {
        DeviceKind::Ndarray.device().unwrap()
    }

    fn arm(name: &str, links: Vec<f64>) -> Arm {
        Arm::new(name, links, None, 0.75, 1.0).unwrap()
    }

    /// Strikes of a 4R teacher that moves at random joint speeds: its joints after each struck
    /// step, its joint speeds over it (rad/s) and the strike.
    fn teacher_strikes(count: usize) -> Vec<(Vec<f64>, Vec<f64>, BatStrike)> {
        let mut env = TennisEnv::new(PlanarChain::new(vec![0.25; 4]).unwrap(), TennisConfig::default(), 1).unwrap();
        let mut obs = vec![0.0; env.obs_dim()];
        env.reset(7, &mut obs);
        let mut out = StepOutput::new(1, env.obs_dim());
        let (mut rng, mut found) = (Rng::seed_from(8), Vec::new());
        while found.len() < count {
            let action: Vec<f32> = (0..4).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
            env.step(&action, &mut out);
            if let Some(strike) = env.info()[0].bat_strike {
                let qdot = action.iter().map(|&a| f64::from(a) * SPEED).collect();
                found.push((env.state(0).q, qdot, strike));
            }
        }
        found
    }

    /// A student's joints after a step, its joint speeds over it, and the teacher's strike.
    type Row = (Vec<f64>, Vec<f64>, Option<BatStrike>);

    fn tensors(rows: &[Row], device: &Device) -> (Tensor<2>, Tensor<2>, Tensor<2>) {
        let (b, n) = (rows.len(), rows[0].0.len());
        let flat = |f: &dyn Fn(&Row) -> Vec<f64>, width: usize| {
            matrix(rows.iter().flat_map(f).map(|v| v as f32).collect(), b, width, device)
        };
        let dt = TennisConfig::default().dt;
        (
            flat(&|r| r.0.clone(), n),
            flat(&|r| r.1.clone(), n),
            flat(&|r| strike_columns(r.2.as_ref(), dt).to_vec(), STRIKE_WIDTH),
        )
    }

    /// A student that is the teacher, at the teacher's joints and speeds, returns every ball as
    /// the environment did and touches it: both terms vanish. Rows without a strike count 0
    /// whatever the student does.
    #[test]
    fn the_teachers_own_bat_sends_every_ball_where_the_environment_did() {
        let teacher = arm("4r", vec![0.25; 4]);
        let fk = TensorChain::new(&teacher.chain, &device());
        let strikes = teacher_strikes(60);
        assert!(strikes.iter().any(|s| !s.2.on_face) && strikes.iter().any(|s| s.2.normal_speed.abs() > 0.5));
        let mut rows: Vec<_> = strikes.iter().map(|(q, qd, s)| (q.clone(), qd.clone(), Some(*s))).collect();
        rows.push((vec![0.3; 4], vec![4.0; 4], None));
        let (q, qdot, columns) = tensors(&rows, &device());
        let terms = ball_terms(Bat { fk: &fk, physics: BallPhysics::default(), arm: &teacher }, q, qdot, columns);
        let (contact, velocity) = (to_vec(terms.contact), to_vec(terms.velocity));
        for (k, (_, _, s)) in strikes.iter().enumerate() {
            let speed = s.ball_out[0].hypot(s.ball_out[1]);
            assert!(contact[k] < 1e-4, "strike {k}: the bat is {} L off the ball ({s:?})", contact[k]);
            assert!(f64::from(velocity[k]) < 1e-3 * speed.max(1.0), "strike {k}: {} m/s off ({s:?})", velocity[k]);
        }
        assert_eq!((contact[60], velocity[60]), (0.0, 0.0));
    }

    /// The terms on the strike rows alone give the whole batch's loss and gradients, from fewer
    /// rows: rows without a strike add nothing either way.
    #[test]
    fn the_strike_rows_alone_give_the_whole_batchs_ball_loss() {
        let student = arm("3r", vec![0.4, 0.35, 0.25]);
        let autodiff = device().autodiff();
        let fk = TensorChain::new(&student.chain, &autodiff);
        let mut rng = Rng::seed_from(4);
        let strikes = teacher_strikes(5);
        let mut rows: Vec<Row> = Vec::new();
        for k in 0..20 {
            let q: Vec<f64> = (0..3).map(|_| rng.uniform(-1.5, 1.5)).collect();
            let qdot: Vec<f64> = (0..3).map(|_| rng.uniform(-8.0, 8.0)).collect();
            rows.push((q, qdot, (k % 4 == 1).then(|| strikes[k / 4].2)));
        }
        let loss_and_grads = |whole: bool| {
            let (q, qdot, columns) = tensors(&rows, &autodiff);
            let (q, qdot) = (q.require_grad(), qdot.require_grad());
            let terms = if whole {
                ball_terms(
                    Bat { fk: &fk, physics: BallPhysics::default(), arm: &student },
                    q.clone(),
                    qdot.clone(),
                    columns,
                )
            } else {
                strike_terms(
                    Bat { fk: &fk, physics: BallPhysics::default(), arm: &student },
                    q.clone(),
                    qdot.clone(),
                    columns,
                )
            };
            let rows_used = terms.strikes.dims()[0];
            let (contact, velocity) = ball_loss(&[terms]);
            let loss = contact.mul_scalar(3.0) + velocity;
            let value = to_vec(loss.clone())[0];
            let grads = loss.backward();
            (value, rows_used, to_vec(q.grad(&grads).unwrap()), to_vec(qdot.grad(&grads).unwrap()))
        };
        let (whole, picked) = (loss_and_grads(true), loss_and_grads(false));
        assert_eq!((whole.1, picked.1), (20, 5), "the strike rows are the batch's five strikes");
        assert!(whole.0 > 1e-2 && (whole.0 - picked.0).abs() <= 1e-6 * whole.0, "{} vs {}", whole.0, picked.0);
        for (a, b) in whole.2.iter().chain(&whole.3).zip(picked.2.iter().chain(&picked.3)) {
            assert!((a - b).abs() <= 1e-5 * a.abs().max(1e-3), "gradient {a} vs {b}");
        }
        assert!(whole.3.iter().any(|g| g.abs() > 1e-4), "the speeds get a gradient");
        // A batch without a strike: no rows, a zero loss.
        let (q, qdot, columns) = tensors(&[(vec![0.3; 3], vec![4.0; 3], None)], &autodiff);
        let none = strike_terms(Bat { fk: &fk, physics: BallPhysics::default(), arm: &student }, q, qdot, columns);
        let (contact, velocity) = ball_loss(&[none]);
        assert_eq!((to_vec(contact)[0], to_vec(velocity)[0]), (0.0, 0.0));
    }

    /// Another arm at other joints and speeds is off the teacher's ball: the terms are positive,
    /// and their autodiff gradients in the joints and the joint speeds are central differences'.
    #[test]
    fn the_ball_terms_gradient_matches_finite_differences() {
        let student = arm("3r", vec![0.4, 0.35, 0.25]);
        let autodiff = device().autodiff();
        let fk = TensorChain::new(&student.chain, &autodiff);
        let mut rng = Rng::seed_from(9);
        let rows: Vec<_> = teacher_strikes(12)
            .into_iter()
            .map(|(_, _, s)| {
                let q: Vec<f64> = (0..3).map(|_| rng.uniform(-1.5, 1.5)).collect();
                (q, (0..3).map(|_| rng.uniform(-8.0, 8.0)).collect(), Some(s))
            })
            .collect();
        let loss = |q: Tensor<2>, qdot: Tensor<2>, columns: Tensor<2>| {
            let terms = ball_terms(Bat { fk: &fk, physics: BallPhysics::default(), arm: &student }, q, qdot, columns);
            terms.contact.mul_scalar(3.0) + terms.velocity
        };
        let (q, qdot, columns) = tensors(&rows, &autodiff);
        let (q, qdot) = (q.require_grad(), qdot.require_grad());
        let per_row = loss(q.clone(), qdot.clone(), columns.clone());
        assert!(to_vec(per_row.clone()).iter().all(|&l| l > 1e-3), "{:?}", to_vec(per_row.clone()));
        let grads = per_row.sum().backward();
        let (gq, gd) = (to_vec(q.grad(&grads).unwrap()), to_vec(qdot.grad(&grads).unwrap()));
        let value = |q: Tensor<2>, qdot: Tensor<2>| to_vec(loss(q, qdot, columns.clone()));
        let h = 1e-3;
        for (leaf, grad, is_q) in [(&q, &gq, true), (&qdot, &gd, false)] {
            let base = to_vec(leaf.clone().detach());
            for j in 0..3 {
                let shifted = |sign: f64| {
                    let mut v = base.clone();
                    v.iter_mut().skip(j).step_by(3).for_each(|x| *x += (sign * h) as f32);
                    let t = matrix(v, rows.len(), 3, &autodiff);
                    if is_q { value(t, qdot.clone().detach()) } else { value(q.clone().detach(), t) }
                };
                let (plus, minus) = (shifted(1.0), shifted(-1.0));
                for b in 0..rows.len() {
                    let fd = f64::from(plus[b] - minus[b]) / (2.0 * h);
                    let ad = f64::from(grad[b * 3 + j]);
                    assert!(
                        (fd - ad).abs() < 2e-2 * fd.abs().max(1.0),
                        "row {b} {} {j}: {ad} vs {fd}",
                        if is_q { "q" } else { "qdot" }
                    );
                }
            }
        }
    }
}
