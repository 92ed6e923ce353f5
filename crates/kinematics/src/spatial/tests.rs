//! Tests of the spatial chains: FK against the `k` crate on the same URDF text, the geometric
//! Jacobian against finite differences of the FK, and IK on random reachable poses.

use std::path::Path;

use tsl_rng::Rng;

use super::math::{Pose, log_rotation, mat_mul, transpose};
use super::{SpatialChain, SpatialIkOptions, SpatialIkTarget};

/// A 6-dof arm: non-trivial rpy origins, a continuous joint, a prismatic joint, a tilted axis, and
/// fixed joints in the middle and before the tip; with the meshes and inertials real files carry.
pub(super) const ARM: &str = r#"<?xml version="1.0"?>
<robot name="test_arm">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="world"/>
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://test_arm/meshes/base.dae"/></geometry><material name="grey"/></visual>
    <collision><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="l1"/><link name="l2"/><link name="l2b"/><link name="l3"/><link name="l4"/>
  <link name="l5"/><link name="l6"/><link name="flange"/>
  <joint name="world_fix" type="fixed">
    <parent link="world"/><child link="base"/><origin xyz="0.3 -0.2 0.1" rpy="0 0 0.4"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0.1 -0.05 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="10" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0.02 0.05 0.2" rpy="-1.5708 0.2 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.0" upper="2.0" effort="10" velocity="2"/>
  </joint>
  <joint name="mid_fix" type="fixed">
    <parent link="l2"/><child link="l2b"/><origin xyz="0.3 0 0" rpy="0.2 0.1 -0.3"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="l2b"/><child link="l3"/><origin xyz="0.05 0 0.02" rpy="0 0.3 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.2" upper="0.3" effort="10" velocity="0.5"/>
  </joint>
  <joint name="j4" type="continuous">
    <parent link="l3"/><child link="l4"/><origin xyz="0.1 0.0 0.05" rpy="1.5708 0 0.2"/>
    <axis xyz="0 0.6 0.8"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="l4"/><child link="l5"/><origin xyz="0 -0.02 0.25" rpy="-1.2 0.4 0.7"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="2"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="l5"/><child link="l6"/><origin xyz="0.01 0 0.1" rpy="0.3 -0.6 0.1"/>
    <axis xyz="1 0 0"/><limit lower="-3.0" upper="3.0" effort="10" velocity="2"/>
  </joint>
  <joint name="flange_fix" type="fixed">
    <parent link="l6"/><child link="flange"/><origin xyz="0.08 0.01 -0.02" rpy="0.5 0.2 -0.4"/>
  </joint>
</robot>
"#;

pub(super) fn arm() -> SpatialChain {
    SpatialChain::from_urdf_str(ARM, "test_arm.urdf", "base", "flange").unwrap()
}

/// A configuration drawn uniformly within the limits (continuous joints in [-pi, pi]).
pub(super) fn random_q(chain: &SpatialChain, rng: &mut Rng) -> Vec<f64> {
    let pi = std::f64::consts::PI;
    chain.position_limits().into_iter().map(|(lo, hi)| rng.uniform(lo.max(-pi), hi.min(pi))).collect()
}

/// The tip in the base frame according to `k`, with movable joints set by name from `chain`'s `q`.
pub(super) fn k_tip_in_base(kchain: &k::Chain<f64>, chain: &SpatialChain, q: &[f64], base: &str, tip: &str) -> Pose {
    let names: Vec<&str> = chain.movable_joints().map(|j| j.name.as_str()).collect();
    let positions: Vec<f64> = kchain
        .iter_joints()
        .filter(|j| j.is_movable())
        .map(|j| names.iter().position(|n| *n == j.name).map_or(0.0, |i| q[i]))
        .collect();
    kchain.set_joint_positions_unchecked(&positions);
    kchain.update_transforms();
    let serial = k::SerialChain::from_end(kchain.find_link(tip).unwrap());
    let end = serial.end_transform();
    let base_iso = kchain.find_link(base).unwrap().world_transform().unwrap();
    let rel = base_iso.inverse() * end;
    let m = rel.rotation.to_rotation_matrix();
    Pose {
        position: [rel.translation.x, rel.translation.y, rel.translation.z],
        rotation: std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])),
    }
}

