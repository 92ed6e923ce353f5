//! The analytic Tennis loss (`transfer/gradient.rs`) against the tensor loss and its autodiff, and
//! against finite differences; the analytic training step against the autodiff one.

use std::f64::consts::PI;

use burn::tensor::Device;
use tsl_envs::Arm;
use tsl_models::{Silent, matrix, to_vec};
use tsl_rng::Rng;
use tsl_transfer::{GradientKind, StepRows, train_student};

use super::*;
use crate::transfer::PATH_WIDTH;
use crate::transfer::loss::{ClampGradient, GapTerm};
use crate::transfer::task_tests::{arm, cpu, lead_task, random_teacher, task, visits};

/// Random start states, two-step paths (angles up to two turns off, so the wrap matters) and
/// actions (some beyond the clamp) for `rows` pairs of `task`.
fn random_rows(task: &TennisTransfer, rows: usize, seed: u64) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let mut rng = Rng::seed_from(seed);
    let (n, width) = (task.student.dof(), task.path_width());
    let mut uniform = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
    let (mut start, mut path, mut action) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rows {
        start.extend((0..n + 4).map(|_| uniform(-1.5, 1.5)));
        for _ in 0..2 {
            let mut step: Vec<f32> = vec![uniform(-0.3, 0.8), uniform(0.0, 0.9)];
            step.push(uniform(-1.0, 1.0) + (uniform(-2.0, 2.0).round() * 2.0 * PI as f32));
            step.extend((0..4).map(|_| uniform(-1.0, 1.0)));
            step.push(uniform(0.0, 1.5));
            step.extend((0..width - PATH_WIDTH).map(|_| uniform(-2.0, 2.0)));
            path.extend(step);
        }
        action.extend((0..n).map(|_| uniform(-1.4, 1.4)));
    }
    (start, path, action)
}

/// The tensor loss of `task` on the rows, and its autodiff gradient in the actions.
fn tensor_loss(
    task: &TennisTransfer,
    device: &Device,
    rows: &(Vec<f32>, Vec<f32>, Vec<f32>),
    alpha: f64,
) -> (Vec<f64>, Vec<f32>) {
    let (start, path, action) = rows;
    let (n, width) = (task.student.dof(), task.path_width());
    let count = action.len() / n;
    let fk = task.model(device);
    let state = matrix(start.clone(), count, n + 4, device);
    let step_rows = |k: usize| -> Vec<f32> { path.chunks(width).skip(k).step_by(2).flatten().copied().collect() };
    let (path0, path1) = (matrix(step_rows(0), count, width, device), matrix(step_rows(1), count, width, device));
    let a = matrix(action.clone(), count, n, device).require_grad();
    let before = task.terms(&fk, state.clone(), None, path0);
    let next = task.step(&fk, state, a.clone(), &path1);
    let after = task.terms(&fk, next, Some(a.clone()), path1);
    let loss = task.loss(vec![before, after], alpha);
    let mut values = vec![f64::from(to_vec(loss.total.clone())[0])];
    values.extend(loss.parts.iter().map(|(_, p)| f64::from(to_vec(p.clone())[0])));
    let grad = to_vec(a.grad(&loss.total.backward()).unwrap());
    (values, grad)
}

fn variants() -> Vec<(&'static str, TennisTransfer)> {
    let three = |weights: TennisWeights| task(arm("3r", vec![0.4, 0.35, 0.25]), 0.0, weights);
    let mut lead = lead_task();
    lead.weights = TennisWeights {
        posture: 0.8,
        action: 0.5,
        bat_point: BatPoint::Wrist,
        gap: GapTerm::Close,
        clamp_gradient: ClampGradient::StraightThrough,
        ..TennisWeights::default()
    };
    vec![
        (
            "3r, tip, keep, zero clamp gradient",
            three(TennisWeights { orientation: 0.7, action: 1.3, ..TennisWeights::default() }),
        ),
        (
            "3r, wrist, close, straight through",
            three(TennisWeights {
                action: 0.0,
                bat_point: BatPoint::Wrist,
                gap: GapTerm::Close,
                clamp_gradient: ClampGradient::StraightThrough,
                ..TennisWeights::default()
            }),
        ),
        ("5r in posture correspondence", lead),
    ]
}

/// Every part and the action gradient are the tensor loss's (means over the rows).
#[test]
fn the_analytic_loss_is_the_tensor_loss() {
    let device = cpu().autodiff();
    for (name, task) in variants() {
        let rows = random_rows(&task, 64, 3);
        let alpha = 2.0;
        let (values, grad) = tensor_loss(&task, &device, &rows, alpha);
        let mut analytic_grad = vec![0.0f32; rows.2.len()];
        let (total, sums) =
            task.sums(StepRows { start: &rows.0, path: &rows.1, action: &rows.2 }, alpha, &mut analytic_grad);
        let count = 64.0;
        let ours: Vec<f64> = std::iter::once(total / count).chain(sums.iter().map(|s| s / count)).collect();
        assert_eq!(ours.len(), values.len(), "{name}");
        for (k, (a, b)) in ours.iter().zip(&values).enumerate() {
            assert!((a - b).abs() < 1e-4 * (1.0 + b.abs()), "{name}, value {k}: analytic {a}, tensor {b}");
        }
        for (j, (a, b)) in analytic_grad.iter().zip(&grad).enumerate() {
            let a = a / count as f32;
            assert!((a - b).abs() < 1e-5 + 1e-3 * b.abs(), "{name}, gradient {j}: analytic {a}, autodiff {b}");
        }
        assert!(grad.iter().filter(|g| g.abs() > 1e-4).count() > grad.len() / 2, "{name}: mostly zero {grad:?}");
    }
}

