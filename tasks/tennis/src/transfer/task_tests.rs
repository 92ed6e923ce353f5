//! Tests of the Tennis transfer on a synthetic teacher: a random decoder playing against a ball in
//! ballistic flight (no bat contacts), recorded as the caller would record real games.

use std::f64::consts::PI;

use burn::tensor::{Device, Tensor};
use tsl_envs::Arm;
use tsl_kinematics::wrap_angle;
use tsl_models::{Decoder, DenseMlp, DeviceKind, MlpShape, Silent, matrix, to_vec};
use tsl_rng::Rng;
use tsl_transfer::train_student;

use super::*;
use crate::transfer::pairs::lead_posture;
use crate::transfer::{PATH_WIDTH, parts};

pub(crate) const DT: f64 = 0.02;

pub(crate) fn cpu() -> Device {
    DeviceKind::Ndarray.device().unwrap()
}

pub(crate) fn arm(name: &str, links: Vec<f64>) -> Arm {
    Arm::new(name, links, None, 0.65, 1.0).unwrap()
}

pub(crate) fn teacher_arm() -> Arm {
    arm("4r", vec![0.25; 4])
}

pub(crate) fn task(student: Arm, posture_noise: f64, weights: TennisWeights) -> TennisTransfer {
    let teacher = TennisRobot { arm: teacher_arm(), max_joint_speed: 5.0 };
    let student = TennisRobot { arm: student, max_joint_speed: 4.0 };
    TennisTransfer::new(
        teacher,
        student,
        DT,
        weights,
        TennisPairConfig { posture_noise, ..TennisPairConfig::default() },
    )
    .unwrap()
}

pub(crate) fn random_teacher(seed: u64) -> DenseMlp {
    let device = cpu();
    let _rng = tsl_transfer::testing::device_rng();
    device.seed(seed);
    DenseMlp::from_mlp(Decoder::new(&MlpShape::new(2 + 4 + 4, &[16, 16], 4), &device).mlp())
}

/// `count` visits of the 4R teacher: a start near its ready posture and a ball in flight, run
/// for 0..=5 steps under a random code, then recorded for `horizon` more steps.
pub(crate) fn visits(teacher: &DenseMlp, count: usize, horizon: usize, seed: u64) -> TeacherVisits {
    let motion = JointMotion::Limited { dt: DT, max_joint_speed: 5.0 };
    let mut rng = Rng::seed_from(seed);
    let mut out = TeacherVisits {
        dof: 4,
        latent_dim: 2,
        horizon,
        joints: Vec::new(),
        balls: Vec::new(),
        codes: Vec::new(),
        follows: Vec::new(),
        strikes: Vec::new(),
    };
    for _ in 0..count {
        let mut q: Vec<f64> = crate::env::default_posture(4).iter().map(|v| v + 0.3 * rng.normal()).collect();
        let mut ball = [rng.uniform(0.4, 1.2), rng.uniform(0.3, 1.0), rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 3.0)];
        let z = rng.normals_f32(2);
        let burn_in = rng.below(6);
        for step in 0..=burn_in + horizon {
            if step >= burn_in {
                out.joints.extend(&q);
                out.balls.extend(ball);
            }
            let input: Vec<f32> = z.iter().copied().chain(q.iter().chain(&ball).map(|&v| v as f32)).collect();
            motion.apply(&mut q, &teacher.forward(&input));
            ball = [ball[0] + DT * ball[2], ball[1] + DT * ball[3], ball[2], ball[3] - 9.81 * DT];
        }
        out.codes.extend(z);
    }
    out
}

