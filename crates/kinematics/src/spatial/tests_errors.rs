//! Tests that each URDF loading error is one line naming the file and the joint or link.

use super::SpatialChain;
use super::tests::ARM;
use crate::KinematicsError;

const FILE: &str = "broken_arm.urdf";

/// Loads `text` from base to flange and returns the error message, checking it is one line
/// naming the file and every string in `names`.
fn message(text: &str, base: &str, tip: &str, names: &[&str]) -> (KinematicsError, String) {
    let err = SpatialChain::from_urdf_str(text, FILE, base, tip).expect_err("loading should fail");
    let msg = err.to_string();
    assert!(!msg.contains('\n'), "not one line: {msg}");
    assert!(msg.starts_with(FILE), "does not name the file: {msg}");
    for name in names {
        assert!(msg.contains(&format!("'{name}'")), "does not name '{name}': {msg}");
    }
    (err, msg)
}

fn edited(from: &str, to: &str) -> String {
    assert!(ARM.contains(from), "test edit does not apply: {from}");
    ARM.replacen(from, to, 1)
}

#[test]
fn spatial_error_floating_and_planar_joints() {
    for kind in ["floating", "planar"] {
        let text = edited(r#"<joint name="j4" type="continuous">"#, &format!(r#"<joint name="j4" type="{kind}">"#));
        let (err, msg) = message(&text, "base", "flange", &["j4"]);
        assert!(matches!(err, KinematicsError::UnsupportedJoint { .. }) && msg.contains(kind), "{msg}");
    }
    // Off the path it does not matter.
    let text = edited(r#"<joint name="j6" type="revolute">"#, r#"<joint name="j6" type="floating">"#);
    assert_eq!(SpatialChain::from_urdf_str(&text, FILE, "base", "l4").unwrap().dof(), 4);
}

#[test]
fn spatial_error_missing_links() {
    let (err, _) = message(ARM, "nowhere", "flange", &["nowhere"]);
    assert!(matches!(err, KinematicsError::MissingLink { role: "base", .. }));
    let (err, _) = message(ARM, "base", "nothing", &["nothing"]);
    assert!(matches!(err, KinematicsError::MissingLink { role: "tip", .. }));
}

#[test]
fn spatial_error_tip_not_below_base() {
    let (err, _) = message(ARM, "l4", "l2", &["l4", "l2", "world"]);
    assert!(matches!(err, KinematicsError::TipNotBelowBase { .. }));
}

#[test]
fn spatial_error_loop() {
    // Links a and b are each other's parent; walking up from a comes back to a.
    let extra = r#"<link name="a"/><link name="b"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>
</robot>"#;
    let (err, _) = message(&ARM.replace("</robot>", extra), "base", "a", &["a"]);
    assert!(matches!(err, KinematicsError::Loop { .. }));
}

#[test]
fn spatial_error_non_finite_numbers() {
    let cases = [
        (r#"xyz="0.02 0.05 0.2""#, r#"xyz="0.02 nan 0.2""#, "j2", "origin xyz"),
        (r#"rpy="-1.2 0.4 0.7""#, r#"rpy="-1.2 inf 0.7""#, "j5", "origin rpy"),
        (r#"<axis xyz="0 0.6 0.8"/>"#, r#"<axis xyz="0 NaN 0.8"/>"#, "j4", "axis"),
        (r#"lower="-2.5""#, r#"lower="-inf""#, "j5", "position limit"),
        (r#"velocity="0.5""#, r#"velocity="nan""#, "j3", "velocity limit"),
        (r#"rpy="0.5 0.2 -0.4""#, r#"rpy="0.5 -inf -0.4""#, "flange_fix", "origin rpy"),
    ];
    for (from, to, joint, field) in cases {
        let (err, msg) = message(&edited(from, to), "base", "flange", &[joint]);
        assert!(matches!(err, KinematicsError::NonFinite { .. }) && msg.contains(field), "{msg}");
    }
}

#[test]
fn spatial_error_zero_axis() {
    let (err, _) = message(&edited(r#"<axis xyz="0 0.6 0.8"/>"#, r#"<axis xyz="0 0 0"/>"#), "base", "flange", &["j4"]);
    assert!(matches!(err, KinematicsError::ZeroAxis { .. }));
}

#[test]
fn spatial_error_lower_above_upper() {
    let (err, _) =
        message(&edited(r#"lower="-0.2" upper="0.3""#, r#"lower="0.4" upper="0.3""#), "base", "flange", &["j3"]);
    assert!(matches!(err, KinematicsError::BadLimits { .. }));
}

#[test]
fn spatial_error_two_parents() {
    let text = ARM.replace(
        "</robot>",
        r#"<joint name="extra" type="fixed"><parent link="base"/><child link="l3"/></joint></robot>"#,
    );
    let (err, _) = message(&text, "base", "flange", &["l3", "j3", "extra"]);
    assert!(matches!(err, KinematicsError::TwoParents { .. }));
}

#[test]
fn spatial_error_malformed_xml() {
    let (err, msg) = message(&ARM.replacen("</joint>", "</joint", 1), "base", "flange", &[]);
    assert!(matches!(err, KinematicsError::MalformedUrdf { .. }), "{msg}");
    let (err, _) =
        message("<robot name=\"x\"><link name=\"a\"/><joint name=\"j\" type=\"fixed\"></robot>", "a", "a", &[]);
    assert!(matches!(err, KinematicsError::MalformedUrdf { .. }));
    let missing = SpatialChain::from_urdf_file("no_such_dir/arm.urdf", "base", "flange").unwrap_err().to_string();
    assert!(missing.starts_with("no_such_dir/arm.urdf: cannot read") && !missing.contains('\n'), "{missing}");
}

#[test]
fn spatial_error_revolute_and_prismatic_joints_without_limits() {
    let limit = r#"<limit lower="-2.5" upper="2.5" effort="10" velocity="2"/>"#;
    let (err, msg) = message(&edited(limit, ""), "base", "flange", &["j5"]);
    assert!(matches!(err, KinematicsError::MissingLimit { .. }) && msg.contains("no <limit> element"), "{msg}");
    assert!(msg.contains("revolute") && msg.contains("continuous"), "{msg}");
    let text = edited(limit, r#"<limit upper="2.5" effort="10" velocity="2"/>"#);
    let (_, msg) = message(&text, "base", "flange", &["j5"]);
    assert!(msg.contains("no <limit> lower;"), "{msg}");
    let text = edited(r#"lower="-0.2" upper="0.3""#, "");
    let (_, msg) = message(&text, "base", "flange", &["j3"]);
    assert!(msg.contains("prismatic") && msg.contains("lower and upper"), "{msg}");
    // Off the path it does not matter, and a continuous joint needs none.
    assert_eq!(SpatialChain::from_urdf_str(&edited(limit, ""), FILE, "base", "l4").unwrap().dof(), 4);
}

#[test]
fn spatial_error_xacro_files_are_named() {
    let declared = ARM.replacen(
        r#"<robot name="test_arm">"#,
        r#"<robot name="test_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">"#,
        1,
    );
    // The declaration alone is no xacro: processed files keep it.
    assert_eq!(SpatialChain::from_urdf_str(&declared, FILE, "base", "flange").unwrap().dof(), 6);
    let macro_call = edited("</robot>", r#"<xacro:include filename="$(find arm)/urdf/gripper.xacro"/></robot>"#);
    let expression = edited(r#"rpy="-1.5708 0.2 0""#, r#"rpy="${-pi/2} 0.2 0""#);
    let argument = edited(r#"xyz="0.02 0.05 0.2""#, r#"xyz="$(arg x) 0.05 0.2""#);
    for text in [macro_call, expression, argument] {
        let (err, msg) = message(&text, "base", "flange", &[]);
        assert!(matches!(err, KinematicsError::Xacro { .. }) && msg.contains("run xacro first"), "{msg}");
    }
}

#[test]
fn spatial_error_mimic_tags_that_cannot_be_followed() {
    let j3 = r#"<axis xyz="1 0 0"/><limit lower="-0.2" upper="0.3" effort="10" velocity="0.5"/>"#;
    let mimic = |of: &str, extra: &str| edited(j3, &format!(r#"{j3}<mimic joint="{of}" multiplier="2"/>{extra}"#));
    let (err, _) = message(&mimic("j9", ""), "base", "flange", &["j3", "j9"]);
    assert!(matches!(err, KinematicsError::MimicUnknown { .. }));
    // j3 follows j2 and j2 follows j3.
    let text = mimic("j2", "").replacen(
        r#"<limit lower="-2.0" upper="2.0" effort="10" velocity="2"/>"#,
        r#"<limit lower="-2.0" upper="2.0" effort="10" velocity="2"/><mimic joint="j3"/>"#,
        1,
    );
    let (err, _) = message(&text, "base", "flange", &["j2"]);
    assert!(matches!(err, KinematicsError::MimicLoop { .. }));
    // j3 = 2 j1 within [-0.2, 0.3] needs j1 in [-0.1, 0.15]; j1 limited to [1, 2.9] has none.
    let text = mimic("j1", "").replacen(r#"lower="-2.9" upper="2.9""#, r#"lower="1" upper="2.9""#, 1);
    let (err, _) = message(&text, "base", "flange", &["j3", "j1"]);
    assert!(matches!(err, KinematicsError::MimicLimits { .. }));
    let limits = SpatialChain::from_urdf_str(&mimic("j1", ""), FILE, "base", "flange").unwrap().position_limits();
    assert_eq!(limits[0], (-0.1, 0.15));
}