/// The analytic gradient against central differences of the analytic loss itself.
#[test]
fn the_analytic_gradient_matches_finite_differences() {
    for (name, task) in variants() {
        let (start, path, mut action) = random_rows(&task, 6, 8);
        // Keep the differences off the clamp's corners.
        action.iter_mut().filter(|a| (a.abs() - 1.0).abs() < 2e-3).for_each(|a| *a *= 0.9);
        let mut grad = vec![0.0f32; action.len()];
        task.sums(StepRows { start: &start, path: &path, action: &action }, 2.0, &mut grad);
        let eval =
            |a: &[f32]| task.sums(StepRows { start: &start, path: &path, action: a }, 2.0, &mut vec![0.0; a.len()]).0;
        let h = 1e-3f32;
        let straight = task.weights.clamp_gradient == ClampGradient::StraightThrough;
        for j in 0..action.len() {
            if straight && action[j].abs() > 1.0 {
                // The loss is flat there; straight through passes the unclamped step's gradient.
                continue;
            }
            let (mut p, mut m) = (action.clone(), action.clone());
            p[j] += h;
            m[j] -= h;
            let fd = (eval(&p) - eval(&m)) / f64::from(p[j] - m[j]);
            assert!(
                (fd - f64::from(grad[j])).abs() < 1e-3 * (1.0 + fd.abs()),
                "{name}, {j}: analytic {} vs {fd}",
                grad[j]
            );
        }
    }
}

/// 40 steps with the analytic gradient on two threads follow the autodiff ones on one: the same
/// losses to rounding.
#[test]
fn analytic_training_follows_autodiff_training() {
    let teacher = random_teacher(10);
    let visits = visits(&teacher, 256, 1, 11);
    let robot = |arm: Arm| TennisRobot { arm, max_joint_speed: 5.0 };
    let weights = TennisWeights {
        action: 0.0,
        posture: 1.0,
        bat_point: BatPoint::Wrist,
        gap: GapTerm::Close,
        clamp_gradient: ClampGradient::StraightThrough,
        ..TennisWeights::default()
    };
    let pairs = TennisPairConfig { posture_noise: 0.05, lead: true, ..TennisPairConfig::default() };
    let task = TennisTransfer::new(
        robot(arm("4r", vec![0.25; 4])),
        robot(arm("5r", vec![0.2; 5])),
        crate::transfer::task_tests::DT,
        weights,
        pairs,
    )
    .unwrap();
    let pool = task.start_pairs(&visits, 1, &mut Rng::seed_from(12)).unwrap();
    let device = cpu().autodiff();
    let run = |gradient: GradientKind, threads: usize| {
        let mut config = tsl_transfer::testing::small_transfer();
        config.horizon = 1;
        config.steps = 40;
        config.gradient = gradient;
        config.optim.threads = threads;
        let _rng = tsl_transfer::testing::device_rng();
        train_student(&task, &pool, &config, &device, 13, &mut Silent).unwrap().1
    };
    let (autodiff, analytic) = (run(GradientKind::Autodiff, 1), run(GradientKind::Analytic, 2));
    for (a, b) in autodiff.iter().zip(&analytic) {
        assert!((a.loss - b.loss).abs() < 1e-3 * a.loss, "step {}: autodiff {}, analytic {}", a.step, a.loss, b.loss);
        for ((name, x), (_, y)) in a.parts.iter().zip(b.parts.iter()) {
            assert!((x - y).abs() < 1e-3 * (1e-6 + x.abs()), "step {}, {name}: {x} vs {y}", a.step);
        }
    }
    assert!(analytic[39].loss < 0.8 * analytic[0].loss, "{} -> {}", analytic[0].loss, analytic[39].loss);
    assert_eq!(analytic, run(GradientKind::Analytic, 2), "the same run twice");
    let mut config = tsl_transfer::testing::small_transfer();
    config.gradient = GradientKind::Analytic;
    let err = train_student(
        &task,
        &task.start_pairs(&visits_for(&teacher), 2, &mut Rng::seed_from(1)).unwrap(),
        &config,
        &device,
        1,
        &mut Silent,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("horizon = 1"), "{err}");
}

fn visits_for(teacher: &tsl_models::DenseMlp) -> TeacherVisits {
    visits(teacher, 16, 2, 5)
}
