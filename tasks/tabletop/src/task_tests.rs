//! Tests of the tabletop task on the shipped robot files: the expert holds the pose within the
//! limits, start pairs coincide, and a short TSL run beats a random student; config errors name
//! the file and the field.

use std::path::{Path, PathBuf};

use burn::module::Module;
use tsl_arm_task::Trial;
use tsl_models::{Decoder, DenseMlp, DeviceKind, MlpShape, Silent};
use tsl_pipeline::settings::Loaded;
use tsl_rng::Rng;
use tsl_transfer::testing::{device_rng, small_transfer};
use tsl_transfer::{TransferConfig, TransferTask, train_student};

use crate::config::{Arms, Config};
use crate::drift::evaluate_drift;
use crate::limits::LimitCounter;
use crate::pose_loss::geodesic_angle;
use crate::transfer::TabletopTransfer;

pub(crate) fn config_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/tabletop-small.toml")
}

fn loaded() -> (Config, Arms) {
    let path = config_path();
    let config: Loaded<Config> = Loaded::load(&path).unwrap();
    let arms = Arms::load(&config.config, &path).unwrap();
    (config.config, arms)
}

pub(crate) fn transfer_to(student: &str) -> TabletopTransfer {
    let (config, arms) = loaded();
    TabletopTransfer {
        region: config.region.clone(),
        teacher: arms.teacher.clone(),
        student: arms.student(student).unwrap().clone(),
        pool: config.pool.clone(),
        length_scale: config.pose_loss.length_scale,
        limit_weight: config.pose_loss.limit_weight,
        posture_weight: config.pose_loss.posture_weight,
        posture_gain: config.pose_loss.posture_gain,
    }
}

pub(crate) fn random_decoder(input: usize, output: usize, seed: u64) -> DenseMlp {
    let device = DeviceKind::Ndarray.device().unwrap();
    let _rng = device_rng();
    device.seed(seed);
    DenseMlp::from_mlp(Decoder::new(&MlpShape::new(input, &[32, 32], output), &device).mlp())
}

#[test]
fn the_expert_moves_in_the_plane_pointing_down_within_the_limits() {
    let (config, arms) = loaded();
    let (region, arm) = (&config.region, &arms.teacher);
    let counter = LimitCounter::default();
    let (states, actions) = config.expert.rollout(region, arm, &mut Rng::seed_from(4), &counter).unwrap();
    let n = arm.dof();
    let steps = states.len() / n;
    let mut travelled = 0.0;
    for t in 0..steps {
        let pose = arm.pose(&states[t * n..(t + 1) * n]);
        assert!((pose.position[2] - region.z()).abs() < 2e-4, "step {t}: height {}", pose.position[2]);
        assert!(geodesic_angle(&pose.rotation, &region.down()) < 1e-3, "step {t}: tilted");
        let r = pose.position[0].hypot(pose.position[1]);
        assert!((region.inner_radius - 0.01..=region.outer_radius + 0.01).contains(&r), "step {t}: r = {r}");
        assert!(actions[t * n..(t + 1) * n].iter().all(|a| a.abs() <= config.expert.speed_margin + 1e-9));
        if t > 0 {
            let before = arm.pose(&states[(t - 1) * n..t * n]).position;
            travelled += (0..2).map(|i| (pose.position[i] - before[i]).powi(2)).sum::<f64>().sqrt();
        }
    }
    assert_eq!(counter.counts(), (0, 0), "the expert met a limit");
    let mean = travelled / (steps - 1) as f64;
    let expected = config.expert.speed * region.dt;
    assert!((mean - expected).abs() < 0.1 * expected, "mean step {mean} m, expected {expected}");
}

fn pool_for(task: &TabletopTransfer, teacher: &DenseMlp, size: usize, seed: u64) -> tsl_transfer::StartPool {
    let pool = crate::config::PoolConfig { size, ..task.pool.clone() };
    TabletopTransfer { pool, ..task.clone() }.start_pairs(teacher, 2, &mut Rng::seed_from(seed)).unwrap()
}