#[test]
fn ik_pairs_start_at_the_teachers_bat_pose_with_the_same_ball() {
    let teacher = random_teacher(1);
    let visits = visits(&teacher, 48, 2, 2);
    let teacher_chain = teacher_arm().chain;
    let students = [(arm("5r", vec![0.2; 5]), 0.2), (arm("3r", vec![0.4, 0.35, 0.25]), 0.0)];
    for ((student, noise), bat_point) in
        students.into_iter().flat_map(|s| [(s.clone(), BatPoint::Tip), (s, BatPoint::Wrist)])
    {
        let task = task(student.clone(), noise, TennisWeights { bat_point, ..TennisWeights::default() });
        let pool = task.start_pairs(&visits, 2, &mut Rng::seed_from(3)).unwrap();
        assert_eq!((pool.len(), pool.student_state_dim, pool.path_width), (48, student.dof() + 4, PATH_WIDTH));
        assert!(pool.unreachable <= 2, "{}: {} of 48 unreachable", student.name, pool.unreachable);
        let (ns, mut checked) = (student.dof(), 0);
        for b in 0..48 {
            let qt: Vec<f64> = visits.joints[b * 3 * 4..b * 3 * 4 + 4].to_vec();
            let row = &pool.student[b * (ns + 4)..(b + 1) * (ns + 4)];
            let qs: Vec<f64> = row[..ns].iter().map(|&v| f64::from(v)).collect();
            for (s, t) in row[ns..].iter().zip(&visits.balls[b * 3 * 4..b * 3 * 4 + 4]) {
                assert_eq!(*s, *t as f32, "pair {b}: the student's ball is not the teacher's");
            }
            let (et, es) = (bat_point.pose(&teacher_arm(), &qt).0, bat_point.pose(&student, &qs).0);
            let tip = (et[0] - es[0]).hypot(et[1] - es[1]);
            let turn = wrap_angle(teacher_chain.orientation(&qt) - student.chain.orientation(&qs)).abs();
            if tip.max(turn) > 1e-4 {
                continue; // one of the counted unreachable pairs
            }
            checked += 1;
            // The stored path starts at the teacher's pose, with no action yet.
            let path = &pool.teacher_path[b * 3 * PATH_WIDTH..];
            assert!((f64::from(path[0]) - et[0]).abs() < 1e-5 && (f64::from(path[1]) - et[1]).abs() < 1e-5);
            assert!((f64::from(path[2]) - teacher_chain.orientation(&qt)).abs() < 1e-5 && path[7] == 0.0);
        }
        assert_eq!(checked, 48 - pool.unreachable, "{}: pairs apart that were not counted", student.name);
    }
}

#[test]
fn null_space_noise_changes_a_redundant_students_posture_only() {
    let teacher = random_teacher(4);
    let visits = visits(&teacher, 32, 1, 5);
    let noisy = task(arm("5r", vec![0.2; 5]), 0.3, TennisWeights::default());
    let quiet = task(arm("5r", vec![0.2; 5]), 0.0, TennisWeights::default());
    let a = noisy.start_pairs(&visits, 1, &mut Rng::seed_from(6)).unwrap();
    let b = quiet.start_pairs(&visits, 1, &mut Rng::seed_from(6)).unwrap();
    let change: f64 = a.student.iter().zip(&b.student).map(|(x, y)| f64::from((x - y).abs())).sum::<f64>() / 32.0;
    assert!(change > 0.05, "the posture noise left no trace: {change}");
    assert_eq!(a.unreachable, b.unreachable);
}

#[test]
fn a_pose_out_of_the_students_reach_is_counted_and_kept() {
    let teacher = random_teacher(7);
    let visits = visits(&teacher, 40, 1, 8);
    let short = arm("3r", vec![0.3, 0.3, 0.25]);
    let pool =
        task(short.clone(), 0.0, TennisWeights::default()).start_pairs(&visits, 1, &mut Rng::seed_from(9)).unwrap();
    let chain = teacher_arm().chain;
    let beyond = (0..40)
        .filter(|b| {
            let e = chain.effector(&visits.joints[b * 2 * 4..b * 2 * 4 + 4]);
            e[0].hypot(e[1]) > short.total_length() + 1e-3
        })
        .count();
    assert!(beyond > 5 && beyond < 35, "the test needs poses in and out of reach: {beyond}");
    assert!(
        pool.unreachable >= beyond && pool.unreachable < 40,
        "{} unreachable, {beyond} beyond reach",
        pool.unreachable
    );
    assert_eq!(pool.len(), 40);
}

