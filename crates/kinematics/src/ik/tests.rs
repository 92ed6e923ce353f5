use super::*;

/// Deterministic uniform numbers so the tests need no rand crate.
struct Lcg(u64);
impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn arms() -> [PlanarChain; 2] {
    [
        PlanarChain::uniform(4, 1.0).unwrap(), // links 0.25
        PlanarChain::uniform(5, 1.0).unwrap(), // links 0.2
    ]
}

fn postures(n: usize) -> [Option<Posture>; 2] {
    [None, Some(Posture::uniform_bend(n, 0.3, 0.5))]
}

fn assert_reaches(arm: &PlanarChain, target: [f64; 2], q0: &[f64], posture: Option<&Posture>) {
    let tol = 1e-4 * arm.total_length();
    let sol = arm
        .solve_ik(IkTarget::Position(target), q0, posture, &IkOptions::default())
        .unwrap_or_else(|e| panic!("target {target:?} from {q0:?}: {e}"));
    assert!(sol.residual < tol);
    let err = dist(arm.effector(&sol.q), target);
    assert!(err < tol, "target {target:?}: error {err}");
}

#[test]
fn round_trips_from_offset_start() {
    let mut rng = Lcg(7);
    for arm in &arms() {
        let l = arm.total_length();
        let mut done = 0;
        while done < 60 {
            let q_true: Vec<f64> = (0..arm.dof()).map(|_| rng.range(-PI, PI)).collect();
            let target = arm.effector(&q_true);
            let r = dist(target, [0.0, 0.0]);
            if !(0.3 * l..=0.9 * l).contains(&r) {
                continue; // keep the annulus only
            }
            let q0: Vec<f64> = q_true.iter().map(|q| q + 0.3).collect();
            for posture in &postures(arm.dof()) {
                assert_reaches(arm, target, &q0, posture.as_ref());
            }
            done += 1;
        }
    }
}

#[test]
fn round_trips_from_fixed_bent_start() {
    let mut rng = Lcg(11);
    for arm in &arms() {
        let l = arm.total_length();
        let q0: Vec<f64> = (0..arm.dof()).map(|j| if j == 0 { 0.0 } else { 0.5 }).collect();
        for _ in 0..60 {
            let (r, a) = (rng.range(0.3 * l, 0.9 * l), rng.range(-PI, PI));
            let target = [r * a.cos(), r * a.sin()];
            for posture in &postures(arm.dof()) {
                assert_reaches(arm, target, &q0, posture.as_ref());
            }
        }
    }
}

#[test]
fn pose_targets_on_five_links() {
    let arm = PlanarChain::uniform(5, 1.0).unwrap();
    let mut rng = Lcg(3);
    let mut done = 0;
    while done < 50 {
        let q_true: Vec<f64> = (0..5).map(|_| rng.range(-PI, PI)).collect();
        let position = arm.effector(&q_true);
        if dist(position, [0.0, 0.0]) < 0.3 {
            continue;
        }
        // Shift by a full turn so the solver must wrap the angle error.
        let orientation = arm.orientation(&q_true) + 2.0 * PI;
        let q0: Vec<f64> = q_true.iter().map(|q| q - 0.3).collect();
        for posture in &postures(5) {
            let target = IkTarget::Pose { position, orientation, orientation_weight: 0.5 };
            let sol = arm.solve_ik(target, &q0, posture.as_ref(), &IkOptions::default()).unwrap();
            assert!(sol.residual < 1e-4);
            assert!(dist(arm.effector(&sol.q), position) < 1e-4);
            assert!(wrap_angle(arm.orientation(&sol.q) - orientation).abs() < 1e-4);
        }
        done += 1;
    }
}

/// The posture objective is not convex (the mirror-image curl is another local
/// minimum), so both starts bend the same way but differ otherwise.
#[test]
fn posture_makes_the_solution_unique() {
    let arm = PlanarChain::uniform(4, 1.0).unwrap();
    let posture = Posture::uniform_bend(4, 0.3, 0.5);
    let options = IkOptions::default();
    let starts = [[0.0, 0.5, 0.5, 0.5], [1.5, 0.1, 0.9, 0.2]];
    for target in [[0.6, 0.2], [-0.3, 0.5], [0.1, -0.7], [-0.5, -0.4]] {
        let [a, b] = starts.map(|q0| arm.solve_ik(IkTarget::Position(target), &q0, Some(&posture), &options).unwrap());
        for (x, y) in a.q.iter().zip(&b.q) {
            assert!(wrap_angle(x - y).abs() < 1e-3, "{:?} vs {:?}", a.q, b.q);
        }
        // Without the posture term the two starts end in different postures.
        let [c, d] = starts.map(|q0| arm.solve_ik(IkTarget::Position(target), &q0, None, &options).unwrap());
        assert!(c.q.iter().zip(&d.q).any(|(x, y)| wrap_angle(x - y).abs() > 1e-2));
    }
}