pub(super) fn assert_close(a: &Pose, b: &Pose, tol: f64, what: &str) {
    for i in 0..3 {
        assert!((a.position[i] - b.position[i]).abs() < tol, "{what}: position {:?} vs {:?}", a.position, b.position);
        for j in 0..3 {
            let d = (a.rotation[i][j] - b.rotation[i][j]).abs();
            assert!(d < tol, "{what}: rotation {:?} vs {:?}", a.rotation, b.rotation);
        }
    }
}

/// Compares FK with `k` at 50 random in-limit configurations; returns the dof.
fn compare_with_k(text: &str, file: &str, base: &str, tip: &str, seed: u64) -> usize {
    let chain = SpatialChain::from_urdf_str(text, file, base, tip).unwrap();
    let kchain = k::Chain::<f64>::from(urdf_rs::read_from_string(text).unwrap());
    let mut rng = Rng::seed_from(seed);
    for trial in 0..50 {
        let q = random_q(&chain, &mut rng);
        let ours = chain.fk(&q).unwrap();
        let theirs = k_tip_in_base(&kchain, &chain, &q, base, tip);
        assert_close(&ours, &theirs, 1e-9, &format!("{file} trial {trial} q={q:?}"));
    }
    chain.dof()
}

#[test]
fn spatial_fk_matches_k_on_test_arm() {
    assert_eq!(compare_with_k(ARM, "test_arm.urdf", "base", "flange", 1), 6);
    // From the root link, so the fixed joint above the base is on the path too.
    assert_eq!(compare_with_k(ARM, "test_arm.urdf", "world", "l5", 2), 5);
}

#[test]
fn spatial_fk_matches_k_on_robot_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let cases = [("panda.urdf", "panda_link0", "panda_link8"), ("ur5e.urdf", "base_link", "tool0")];
    let cases = cases.into_iter().chain([("gen3.urdf", "base_link", "end_effector_link")]);
    for (seed, (file, base, tip)) in cases.enumerate() {
        let path = root.join(file);
        let Ok(text) = std::fs::read_to_string(&path) else {
            eprintln!("skipping {file}: not present");
            continue;
        };
        SpatialChain::from_urdf_file(&path, base, tip).unwrap();
        let dof = compare_with_k(&text, file, base, tip, 10 + seed as u64);
        eprintln!("{file}: {dof} dof match k");
    }
}

#[test]
fn spatial_tool_and_base_frames_compose() {
    let chain = arm();
    let q = [0.3, -0.4, 0.05, 1.0, 0.7, -0.2];
    let plain = chain.fk(&q).unwrap();
    let (base, tool) =
        (Pose::from_xyz_rpy([1.0, 2.0, 0.5], [0.1, 0.2, 0.3]), Pose::from_xyz_rpy([0.0, 0.0, 0.1], [0.0, 1.0, 0.0]));
    let moved = chain.clone().with_base([1.0, 2.0, 0.5], [0.1, 0.2, 0.3]).with_tool([0.0, 0.0, 0.1], [0.0, 1.0, 0.0]);
    assert_close(&moved.fk(&q).unwrap(), &base.compose(&plain).compose(&tool), 1e-12, "base * fk * tool");
}

#[test]
fn spatial_jacobian_matches_finite_differences() {
    let chain = arm().with_base([0.1, 0.0, 0.2], [0.0, 0.3, 0.0]).with_tool([0.0, 0.05, 0.1], [0.2, 0.0, 0.0]);
    assert_jacobian_matches_finite_differences(&chain, 3);
}