/// The Tennis loss of one step: student state `[2, 3 + 4]`, actions `[2, 3]`, path rows 0 and 1.
fn one_step_loss(task: &TennisTransfer, device: &Device, actions: Tensor<2>, alpha: f64) -> Tensor<1> {
    let fk = task.model(device);
    let state = matrix(vec![0.3, 0.4, -0.2, 0.5, 0.6, 1.0, -1.0, -0.8, 1.1, 0.9, 0.7, 0.5, 0.2, -0.3], 2, 7, device);
    // Teacher: tip near the student's, orientations 2 pi (row 0) and -4 pi (row 1) away from
    // nearby values, so only the wrap makes them close; ball at steps 0 and 1; |a_T| at step 1.
    #[rustfmt::skip]
    let path0 = matrix(vec![
        0.75, 0.45, 0.5 + 2.0 * PI as f32, 0.5, 0.6, 1.0, -1.0, 0.0,
        0.1, 0.65, 1.1 - 4.0 * PI as f32, 0.5, 0.2, -0.3, 0.0, 0.0,
    ], 2, 8, device);
    #[rustfmt::skip]
    let path1 = matrix(vec![
        0.72, 0.5, 0.6 + 2.0 * PI as f32, 0.52, 0.58, 1.0, -1.2, 0.9,
        0.12, 0.6, 1.3 - 4.0 * PI as f32, 0.5, 0.2, -0.3, -0.2, 0.4,
    ], 2, 8, device);
    let start = task.terms(&fk, state.clone(), None, path0);
    let next = task.step(&fk, state, actions.clone(), &path1);
    let after = task.terms(&fk, next, Some(actions), path1);
    task.loss(vec![start, after], alpha).total
}

/// The autodiff gradient `g` of `eval` at `actions` against central differences, and not mostly
/// zero.
fn assert_matches_differences(actions: &[f32], g: &[f32], eval: impl Fn(&[f32]) -> f64) {
    let h = 1e-3f32;
    for j in 0..actions.len() {
        let (mut p, mut m) = (actions.to_vec(), actions.to_vec());
        p[j] += h;
        m[j] -= h;
        let fd = (eval(&p) - eval(&m)) / (2.0 * f64::from(h));
        assert!((fd - f64::from(g[j])).abs() < 2e-3, "component {j}: autodiff {} vs finite difference {fd}", g[j]);
    }
    assert!(g.iter().filter(|v| v.abs() > 1e-3).count() >= 4, "the gradient is mostly zero: {g:?}");
}

/// Autodiff against central differences of the whole one-step Tennis loss in the student's
/// action: bat point (tip and wrist) and orientation TSL terms (through the wrap) and the
/// action-magnitude term.
#[test]
fn tennis_loss_gradient_matches_finite_differences() {
    for bat_point in [BatPoint::Tip, BatPoint::Wrist] {
        tennis_loss_gradient_matches_finite_differences_at(bat_point);
    }
}

fn tennis_loss_gradient_matches_finite_differences_at(bat_point: BatPoint) {
    let device = cpu().autodiff();
    let task = task(
        arm("3r", vec![0.4, 0.35, 0.25]),
        0.0,
        TennisWeights { position: 1.0, orientation: 0.7, action: 1.3, bat_point, ..TennisWeights::default() },
    );
    // One saturated component (1.6): no gradient through the clamp, and none by differences.
    let actions = vec![0.4f32, -0.3, 0.6, -0.5, 1.6, 0.2];
    let alpha = 2.0;
    let eval =
        |a: &[f32]| f64::from(to_vec(one_step_loss(&task, &device, matrix(a.to_vec(), 2, 3, &device), alpha))[0]);
    let a = matrix(actions.clone(), 2, 3, &device).require_grad();
    let grads = one_step_loss(&task, &device, a.clone(), alpha).backward();
    let g = to_vec(a.grad(&grads).unwrap());
    assert_matches_differences(&actions, &g, eval);
    assert_eq!(g[4], 0.0, "a saturated action has no gradient");
}