#[test]
fn unreachable_target_is_reported() {
    let arm = PlanarChain::uniform(4, 1.0).unwrap();
    let options = IkOptions::default();
    let result = arm.solve_ik(IkTarget::Position([1.5, 0.0]), &[0.1; 4], None, &options);
    match result {
        Err(KinematicsError::NotConverged { residual, iterations }) => {
            assert!(residual > 0.4);
            assert_eq!(iterations, options.max_iterations);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

/// Out of reach, the closest solution is the arm (nearly: damping slows the last of the stretch)
/// stretched towards the target; within reach it is the converged one.
#[test]
fn closest_solution_of_an_unreachable_target_points_at_it() {
    let arm = PlanarChain::uniform(4, 1.0).unwrap();
    let options = IkOptions::default();
    let target = [0.9, 1.2]; // 1.5 from the base
    let sol = arm.solve_ik_closest(IkTarget::Position(target), &[0.1; 4], None, &options).unwrap();
    let e = arm.effector(&sol.q);
    assert!(e[0].hypot(e[1]) > 0.98, "not stretched: {e:?}");
    assert!((e[1].atan2(e[0]) - target[1].atan2(target[0])).abs() < 0.01, "not towards the target: {e:?}");
    assert!((sol.residual - 0.5).abs() < 0.02 && (dist(e, target) - sol.residual).abs() < 1e-9, "{sol:?}");
    let pose = IkTarget::Pose { position: [0.5, 0.4], orientation: 0.7, orientation_weight: 1.0 };
    let closest = arm.solve_ik_closest(pose, &[0.1; 4], None, &options).unwrap();
    assert_eq!(Ok(closest.clone()), arm.solve_ik(pose, &[0.1; 4], None, &options));
    assert!(closest.residual < options.tolerance);
}

#[test]
fn bad_sizes_are_reported() {
    let arm = PlanarChain::uniform(4, 1.0).unwrap();
    let target = IkTarget::Position([0.5, 0.0]);
    let options = IkOptions::default();
    assert_eq!(arm.solve_ik(target, &[0.0; 3], None, &options), Err(KinematicsError::WrongDof { expected: 4, got: 3 }));
    let posture = Posture::uniform_bend(5, 0.3, 0.5);
    assert_eq!(
        arm.solve_ik(target, &[0.0; 4], Some(&posture), &options),
        Err(KinematicsError::WrongDof { expected: 4, got: 5 })
    );
}

#[test]
fn joint_velocity_tracks_the_task() {
    let arm = PlanarChain::uniform(4, 1.0).unwrap();
    let q = [0.3, 0.8, 0.7, 0.6];
    let posture = Posture::uniform_bend(4, -0.4, 1.0);
    let v = [0.1, -0.2];
    let plain = arm.joint_velocity(&q, &v, None, 1e-3);
    let with = arm.joint_velocity(&q, &v, Some(&posture), 1e-3);
    let jac = arm.jacobian(&q);
    let jv = apply(&jac, &plain);
    assert!(dist(jv, v) < 1e-3 * norm(&v), "{jv:?} vs {v:?}");
    let diff: Vec<f64> = with.iter().zip(&plain).map(|(a, b)| a - b).collect();
    assert!(norm(&diff) > 0.1, "posture term should move the joints");
    // Damping lets a sliver of order damping^2 / sigma^2 through.
    assert!(norm(&apply(&jac, &diff)) < 1e-4 * norm(&diff));

    // Pose rates: 3 task rows, and the posture still moves in the remaining null space.
    let v3 = [0.1, -0.2, 0.5];
    let plain = arm.joint_velocity(&q, &v3, None, 1e-3);
    let with = arm.joint_velocity(&q, &v3, Some(&posture), 1e-3);
    let jac = arm.pose_jacobian(&q);
    let jv = apply(&jac, &plain);
    assert!(norm(&[jv[0] - v3[0], jv[1] - v3[1], jv[2] - v3[2]]) < 1e-3 * norm(&v3));
    let diff: Vec<f64> = with.iter().zip(&plain).map(|(a, b)| a - b).collect();
    assert!(norm(&apply(&jac, &diff)) < 1e-4 * norm(&diff).max(1e-12));
}

#[test]
fn wrap_angle_range() {
    assert!((wrap_angle(PI) - PI).abs() < 1e-12);
    assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
    assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    assert!((wrap_angle(-0.1 - 4.0 * PI) + 0.1).abs() < 1e-12);
}

#[test]
fn uniform_bend_frees_the_base() {
    let p = Posture::uniform_bend(3, 0.3, 0.5);
    assert_eq!(p.rest, vec![0.0, 0.3, 0.3]);
    assert_eq!(p.weights, vec![0.0, 1.0, 1.0]);
    assert_eq!(p.gain, 0.5);
}

/// The residual is the one the solver reports, and a hand-computed norm off target.
#[test]
fn residual_is_the_solvers_task_error() {
    let chain = PlanarChain::new(vec![0.3, 0.3, 0.2]).unwrap();
    let target = IkTarget::Pose { position: [0.9, 0.2], orientation: 0.1, orientation_weight: 0.8 };
    // Out of reach (0.92 m > 0.8 m): the closest configuration keeps a residual.
    let found = chain.solve_ik_closest(target, &[0.2, 0.1, 0.0], None, &IkOptions::default()).unwrap();
    assert!(found.residual > 0.1);
    assert!((chain.residual(target, &found.q) - found.residual).abs() < 1e-12);
    // At q = 0 the tip is at (0.8, 0) with angle 0, and the angle error wraps.
    let expected = (0.1f64.powi(2) + 0.2f64.powi(2) + (0.8f64 * 0.1).powi(2)).sqrt();
    assert!((chain.residual(target, &[0.0; 3]) - expected).abs() < 1e-12);
    let turned =
        IkTarget::Pose { position: [0.8, 0.0], orientation: 0.1 + 2.0 * std::f64::consts::PI, orientation_weight: 0.8 };
    assert!((chain.residual(turned, &[0.0; 3]) - 0.08).abs() < 1e-12);
    assert!((chain.residual(IkTarget::Position([0.8, 0.3]), &[0.0; 3]) - 0.3).abs() < 1e-12);
}