/// The students' start postures (f64) and whether each pair's gripper poses coincide.
fn check_pairs(task: &TabletopTransfer, pool: &tsl_transfer::StartPool) -> Vec<Vec<f64>> {
    let ns = task.student.dof();
    let limits = task.student.chain.position_limits();
    (0..pool.len())
        .map(|b| {
            let qs: Vec<f64> = pool.student[b * ns..(b + 1) * ns].iter().map(|&v| f64::from(v)).collect();
            let es = task.student.pose(&qs);
            let path = &pool.teacher_path[b * 36..b * 36 + 12];
            let gap = (0..3).map(|i| (es.position[i] - f64::from(path[i])).powi(2)).sum::<f64>().sqrt();
            assert!(gap < 1e-5, "{} pair {b}: {gap} m apart", task.student.name);
            assert!(qs.iter().zip(&limits).all(|(q, (lo, hi))| (*lo..=*hi).contains(q)), "out of limits");
            qs
        })
        .collect()
}

/// Start pairs coincide in pose for both students, and the Gen3's posture noise survives in its
/// null space: the same targets, other postures.
#[test]
fn start_pairs_coincide_and_the_redundant_student_varies_its_posture() {
    for student in ["ur5e", "gen3"] {
        let task = transfer_to(student);
        let teacher = random_decoder(2 + task.teacher.dof(), task.teacher.dof(), 1);
        let pool = pool_for(&task, &teacher, 48, 3);
        assert_eq!((pool.len(), pool.teacher_path.len(), pool.unreachable), (48, 48 * 3 * 12, 0), "{student}");
        let noisy = check_pairs(&task, &pool);
        if student == "gen3" {
            let mut plain_arm = task.student.clone();
            plain_arm.posture_noise = 0.0;
            let plain_task = TabletopTransfer { student: plain_arm, ..task.clone() };
            let plain = check_pairs(&plain_task, &pool_for(&plain_task, &teacher, 48, 3));
            let moved: f64 = noisy.iter().flatten().zip(plain.iter().flatten()).map(|(a, b)| (a - b).abs()).sum();
            let per_joint = moved / (48.0 * 7.0);
            assert!(per_joint > 0.02, "the noise did not move the postures: {per_joint} rad per joint");
        }
    }
}

/// A short TSL run brings the UR5e's gripper much closer to the teacher's than a random student
/// does (the UR5e: its velocity limits exceed the Panda's, so it can follow even the fast motions
/// of this random teacher).
#[test]
fn a_short_transfer_beats_a_random_student() {
    let task = transfer_to("ur5e");
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    let teacher = random_decoder(2 + nt, nt, 2);
    let pool = TabletopTransfer { pool: crate::config::PoolConfig { size: 1024, ..task.pool.clone() }, ..task.clone() }
        .start_pairs(&teacher, 2, &mut Rng::seed_from(5))
        .unwrap();
    let device = DeviceKind::Ndarray.device().unwrap().autodiff();
    let (student, history) = {
        let _rng = device_rng();
        train_student(&task, &pool, &TransferConfig { steps: 400, ..small_transfer() }, &device, 7, &mut Silent)
            .unwrap()
    };
    assert!(history.last().unwrap().loss < history[0].loss);
    let trained = DenseMlp::from_mlp(student.valid().mlp());
    let random = random_decoder(2 + ns, ns, 8);
    let p50 = |d: &DenseMlp| {
        let mut r = evaluate_drift(&Trial { pair: &task, teacher: &teacher, student: d, seed: 11 }, (64, 5), 0)
            .unwrap()
            .position_m;
        r.sort_by(f64::total_cmp);
        r[32]
    };
    let (ours, theirs) = (p50(&trained), p50(&random));
    assert!(ours * 3.0 < theirs, "trained p50 {ours} m vs random {theirs} m");
}