/// The orientation part is the wrapped distance, not the raw one (which is over 2 pi).
#[test]
fn orientation_part_is_wrapped() {
    let device = cpu().autodiff();
    let task = task(arm("3r", vec![0.4, 0.35, 0.25]), 0.0, TennisWeights::default());
    let fk = task.model(&device);
    let state = matrix(vec![0.3, 0.4, -0.2, 0.5, 0.6, 1.0, -1.0], 1, 7, &device);
    let mut row = vec![0.0f32; 8];
    row[2] = 0.5 + 0.25 + 2.0 * PI as f32; // student orientation 0.5, 0.25 away after the wrap
    let terms = task.terms(&fk, state, None, matrix(row, 1, 8, &device));
    let d = to_vec(terms.orientation)[0];
    assert!((d - 0.25).abs() < 1e-5, "{d}");
}

/// 150 steps on 512 pairs, with the paper's weights and without the action term. With the paper's
/// weights the action term (in action units) outweighs the tip and orientation terms and pulls
/// against them, as a 5R follows a 4R's bat with other joint speeds: the loss falls about 4-fold
/// but the tip distance after the horizon only by about 40 %; without it the tip distance falls
/// about 4-fold.
#[test]
fn tsl_training_on_a_synthetic_tennis_teacher_lowers_the_loss() {
    let teacher = random_teacher(10);
    let visits = visits(&teacher, 512, 2, 11);
    let config = tsl_transfer::testing::small_transfer();
    let device = cpu().autodiff();
    let run = |weights: TennisWeights| {
        // The student as fast as the teacher, so it can follow a saturated teacher.
        let robot = |arm: Arm| TennisRobot { arm, max_joint_speed: 5.0 };
        let pairs = TennisPairConfig { posture_noise: 0.05, ..TennisPairConfig::default() };
        let task =
            TennisTransfer::new(robot(teacher_arm()), robot(arm("5r", vec![0.2; 5])), DT, weights, pairs).unwrap();
        let pool = task.start_pairs(&visits, 2, &mut Rng::seed_from(12)).unwrap();
        let (student, history) = {
            let _rng = tsl_transfer::testing::device_rng();
            train_student(&task, &pool, &config, &device, 13, &mut Silent).unwrap()
        };
        assert_eq!(student.shape(), MlpShape::new(2 + 5 + 4, &[32, 32], 5));
        // The untrained student's step against the mean of the last 10.
        let late = |part: Option<&str>| {
            let value = |r: &tsl_models::StepRecord| part.map_or(r.loss, |p| r.part(p));
            (value(&history[0]), history[140..].iter().map(value).sum::<f64>() / 10.0)
        };
        (late(None), late(Some(parts::DISTANCE_RATIO)))
    };
    let (loss, tip) = run(TennisWeights::default());
    assert!(loss.1 < 0.4 * loss.0, "loss {loss:?}");
    assert!(tip.1 < 0.75 * tip.0, "tip distance {tip:?}");
    let (loss, tip) = run(TennisWeights { action: 0.0, ..TennisWeights::default() });
    assert!(loss.1 < 0.3 * loss.0, "loss without the action term {loss:?}");
    assert!(tip.1 < 0.35 * tip.0, "tip distance without the action term {tip:?}");
}

/// The student's joints move by its own clamped speed; its ball is the teacher's at the next step.
#[test]
fn tennis_step_moves_the_joints_and_takes_the_next_ball() {
    let device = cpu();
    let task = task(arm("3r", vec![0.4, 0.35, 0.25]), 0.0, TennisWeights::default());
    let fk = task.model(&device);
    let state = matrix(vec![0.3, 0.4, -0.2, 0.5, 0.6, 1.0, -1.0], 1, 7, &device);
    let next_path = matrix(vec![0.0, 0.0, 0.0, 0.52, 0.58, 1.0, -1.2, 0.0], 1, 8, &device);
    let next = to_vec(task.step(&fk, state, matrix(vec![0.5, -2.0, 0.0], 1, 3, &device), &next_path));
    // Speed limit 4 rad/s, dt 0.02: 0.5 -> 0.04 rad, -2 (clamped to -1) -> -0.08 rad.
    let expected = [0.34, 0.32, -0.2, 0.52, 0.58, 1.0, -1.2];
    for (got, want) in next.iter().zip(expected) {
        assert!((got - want).abs() < 1e-6, "{next:?} vs {expected:?}");
    }
}

