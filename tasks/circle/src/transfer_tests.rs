use burn::tensor::Device;
use tsl_arm_task::Trial;
use tsl_envs::Arm;
use tsl_models::{Decoder, DenseMlp, DeviceKind, MlpShape, OptimConfig, Silent};
use tsl_planar_task::PlanarRegion;
use tsl_planar_task::drift::evaluate_drift;
use tsl_planar_task::transfer::{DISTANCE_RATIO, PoolConfig};
use tsl_rng::Rng;
use tsl_transfer::testing::{device_rng, small_transfer};
use tsl_transfer::{GradientKind, StartPool, TransferConfig, TransferTask, train_student};

use crate::CircleTransfer;
use crate::env::CircleTask;

pub(crate) fn cpu() -> Device {
    DeviceKind::Ndarray.device().unwrap()
}

pub(crate) fn arms() -> (CircleTask, Arm, Arm) {
    let task = CircleTask::paper();
    let teacher = Arm::new("5r", vec![0.2; 5], None, task.middle_radius(), 1.0).unwrap();
    let student = Arm::new("4r", vec![0.25; 4], None, task.middle_radius(), 1.0).unwrap();
    (task, teacher, student)
}

fn circle(pool: PoolConfig) -> CircleTransfer {
    let (region, teacher, student) = arms();
    CircleTransfer::new(region, teacher, student, pool)
}

pub(crate) fn random_teacher(seed: u64) -> Decoder {
    let device = cpu();
    let _rng = device_rng();
    device.seed(seed);
    Decoder::new(&MlpShape::new(7, &[16, 16], 5), &device)
}

fn start_pool(
    teacher: &DenseMlp,
    size: usize,
    burn_in_steps: usize,
    posture_noise: f64,
    horizon: usize,
    seed: u64,
) -> StartPool {
    circle(PoolConfig { size, burn_in_steps, posture_noise, steering: None })
        .start_pairs(teacher, horizon, &mut Rng::seed_from(seed))
        .unwrap()
}

#[test]
fn pool_pairs_start_together_with_varied_student_postures() {
    let (_, teacher_arm, student_arm) = arms();
    let teacher = DenseMlp::from_mlp(random_teacher(1).mlp());
    let pool = start_pool(&teacher, 64, 4, 0.2, 2, 3);
    assert_eq!(pool.len(), 64);
    assert_eq!(pool.teacher_path.len(), 64 * 3 * 2);
    let same_pool_no_noise = start_pool(&teacher, 64, 4, 0.0, 2, 3);
    let mut posture_changes = 0.0;
    for b in 0..64 {
        let qt: Vec<f64> = pool.teacher[b * 5..(b + 1) * 5].iter().map(|&v| v as f64).collect();
        let qs: Vec<f64> = pool.student[b * 4..(b + 1) * 4].iter().map(|&v| v as f64).collect();
        let (et, es) = (teacher_arm.chain.effector(&qt), student_arm.chain.effector(&qs));
        assert!((et[0] - es[0]).hypot(et[1] - es[1]) < 1e-5, "pair {b} starts apart");
        // The stored path starts at the teacher's effector.
        assert!((pool.teacher_path[b * 6] as f64 - et[0]).abs() < 1e-5);
        let quiet_qs = &same_pool_no_noise.student[b * 4..(b + 1) * 4];
        posture_changes += qs.iter().zip(quiet_qs).map(|(a, c)| (a - *c as f64).abs()).sum::<f64>();
    }
    assert!(posture_changes / 64.0 > 0.05, "the posture noise left no trace: {posture_changes}");
}

#[test]
fn a_student_identical_to_the_teacher_does_not_drift() {
    let (region, teacher_arm, _) = arms();
    let teacher = DenseMlp::from_mlp(random_teacher(4).mlp());
    let same = CircleTransfer::new(
        region,
        teacher_arm.clone(),
        teacher_arm,
        PoolConfig { size: 1, burn_in_steps: 0, posture_noise: 0.0, steering: None },
    );
    let report =
        evaluate_drift(&Trial { pair: &same, teacher: &teacher, student: &teacher, seed: 5 }, (50, 10), 2).unwrap();
    assert!(report.distance_ratio.iter().all(|d| *d < 1e-5), "{:?}", &report.distance_ratio[..5]);
    assert!(report.travel_ratio.iter().all(|t| *t > 0.0));
    assert_eq!(report.examples.len(), 2);
    assert_eq!(report.examples[0].teacher.len(), 11);
}

#[test]
fn tsl_training_reduces_the_drift() {
    let task = circle(PoolConfig { size: 512, burn_in_steps: 2, posture_noise: 0.05, steering: None });
    let teacher = DenseMlp::from_mlp(random_teacher(6).mlp());
    let pool = start_pool(&teacher, 512, 2, 0.05, 2, 7);
    let transfer = small_transfer();
    let device = cpu().autodiff();
    let (student, history) = {
        let _rng = device_rng();
        train_student(&task, &pool, &transfer, &device, 8, &mut Silent).unwrap()
    };
    let early: f64 = history[..10].iter().map(|r| r.part(DISTANCE_RATIO)).sum::<f64>() / 10.0;
    let late: f64 = history[140..].iter().map(|r| r.part(DISTANCE_RATIO)).sum::<f64>() / 10.0;
    assert!(late < 0.3 * early, "training distance {early} -> {late}");
    let trained = evaluate_drift(
        &Trial { pair: &task, teacher: &teacher, student: &DenseMlp::from_mlp(student.mlp()), seed: 9 },
        (100, 5),
        0,
    )
    .unwrap();
    let untrained = {
        let _rng = device_rng();
        device.seed(10);
        Decoder::new(&student.shape(), &device)
    };
    let baseline = evaluate_drift(
        &Trial { pair: &task, teacher: &teacher, student: &DenseMlp::from_mlp(untrained.mlp()), seed: 9 },
        (100, 5),
        0,
    )
    .unwrap();
    let median = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    };
    assert!(median(&trained.distance_ratio) < 0.5 * median(&baseline.distance_ratio));
}

#[test]
fn a_pool_for_another_horizon_is_refused() {
    let task = circle(PoolConfig { size: 8, burn_in_steps: 0, posture_noise: 0.0, steering: None });
    let teacher = DenseMlp::from_mlp(random_teacher(11).mlp());
    let pool = start_pool(&teacher, 8, 0, 0.0, 1, 12);
    let transfer = TransferConfig {
        steps: 1,
        batch: 8,
        horizon: 3,
        alpha_task: 1.0,
        hidden: vec![8],
        optim: OptimConfig { lr: 1e-3, weight_decay: 0.0, lr_final_ratio: 1.0, grad_clip_norm: None, threads: 1 },
        gradient: GradientKind::Autodiff,
    };
    let err = train_student(&task, &pool, &transfer, &cpu().autodiff(), 1, &mut Silent).unwrap_err().to_string();
    assert!(err.contains("horizon"), "{err}");
}
