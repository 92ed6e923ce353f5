//! Tests on a ROS-style URDF (`fixtures/ros_arm.urdf`: xacro's output with transmissions,
//! `gazebo` and `ros2_control` tags, package:// meshes, a side branch and a gripper of mimic
//! joints): the arm is its stripped twin, and mimic joints follow their source in the FK (against
//! `k`, which couples them too), the Jacobian, the tensor FK and its gradient, the limits and IK.

use tsl_rng::Rng;

use super::tensor::pose_row;
use super::tensor_tests::{assert_gradient_matches_finite_differences, rows_f64, tensor_poses};
use super::tests::{assert_close, assert_jacobian_matches_finite_differences, random_q};
use super::{Pose, SpatialChain, SpatialIkOptions, SpatialIkTarget};

const ROS_ARM: &str = include_str!("../../fixtures/ros_arm.urdf");
const STRIPPED: &str = include_str!("../../fixtures/ros_arm_stripped.urdf");

fn ros_chain(tip: &str) -> SpatialChain {
    SpatialChain::from_urdf_str(ROS_ARM, "ros_arm.urdf", "base_link", tip).unwrap()
}

/// The tool frame by `k` at `chain`'s `q`. `k` couples mimic joints itself (one level deep):
/// each of its independent joints is set, by name, to the value the path gives it.
fn k_pose(chain: &SpatialChain, q: &[f64], tip: &str) -> Pose {
    let kchain = k::Chain::<f64>::from(urdf_rs::read_from_string(ROS_ARM).unwrap());
    let path: Vec<&str> = chain.joints().iter().filter(|j| j.kind.is_movable()).map(|j| j.name.as_str()).collect();
    let values = chain.path_values(q).unwrap();
    let value_of = |name: &str| path.iter().position(|n| *n == name).map(|i| values[i]);
    for node in kchain.iter() {
        // `joint()` holds the node's lock: take what is needed and let it go.
        let (name, movable) = {
            let joint = node.joint();
            (joint.name.clone(), joint.is_movable())
        };
        if !movable || node.mimic_parent().is_some() {
            continue;
        }
        node.set_joint_position(value_of(&name).unwrap_or(0.0)).unwrap();
    }
    kchain.update_transforms();
    let base = kchain.find_link("base_link").unwrap().world_transform().unwrap();
    let rel = base.inverse() * kchain.find_link(tip).unwrap().world_transform().unwrap();
    let m = rel.rotation.to_rotation_matrix();
    Pose {
        position: [rel.translation.x, rel.translation.y, rel.translation.z],
        rotation: std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])),
    }
}

#[test]
fn a_ros_generated_urdf_loads_as_its_stripped_twin() {
    let ros = ros_chain("tool0");
    let twin = SpatialChain::from_urdf_str(STRIPPED, "ros_arm_stripped.urdf", "base_link", "tool0").unwrap();
    assert_eq!(ros.dof(), 6);
    let names = |c: &SpatialChain| c.movable_joints().map(|j| j.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&ros), names(&twin));
    assert_eq!(ros.position_limits(), twin.position_limits());
    let mut rng = Rng::seed_from(40);
    for trial in 0..50 {
        let q = random_q(&ros, &mut rng);
        assert_close(&ros.fk(&q).unwrap(), &twin.fk(&q).unwrap(), 1e-9, &format!("trial {trial}"));
        assert_close(&ros.fk(&q).unwrap(), &k_pose(&ros, &q, "tool0"), 1e-9, &format!("k, trial {trial}"));
    }
}

#[test]
fn a_mimic_joint_is_not_a_dof_and_follows_its_source_on_the_path() {
    let left = ros_chain("left_fingertip");
    // Six arm joints and finger_joint; left_inner_finger_joint follows finger_joint (x -1).
    assert_eq!((left.dof(), left.movable_count()), (7, 8));
    assert_eq!(left.movable_joints().last().unwrap().name, "finger_joint");
    let values = left.path_values(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.25]).unwrap();
    assert_eq!(values[6..], [0.25, -0.25]);
    // finger_joint's own range is [0, 0.8]; its mimic's [-0.6, 0] keeps it in [0, 0.6], and the
    // mimic's 1 rad/s caps it (its own: 2 rad/s).
    assert_eq!(left.position_limits()[6], (0.0, 0.6));
    assert_eq!(left.velocity_limits()[6], 1.0);
    let mut rng = Rng::seed_from(41);
    for trial in 0..50 {
        let q = random_q(&left, &mut rng);
        assert_close(&left.fk(&q).unwrap(), &k_pose(&left, &q, "left_fingertip"), 1e-9, &format!("trial {trial}"));
    }
}