#[test]
fn mismatched_visits_and_settings_are_refused() {
    let teacher = random_teacher(14);
    let short = visits(&teacher, 4, 1, 15);
    let task = task(arm("3r", vec![0.4, 0.35, 0.25]), 0.0, TennisWeights::default());
    let err = task.start_pairs(&short, 2, &mut Rng::seed_from(16)).unwrap_err().to_string();
    assert!(err.contains("1 steps recorded") && err.contains("needs 4 joints and 2"), "{err}");
    let mut broken = short.clone();
    broken.balls.pop();
    let err = task.start_pairs(&broken, 1, &mut Rng::seed_from(16)).unwrap_err().to_string();
    assert!(err.contains("ball values"), "{err}");
    let robot = |max_joint_speed| TennisRobot { arm: teacher_arm(), max_joint_speed };
    let pairs = TennisPairConfig::default();
    let err = TennisTransfer::new(robot(5.0), robot(0.0), DT, TennisWeights::default(), pairs.clone()).unwrap_err();
    assert!(err.to_string().contains("max_joint_speed"), "{err}");
    let negative = TennisWeights { orientation: -1.0, ..TennisWeights::default() };
    assert!(TennisTransfer::new(robot(5.0), robot(5.0), DT, negative, pairs.clone()).is_err());
    let not_a_weight = TennisWeights { ball_velocity: f64::NAN, ..TennisWeights::default() };
    assert!(TennisTransfer::new(robot(5.0), robot(5.0), DT, not_a_weight, pairs).is_err());
}

#[test]
fn a_pose_offset_starts_the_pairs_apart_by_about_that_much() {
    let teacher = random_teacher(1);
    let data = visits(&teacher, 200, 1, 2);
    let offset = 0.01;
    let mut shifted = task(arm("5r", vec![0.2; 5]), 0.0, TennisWeights::default());
    shifted.pairs.pose_offset = offset;
    let pool = shifted.start_pairs(&data, 1, &mut Rng::seed_from(3)).unwrap();
    let together = task(arm("5r", vec![0.2; 5]), 0.0, TennisWeights::default())
        .start_pairs(&data, 1, &mut Rng::seed_from(3))
        .unwrap();
    let start_gap = |pool: &StartPool, b: usize| {
        let qs: Vec<f64> = pool.student[b * 9..b * 9 + 5].iter().map(|&v| f64::from(v)).collect();
        let tip = shifted.student.chain.effector(&qs);
        let path = &pool.teacher_path[b * 2 * PATH_WIDTH..];
        (tip[0] - f64::from(path[0])).hypot(tip[1] - f64::from(path[1]))
    };
    let mean = |pool: &StartPool| (0..pool.len()).map(|b| start_gap(pool, b)).sum::<f64>() / pool.len() as f64;
    // A 2-D Gaussian offset of std s has a mean length of s * sqrt(pi / 2).
    let expected = offset * (PI / 2.0).sqrt();
    assert!((mean(&pool) - expected).abs() < 0.2 * expected, "{} vs {expected}", mean(&pool));
    // Without the offset they start within the reach tolerance (1e-4 L).
    assert!(mean(&together) < 1e-4, "{}", mean(&together));
    // An offset can move a pose beyond the student's reach; such pairs are counted, not dropped.
    assert_eq!(pool.len(), together.len());
    assert!(pool.unreachable < pool.len() / 10, "{} of {}", pool.unreachable, pool.len());
}

/// Visits at every step of one teacher rollout (horizon 1), each following the one before.
fn consecutive_visits(teacher: &DenseMlp, steps: usize, seed: u64) -> TeacherVisits {
    let motion = JointMotion::Limited { dt: DT, max_joint_speed: 5.0 };
    let mut rng = Rng::seed_from(seed);
    let mut q = crate::env::default_posture(4);
    let mut ball = [1.0, 1.2, -1.5, 0.5];
    let z = rng.normals_f32(2);
    let mut states = Vec::new();
    for _ in 0..=steps {
        states.push((q.clone(), ball));
        let input: Vec<f32> = z.iter().copied().chain(q.iter().chain(&ball).map(|&v| v as f32)).collect();
        motion.apply(&mut q, &teacher.forward(&input));
        ball = [ball[0] + DT * ball[2], ball[1] + DT * ball[3], ball[2], ball[3] - 9.81 * DT];
    }
    let mut out = TeacherVisits {
        dof: 4,
        latent_dim: 2,
        horizon: 1,
        joints: Vec::new(),
        balls: Vec::new(),
        codes: Vec::new(),
        follows: Vec::new(),
        strikes: Vec::new(),
    };
    for t in 0..steps {
        for (q, b) in &states[t..=t + 1] {
            out.joints.extend(q);
            out.balls.extend(b);
        }
        out.codes.extend(&z);
        out.follows.push(t > 0);
    }
    out
}