/// The geometric Jacobian of `chain` against central differences of its FK at 20 random
/// in-limit configurations.
pub(super) fn assert_jacobian_matches_finite_differences(chain: &SpatialChain, seed: u64) {
    let mut rng = Rng::seed_from(seed);
    let h = 1e-6;
    for _ in 0..20 {
        let q = random_q(chain, &mut rng);
        let jac = chain.jacobian(&q).unwrap();
        for c in 0..chain.dof() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[c] += h;
            qm[c] -= h;
            let (p, m) = (chain.fk(&qp).unwrap(), chain.fk(&qm).unwrap());
            // Angular velocity: the world-frame rotation vector of R(q+h) R(q-h)^T over 2h.
            let w = log_rotation(&mat_mul(&p.rotation, &transpose(&m.rotation)));
            for r in 0..3 {
                let v = (p.position[r] - m.position[r]) / (2.0 * h);
                assert!((jac[r][c] - v).abs() < 1e-6, "linear row {r} col {c}: {} vs {v}", jac[r][c]);
                assert!((jac[r + 3][c] - w[r] / (2.0 * h)).abs() < 1e-6, "angular row {r} col {c}");
            }
        }
    }
}

#[test]
fn spatial_ik_reaches_random_poses_within_limits() {
    let chain = arm();
    let rest = vec![0.0, 0.5, 0.0, 0.0, 0.5, 0.0];
    let options = SpatialIkOptions {
        max_iterations: 2000,
        position_tolerance: 1e-8,
        orientation_tolerance: 1e-8,
        posture: Some((rest.clone(), vec![1.0; 6], 0.1)),
        ..SpatialIkOptions::default()
    };
    let mut rng = Rng::seed_from(4);
    let limits = chain.position_limits();
    let mut failed = Vec::new();
    for trial in 0..30 {
        // Targets 30% of the way from rest to a random in-limit configuration: a local solver from
        // one fixed start misses about 40% of targets drawn over the full range (other basins).
        let q_goal: Vec<f64> = rest.iter().zip(random_q(&chain, &mut rng)).map(|(r, a)| r + 0.3 * (a - r)).collect();
        let goal = chain.fk(&q_goal).unwrap();
        let sol = chain.ik(&SpatialIkTarget::pose(goal), &rest, &options).unwrap();
        if !sol.converged {
            failed.push(format!("trial {trial}: {sol:?}"));
            continue;
        }
        let reached = chain.fk(&sol.q).unwrap();
        let dp = (0..3).map(|i| (reached.position[i] - goal.position[i]).powi(2)).sum::<f64>().sqrt();
        let dr = reached.rotation_error_to(&goal);
        assert!(dp < 1e-6 && dr.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-6, "trial {trial}");
        assert!(sol.q.iter().zip(&limits).all(|(v, (lo, hi))| lo <= v && v <= hi), "trial {trial}: out of limits");
    }
    assert!(failed.is_empty(), "{} of 30 did not converge:\n{}", failed.len(), failed.join("\n"));
}

#[test]
fn spatial_ik_clamps_to_limits_and_refuses_wrong_lengths() {
    let chain = arm();
    // An unreachable target pulls joints against their limits; every iterate stays inside.
    let far = Pose::from_xyz_rpy([5.0, 5.0, 5.0], [0.0; 3]);
    let target = SpatialIkTarget { pose: far, position_weight: 1.0, orientation_weight: 0.0 };
    let sol = chain.ik(&target, &[0.0; 6], &SpatialIkOptions::default()).unwrap();
    assert!(!sol.converged);
    let limits = chain.position_limits();
    assert!(sol.q.iter().zip(&limits).all(|(v, (lo, hi))| lo <= v && v <= hi), "{:?}", sol.q);
    assert!((sol.q[2] - 0.3).abs() < 1e-9, "the prismatic joint extends to its upper limit: {:?}", sol.q);
    let wrong = crate::KinematicsError::WrongDof { expected: 6, got: 5 };
    assert_eq!(chain.ik(&target, &[0.0; 5], &SpatialIkOptions::default()), Err(wrong.clone()));
    assert_eq!(chain.fk(&[0.0; 5]), Err(wrong.clone()));
    let bad_posture = SpatialIkOptions { posture: Some((vec![0.0; 5], vec![1.0; 6], 0.1)), ..Default::default() };
    assert_eq!(chain.ik(&target, &[0.0; 6], &bad_posture), Err(wrong));
}