#[test]
fn joints_that_follow_a_source_off_the_path_follow_the_first_of_them() {
    // right_outer_knuckle_joint follows finger_joint (x 1, + 0.05), right_inner_finger_joint
    // follows it (x -1, + 0.1): both follow finger_joint, which is off this path.
    let right = ros_chain("right_fingertip");
    assert_eq!((right.dof(), right.movable_count()), (7, 8));
    assert_eq!(right.movable_joints().last().unwrap().name, "right_outer_knuckle_joint");
    let values = right.path_values(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3]).unwrap();
    assert!((values[7] - (-0.3 + 0.1)).abs() < 1e-15, "{values:?}");
    // The inner joint's [-0.5, 0.1] keeps the knuckle in [0, 0.6].
    let (lo, hi) = right.position_limits()[6];
    assert!(lo == 0.0 && (hi - 0.6).abs() < 1e-15, "{lo} {hi}");
    // `k` follows one level of mimic only, so the reference here is the same file without its
    // <mimic> tags (every joint free), at the values the coupled chain gives its joints.
    let free_text: String = ROS_ARM.lines().filter(|l| !l.contains("<mimic ")).collect::<Vec<_>>().join("\n");
    let free = SpatialChain::from_urdf_str(&free_text, "free.urdf", "base_link", "right_fingertip").unwrap();
    assert_eq!(free.dof(), 8);
    let mut rng = Rng::seed_from(42);
    for trial in 0..50 {
        let q = random_q(&right, &mut rng);
        let expected = free.fk(&right.path_values(&q).unwrap()).unwrap();
        assert_close(&right.fk(&q).unwrap(), &expected, 1e-12, &format!("trial {trial}"));
    }
}

#[test]
fn the_jacobian_and_the_tensor_fk_couple_mimic_joints() {
    for (seed, tip) in [(43, "left_fingertip"), (44, "right_fingertip")] {
        let chain = ros_chain(tip).with_tool([0.0, 0.01, 0.02], [0.1, 0.0, 0.0]);
        assert_jacobian_matches_finite_differences(&chain, seed);
        assert_gradient_matches_finite_differences(&chain, seed);
        let mut rng = Rng::seed_from(seed);
        let q = rows_f64(&chain, &mut rng, 16);
        for (b, row) in tensor_poses(&chain, &q, 16).iter().enumerate() {
            let plain = pose_row(&chain.fk(&q[b * 7..(b + 1) * 7]).unwrap());
            let worst = row.iter().zip(&plain).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-12, "{tip} row {b}: {worst:e}");
        }
    }
}

#[test]
fn ik_keeps_every_mimic_joint_within_its_own_limits() {
    let chain = ros_chain("left_fingertip");
    let own: Vec<(f64, f64)> =
        chain.joints().iter().filter(|j| j.kind.is_movable()).map(|j| j.limits.unwrap()).collect();
    let start = vec![0.0, -1.2, 1.0, -1.0, -1.5, 0.0, 0.3];
    let goal = chain.fk(&[0.2, -1.0, 1.2, -0.8, -1.3, 0.2, 0.5]).unwrap();
    // Pulled towards a posture with the fingers wide open: the IK must stop at the mimic's limit.
    let posture = Some((vec![0.0, -1.2, 1.0, -1.0, -1.5, 0.0, 0.8], vec![1.0; 7], 0.5));
    let options = SpatialIkOptions { max_iterations: 2000, posture, ..SpatialIkOptions::default() };
    let sol = chain.ik(&SpatialIkTarget::pose(goal), &start, &options).unwrap();
    assert!(sol.converged, "{sol:?}");
    for (k, (v, (lo, hi))) in chain.path_values(&sol.q).unwrap().iter().zip(&own).enumerate() {
        assert!(lo - 1e-12 <= *v && *v <= hi + 1e-12, "joint {k}: {v} outside [{lo}, {hi}]");
    }
}