#[test]
fn tracked_pairs_keep_the_students_posture_continuous() {
    let teacher = random_teacher(12);
    let data = consecutive_visits(&teacher, 60, 13);
    let mut tracked = task(arm("5r", vec![0.2; 5]), 0.0, TennisWeights::default());
    tracked.pairs.track = true;
    let fresh = task(arm("5r", vec![0.2; 5]), 0.0, TennisWeights::default());
    let a = tracked.start_pairs(&data, 1, &mut Rng::seed_from(1)).unwrap();
    let b = fresh.start_pairs(&data, 1, &mut Rng::seed_from(1)).unwrap();
    let joints =
        |p: &StartPool, v: usize| -> Vec<f64> { p.student[v * 9..v * 9 + 5].iter().map(|&x| f64::from(x)).collect() };
    let jump = |p: &StartPool| {
        (1..p.len())
            .map(|v| joints(p, v).iter().zip(joints(p, v - 1)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max))
            .sum::<f64>()
    };
    for v in 0..a.len() {
        // Every tracked pair still holds the teacher's bat pose.
        let tip = tracked.student.chain.effector(&joints(&a, v));
        let path = &a.teacher_path[v * 2 * PATH_WIDTH..];
        assert!((tip[0] - f64::from(path[0])).hypot(tip[1] - f64::from(path[1])) < 1e-4, "pair {v}");
    }
    assert_eq!(a.unreachable, 0);
    // The first pair is the same ready-pose solution; after it the tracked posture moves on by
    // the teacher's small steps, where a fresh solution per pair keeps pulling it to the rest
    // posture's null space (so it moves at least as much).
    assert_eq!(joints(&a, 0), joints(&b, 0));
    assert!(jump(&a) <= jump(&b) + 1e-9, "tracked {} vs fresh {}", jump(&a), jump(&b));
    // A tracked student's posture drifts away from the rest-posture solution along the run.
    let drift = (0..a.len())
        .map(|v| joints(&a, v).iter().zip(joints(&b, v)).map(|(x, y)| (x - y).abs()).sum::<f64>())
        .sum::<f64>();
    assert!(drift > 1e-3, "tracking changed nothing: {drift}");
}

#[test]
fn shape_posture_lays_the_student_along_the_teachers_arm() {
    let teacher = teacher_arm();
    let q = [0.9, -0.4, -0.3, -0.5];
    // An arm like the teacher's takes the teacher's posture itself.
    let same = crate::transfer::pairs::shape_posture(&teacher, &teacher_arm(), &q);
    assert!(same.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-12), "{same:?}");
    // A 5R of the same length: its joints lie near the teacher's arm, its bat at the same angle.
    let five = arm("5r", vec![0.2; 5]);
    let shaped = crate::transfer::pairs::shape_posture(&teacher, &five, &q);
    assert!((five.chain.orientation(&shaped) - teacher.chain.orientation(&q)).abs() < 1e-12);
    let (ours, theirs) = (five.chain.joint_positions(&shaped), teacher.chain.joint_positions(&q));
    let near = |p: &[f64; 2]| theirs.windows(2).map(|w| segment_distance(*p, w[0], w[1])).fold(f64::INFINITY, f64::min);
    for p in &ours[..ours.len() - 1] {
        assert!(near(p) < 0.02, "joint {p:?} is {} from the teacher's arm", near(p));
    }
    // Shaped pairs still start at the teacher's bat pose, and the ready pose is shaped too.
    let mut task = task(five, 0.0, TennisWeights::default());
    task.pairs.shape = true;
    let data = visits(&random_teacher(2), 32, 1, 3);
    let pool = task.start_pairs(&data, 1, &mut Rng::seed_from(1)).unwrap();
    assert_eq!(pool.unreachable, 0);
    let (ready, residual) = task.student_posture(&q).unwrap();
    assert!(residual < 1e-4);
    task.pairs.shape = false;
    let (plain, _) = task.student_posture(&q).unwrap();
    let gap = |a: &[f64]| a.iter().zip(&shaped).map(|(x, y)| (x - y).abs()).sum::<f64>();
    assert!(gap(&ready) < gap(&plain), "shaped ready pose {} vs plain {} from the shape", gap(&ready), gap(&plain));
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

