//! Pairs at the student's own states: each starts together at a posture the student reached,
//! and its teacher path is the reattached teacher decoded under the pair's own codes.

use tsl_pipeline::settings::Loaded;
use tsl_rng::Rng;
use tsl_transfer::decode_steered;

use super::own_state_pairs;
use crate::config::{Config, OwnStates};
use crate::task_tests::{random_decoder, transfer_to};

fn own(paths: usize) -> OwnStates {
    OwnStates { rounds: 1, steps: 1, paths, path_steps: 8, every: 2, students: vec![] }
}

#[test]
fn own_state_pairs_start_together_where_the_student_drifted() {
    let task = transfer_to("gen3");
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    let teacher = random_decoder(2 + nt, nt, 21);
    let student = random_decoder(2 + ns, ns, 22);
    let (horizon, code_steps) = (2, 2);
    let (pool, round) =
        own_state_pairs(&task, &teacher, &student, &own(32), (horizon, code_steps), &mut Rng::seed_from(3)).unwrap();
    assert!(pool.len() >= 16 && pool.len() == round.pairs, "{} pairs, {round:?}", pool.len());
    // A random student drifts off the teacher: the states are its own, not IK starts on its pose.
    assert!(round.gap_p50_mm > 1.0, "{round:?}");
    let width = 12 * (horizon + 1);
    for b in 0..pool.len() {
        let qs: Vec<f64> = pool.student[b * ns..(b + 1) * ns].iter().map(|&v| f64::from(v)).collect();
        let qt: Vec<f64> = pool.teacher[b * nt..(b + 1) * nt].iter().map(|&v| f64::from(v)).collect();
        let path = &pool.teacher_path[b * width..(b + 1) * width];
        let es = task.student.pose(&qs);
        let gap = (0..3).map(|i| (es.position[i] - f64::from(path[i])).powi(2)).sum::<f64>().sqrt();
        assert!(gap < 1e-5, "pair {b}: the reattached teacher is {gap} m off the student");
        // The path is the teacher decoded from its pair state under the pair's codes.
        let codes: Vec<Vec<f32>> = (0..horizon).map(|s| pool.codes[b * 2 * horizon + 2 * s..][..2].to_vec()).collect();
        let decoded = decode_steered(&teacher, &qt, &codes, nt, &task.teacher.motion);
        let end = task.teacher.pose(&decoded[horizon]);
        let last = &path[12 * horizon..12 * horizon + 3];
        let miss = (0..3).map(|i| (end.position[i] - f64::from(last[i])).powi(2)).sum::<f64>().sqrt();
        assert!(miss < 1e-5, "pair {b}: the teacher path ends {miss} m off its decoded end");
    }
}

/// `[own_states] students` names the students that take the rounds, and only students.
#[test]
fn own_states_apply_to_the_students_they_name() {
    let path = crate::task_tests::config_path();
    let text = std::fs::read_to_string(&path).unwrap();
    let config = Loaded::<Config>::parse(&text, &path).unwrap().config;
    let own = config.own_states.expect("the small config has [own_states]");
    assert!(own.applies_to("gen3") && !own.applies_to("ur5e"));
    assert!(!OwnStates { rounds: 0, ..own.clone() }.applies_to("gen3"));
    assert!(OwnStates { students: vec![], ..own }.applies_to("ur5e"));
    let unknown = Loaded::<Config>::parse(&text.replace("students = [\"gen3\"]", "students = [\"ur9\"]"), &path)
        .err()
        .map(|e| format!("{e:#}"))
        .unwrap_or_default();
    assert!(unknown.contains("[own_states] `students`") && unknown.contains("ur9"), "{unknown}");
    assert!(unknown.contains("tabletop-small.toml") && !unknown.contains('\n'), "{unknown}");
}