#[test]
fn config_errors_name_the_file_and_the_field() {
    let text = std::fs::read_to_string(config_path()).unwrap();
    let path = config_path();
    let open = |text: &str| -> String {
        let config: Config = match Loaded::<Config>::parse(text, &path) {
            Ok(c) => c.config,
            Err(e) => return format!("{e:#}"),
        };
        Arms::load(&config, &path).err().map(|e| format!("{e:#}")).unwrap_or_default()
    };
    let missing = open(&text.replace("../robots/ur5e.urdf", "../robots/nope.urdf"));
    assert!(missing.contains("tabletop-small.toml") && missing.contains("[students.ur5e] `urdf`"), "{missing}");
    assert!(missing.contains("nope.urdf") && !missing.contains('\n'), "{missing}");
    let dof = open(&text.replacen("ready = [0.0, 0.3286, 0.0, -2.1276, 0.0, 2.4562, 0.7854]", "ready = [0.0]", 1));
    assert!(dof.contains("[teacher] `ready`") && dof.contains("7 independent joints"), "{dof}");
    let tip = open(&text.replace("tip_link = \"tool0\"", "tip_link = \"tool9\""));
    assert!(tip.contains("[students.ur5e] `urdf`") && tip.contains("tool9"), "{tip}");
    let unknown = open(&text.replace("posture_noise = 0.1", "posture_nose = 0.1"));
    assert!(unknown.contains("posture_nose"), "{unknown}");
}

/// An arm whose table gives no `ready` gets the posture `ready::find_ready` finds, recorded with
/// it; one that cannot reach the region says so, naming the table.
#[test]
fn an_arm_without_a_ready_posture_gets_one_found_over_the_region() {
    let text = std::fs::read_to_string(config_path()).unwrap();
    let path = config_path();
    let given = "ready = [-0.2340, -1.3136, 1.7730, -2.0302, -1.5708, -1.8048]";
    assert!(text.contains(given), "the test's edit does not apply");
    let without = text.replacen(given, "", 1);
    let config = Loaded::<Config>::parse(&without, &path).unwrap().config;
    let arms = Arms::load(&config, &path).unwrap();
    let ur5e = arms.student("ur5e").unwrap();
    let found = ur5e.found_ready.as_ref().expect("found, and recorded");
    assert_eq!(found.q, ur5e.ready);
    assert!(arms.student("gen3").unwrap().found_ready.is_none(), "the Gen3's table gives its own");
    let region = &config.region;
    let middle = 0.5 * (region.inner_radius + region.outer_radius);
    let pose = ur5e.pose(&ur5e.ready);
    assert!(
        (pose.position[0].hypot(pose.position[1]) - middle).abs() < 1e-6
            && (pose.position[2] - region.z()).abs() < 1e-6
    );
    let far = without.replacen("outer_radius = ", "outer_radius = 3.5 #", 1).replacen(
        "inner_radius = ",
        "inner_radius = 3.0 #",
        1,
    );
    let config = Loaded::<Config>::parse(&far, &path).unwrap().config;
    let err = Arms::load(&config, &path).err().map(|e| format!("{e:#}")).unwrap_or_default();
    assert!(err.contains("[students.ur5e] `ready`: no ready posture found") && !err.contains('\n'), "{err}");
}

/// `[pool.students.NAME]` changes that student's pool only, and names only students.
#[test]
fn a_students_pool_changes_apply_to_it_alone() {
    let text = std::fs::read_to_string(config_path()).unwrap();
    let path = config_path();
    let with = text.replace("[eval]", "[pool.students.ur5e]\nsteered_share = 0.25\nburn_in_steps = 30\n\n[eval]");
    let config = Loaded::<Config>::parse(&with, &path).unwrap().config;
    let (ur5e, gen3) = (config.pool.for_student("ur5e"), config.pool.for_student("gen3"));
    assert_eq!((ur5e.steered_share, ur5e.burn_in_steps), (0.25, 30));
    assert_eq!((gen3.steered_share, gen3.burn_in_steps), (config.pool.steered_share, config.pool.burn_in_steps));
    assert!(ur5e.students.is_empty() && gen3.students.is_empty());
    let unknown = Loaded::<Config>::parse(&with.replace("[pool.students.ur5e]", "[pool.students.ur9]"), &path)
        .err()
        .map(|e| format!("{e:#}"))
        .unwrap_or_default();
    assert!(unknown.contains("[pool.students.ur9]") && unknown.contains("tabletop-small.toml"), "{unknown}");
}