pub(crate) fn lead_task() -> TennisTransfer {
    let mut task = task(arm("5r", vec![0.2; 5]), 0.0, TennisWeights { posture: 1.0, ..TennisWeights::default() });
    task.pairs.lead = true;
    task
}

/// Lead pairs: the student's bat on the teacher's, its middle links at the angles the path holds
/// (so the posture term starts at 0), and the teacher's posture recovered from the student's alone.
#[test]
fn lead_pairs_put_the_student_in_posture_correspondence() {
    let task = lead_task();
    let visits = visits(&random_teacher(5), 40, 1, 9);
    let pool = task.start_pairs(&visits, 1, &mut Rng::seed_from(0)).unwrap();
    let width = task.path_width();
    assert_eq!((width, pool.path_width, task.middle_links()), (PATH_WIDTH + 2, PATH_WIDTH + 2, 2));
    let mut checked = 0;
    for v in 0..pool.len() {
        let teacher_q = &visits.joints[v * 2 * 4..v * 2 * 4 + 4];
        let student_q: Vec<f64> = pool.student[v * 9..v * 9 + 5].iter().map(|&x| f64::from(x)).collect();
        let (tip, want) = (task.student.chain.effector(&student_q), task.teacher.chain.effector(teacher_q));
        if (tip[0] - want[0]).hypot(tip[1] - want[1]) > 1e-4 {
            continue; // out of the student's reach with these angles
        }
        checked += 1;
        let theta = task.student.chain.link_angles(&student_q);
        let path = &pool.teacher_path[v * 2 * width..];
        for j in 0..2 {
            assert!((theta[2 + j] - f64::from(path[PATH_WIDTH + j])).abs() < 1e-4, "pair {v}");
        }
        let back = lead_posture(&task.student, &student_q, &task.teacher, BatPoint::Tip);
        let worst = back.q.iter().zip(teacher_q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-3, "pair {v}: the teacher's posture comes back {worst} rad off");
    }
    assert!(checked >= 20, "only {checked} of 40 pairs reachable");
}

