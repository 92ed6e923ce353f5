//! Steered start pairs, the unrolled loss over a moving z, and the steering evaluation.

use tsl_arm_task::Trial;
use tsl_models::{DenseMlp, Silent};
use tsl_planar_task::PlanarRegion;
use tsl_planar_task::steering::evaluate_steering;
use tsl_planar_task::transfer::{DISTANCE_RATIO, PoolConfig, PoolSteering};
use tsl_rng::Rng;
use tsl_transfer::testing::{device_rng, small_transfer};
use tsl_transfer::{HandConfig, JointMotion, TransferTask, decode_steered, train_student};

use crate::CircleTransfer;
use crate::transfer_tests::{arms, cpu, random_teacher};

fn steered_task(share: f64, max_steps: usize) -> CircleTransfer {
    let (region, teacher, student) = arms();
    let steering = PoolSteering { share, max_steps, hand: HandConfig::default() };
    CircleTransfer::new(
        region,
        teacher,
        student,
        PoolConfig { size: 64, burn_in_steps: 4, posture_noise: 0.1, steering: Some(steering) },
    )
}

#[test]
fn steered_pairs_carry_a_code_per_step_and_the_teachers_path_under_it() {
    let task = steered_task(0.5, 8);
    let teacher = DenseMlp::from_mlp(random_teacher(21).mlp());
    let horizon = 3;
    let pool = task.start_pairs(&teacher, horizon, &mut Rng::seed_from(22)).unwrap();
    assert_eq!((pool.len(), pool.code_steps, pool.codes.len()), (64, horizon, 64 * horizon * 2));
    let (l, dt) = (task.teacher.total_length(), task.region.dt);
    let mut moving = 0;
    for b in 0..64 {
        let codes: Vec<Vec<f32>> = (0..horizon).map(|i| pool.codes[(b * horizon + i) * 2..][..2].to_vec()).collect();
        let q: Vec<f64> = pool.teacher[b * 5..(b + 1) * 5].iter().map(|&v| f64::from(v)).collect();
        // The stored path is the teacher's under the stored codes, step by step.
        let path = decode_steered(&teacher, &q, &codes, 5, JointMotion::Velocity { dt });
        for (i, block) in path.iter().enumerate() {
            let e = task.teacher.chain.effector(block);
            let stored = &pool.teacher_path[(b * (horizon + 1) + i) * 2..][..2];
            assert!((e[0] - f64::from(stored[0])).abs() < 1e-5 && (e[1] - f64::from(stored[1])).abs() < 1e-5);
        }
        let qs: Vec<f64> = pool.student[b * 4..(b + 1) * 4].iter().map(|&v| f64::from(v)).collect();
        let (et, es) = (task.teacher.chain.effector(&q), task.student.chain.effector(&qs));
        assert!((et[0] - es[0]).hypot(et[1] - es[1]) < 1e-5, "pair {b} starts apart");
        if b < 32 {
            assert!(codes.iter().all(|c| *c == codes[0]), "held pair {b} changed its code");
        } else {
            assert!(task.region.contains(et, l), "steered pair {b} starts outside the region");
            moving += usize::from(codes.iter().any(|c| *c != codes[0]));
        }
    }
    assert!(moving > 16, "only {moving} of 32 steered pairs move their code");
}

#[test]
fn the_unrolled_loss_learns_from_steered_pairs_and_a_pool_of_other_codes_is_refused() {
    let task = steered_task(1.0, 0);
    let teacher = DenseMlp::from_mlp(random_teacher(23).mlp());
    let transfer = small_transfer();
    let pool = task.start_pairs(&teacher, transfer.horizon, &mut Rng::seed_from(24)).unwrap();
    let device = cpu().autodiff();
    let (_, history) = {
        let _rng = device_rng();
        train_student(&task, &pool, &transfer, &device, 25, &mut Silent).unwrap()
    };
    let mean = |r: &[tsl_models::StepRecord]| r.iter().map(|r| r.part(DISTANCE_RATIO)).sum::<f64>() / r.len() as f64;
    let (early, late) = (mean(&history[..10]), mean(&history[140..]));
    assert!(late < 0.3 * early, "training distance {early} -> {late}");
    let mut odd = pool.clone();
    odd.code_steps = 1 + transfer.horizon;
    let err = train_student(&task, &odd, &transfer, &device, 1, &mut Silent).unwrap_err().to_string();
    assert!(err.contains("codes per pair"), "{err}");
}

#[test]
fn a_twin_follows_the_teacher_while_steered_and_a_random_student_does_not() {
    let (region, teacher_arm, student_arm) = arms();
    let teacher = DenseMlp::from_mlp(random_teacher(26).mlp());
    let pool = PoolConfig { size: 1, burn_in_steps: 0, posture_noise: 0.0, steering: None };
    let twin = CircleTransfer::new(region.clone(), teacher_arm.clone(), teacher_arm.clone(), pool.clone());
    let hand = HandConfig::default();
    let report =
        evaluate_steering(&Trial { pair: &twin, teacher: &teacher, student: &teacher, seed: 27 }, &hand, (40, 30))
            .unwrap();
    assert_eq!((report.distance_ratio.len(), report.in_region.len()), (30, 40));
    assert!(report.distance_ratio.iter().flatten().all(|d| *d < 1e-5));
    assert!((report.null_space_share_teacher - report.null_space_share_student).abs() < 1e-4);
    assert!((0.0..1.0).contains(&report.null_space_share_teacher));
    // A student of another body with random weights drifts away, more with time.
    let other = CircleTransfer::new(region, teacher_arm, student_arm, pool);
    let random = {
        let _rng = device_rng();
        let device = cpu();
        device.seed(28);
        tsl_models::Decoder::new(&tsl_models::MlpShape::new(6, &[16], 4), &device)
    };
    let drift = evaluate_steering(
        &Trial { pair: &other, teacher: &teacher, student: &DenseMlp::from_mlp(random.mlp()), seed: 27 },
        &hand,
        (40, 30),
    )
    .unwrap();
    let median = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    };
    let (first, last) = (median(&drift.distance_ratio[0]), median(&drift.final_distances(false)));
    assert!(first > 1e-4 && last > 3.0 * first, "median distance {first} after one action, {last} after 30");
    // The same starts and codes for every student: the teacher's region flags agree.
    assert_eq!(drift.in_region, report.in_region);
}