/// The correspondence between the 4R and the 5R is continuous where the 4R's joint 1 crosses 0
/// (a bend that followed that joint's sign would flip the 5R's first two links there), and the
/// 4R's posture comes back exactly from the 5R's on either side.
#[test]
fn lead_posture_is_continuous_and_undone_where_the_teachers_joint_1_crosses_zero() {
    let task = lead_task();
    let (teacher, student) = (&task.teacher, &task.student);
    let side = |bend: f64| vec![1.4, bend, -0.9, -1.8];
    for point in [BatPoint::Tip, BatPoint::Wrist] {
        let lead = |from: &Arm, q: &[f64], to: &Arm| lead_posture(from, q, to, point);
        let (below, above) = (lead(teacher, &side(-0.01), student), lead(teacher, &side(0.01), student));
        assert!(below.residual < 1e-9 && above.residual < 1e-9, "{point:?}: {below:?} {above:?}");
        let jump = below.q.iter().zip(&above.q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(jump < 0.05, "{point:?}: 0.02 rad of the teacher's joint 1 moves the student's joints by {jump} rad");
        for bend in [-0.6, -0.01, 0.01, 0.6] {
            let q = side(bend);
            let there = lead(teacher, &q, student);
            // The student's point and bat angle are the teacher's.
            let (want, got) = (point.pose(teacher, &q), point.pose(student, &there.q));
            let miss = (want.0[0] - got.0[0]).hypot(want.0[1] - got.0[1]) + wrap_angle(want.1 - got.1).abs();
            assert!(miss < 1e-9, "{point:?}, joint 1 at {bend}: the student's bat is {miss} off");
            let back = lead(student, &there.q, teacher);
            let worst = back.q.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(
                back.residual < 1e-9 && worst < 1e-9,
                "{point:?}, joint 1 at {bend}: back {worst} rad off ({back:?})"
            );
        }
    }
}

/// Autodiff against central differences of the posture part of the loss in the student's action.
#[test]
fn posture_term_gradient_matches_finite_differences() {
    let device = cpu().autodiff();
    let task = lead_task();
    let fk = task.model(&device);
    let state = vec![0.3f32, 0.4, -0.2, 0.5, -0.1, 0.6, 1.0, -1.0, -0.8, 1.1, -0.9, 0.7, 0.5, 0.2, 0.5, 0.2, -0.3, 0.1];
    let row = |middle: [f32; 2]| -> Vec<f32> {
        [0.7, 0.4, 0.5, 0.5, 0.6, 1.0, -1.0, 0.0].into_iter().chain(middle).collect()
    };
    let path = |a: [f32; 2], b: [f32; 2]| matrix([row(a), row(b)].concat(), 2, PATH_WIDTH + 2, &device);
    let loss = |a: Tensor<2>| {
        let state = matrix(state.clone(), 2, 9, &device);
        let start = task.terms(&fk, state.clone(), None, path([0.75, 0.3], [1.2, 2.2]));
        let next_path = path([0.8, 0.2 + 2.0 * PI as f32], [1.0, 2.4]);
        let next = task.step(&fk, state, a.clone(), &next_path);
        let after = task.terms(&fk, next, Some(a), next_path);
        let parts = task.loss(vec![start, after], 2.0).parts;
        parts.into_iter().find(|(n, _)| *n == parts::POSTURE).unwrap().1
    };
    let actions = vec![0.4f32, -0.3, 0.6, -0.5, 0.2, 0.1, 0.3, -0.7, 0.5, -0.2];
    let a = matrix(actions.clone(), 2, 5, &device).require_grad();
    let g = to_vec(a.grad(&loss(a.clone()).backward()).unwrap());
    let eval = |v: &[f32]| f64::from(to_vec(loss(matrix(v.to_vec(), 2, 5, &device)))[0]);
    assert_matches_differences(&actions, &g, eval);
}

/// With the ball terms on, visits without recorded strikes are refused, and each path step
/// after the start carries the strike of the step that led to it (none at the start).
#[test]
fn ball_term_pairs_carry_the_teachers_strikes() {
    let teacher = random_teacher(21);
    let mut visits = visits(&teacher, 6, 2, 22);
    let weights = TennisWeights { ball_contact: 1.0, ball_velocity: 0.5, ..TennisWeights::default() };
    let task = task(arm("3r", vec![0.4, 0.35, 0.25]), 0.0, weights);
    let err = task.start_pairs(&visits, 2, &mut Rng::seed_from(1)).unwrap_err().to_string();
    assert!(err.contains("strikes") && !err.contains('\n'), "{err}");
    let strike = crate::env::BatStrike {
        centre: [0.6, 0.4],
        ball_in: [-1.5, 0.2],
        ball_out: [2.0, 1.0],
        time: 0.012,
        ..Default::default()
    };
    // One strike, in the second step after visit 3.
    visits.strikes = (0..12).map(|k| (k == 3 * 2 + 1).then_some(strike)).collect();
    let pool = task.start_pairs(&visits, 2, &mut Rng::seed_from(1)).unwrap();
    let width = PATH_WIDTH + 8;
    assert_eq!((pool.path_width, task.path_width()), (width, width));
    for v in 0..6 {
        for i in 0..3 {
            let row = &pool.teacher_path[(v * 3 + i) * width..(v * 3 + i + 1) * width];
            let expected = if (v, i) == (3, 2) { [1.0, 0.6, 0.4, -1.5, 0.2, 2.0, 1.0, 0.008] } else { [0.0; 8] };
            for (got, want) in row[PATH_WIDTH..].iter().zip(expected) {
                assert!((f64::from(*got) - want).abs() < 1e-6, "visit {v} step {i}: {:?}", &row[PATH_WIDTH..]);
            }
        }
    }
}
