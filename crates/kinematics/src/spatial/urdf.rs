//! Loading a [`SpatialChain`] from URDF text through `urdf-rs`, walking parent links from the
//! tip back to the base. Meshes, materials, inertials, transmissions, `gazebo` and
//! `ros2_control` tags and everything else kinematics does not need are ignored. A `<mimic>`
//! joint on the path follows its source ([`super::mimic`]). Refused, each naming the file: a
//! xacro file (run xacro first), and a revolute or prismatic joint on the path without a
//! `<limit>` or its `lower` and `upper` (`urdf-rs` would read them as 0, a locked joint).

use std::collections::{HashMap, HashSet};
use std::path::Path;

use super::chain::{JointKind, SpatialChain, SpatialJoint};
use super::mimic::Mimic;
use crate::error::KinematicsError;

impl SpatialChain {
    /// Reads the URDF file at `path` and builds the chain from `base_link` down to `tip_link`.
    pub fn from_urdf_file(path: impl AsRef<Path>, base_link: &str, tip_link: &str) -> Result<Self, KinematicsError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| KinematicsError::UnreadableFile { file: file.clone(), message: one_line(&e.to_string()) })?;
        Self::from_urdf_str(&text, &file, base_link, tip_link)
    }

    /// Parses URDF `text` and builds the chain from `base_link` down to `tip_link`; `file` names
    /// the text in error messages.
    pub fn from_urdf_str(text: &str, file: &str, base_link: &str, tip_link: &str) -> Result<Self, KinematicsError> {
        let malformed = |message: String| KinematicsError::MalformedUrdf { file: file.to_string(), message };
        let element = text.parse::<xml::Element>();
        if is_xacro(text, element.as_ref().ok()) {
            return Err(KinematicsError::Xacro { file: file.to_string() });
        }
        let element = element.map_err(|e| malformed(one_line(&e.to_string())))?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| malformed(one_line(&e.to_string())))?;
        let path = joint_path(&robot, file, base_link, tip_link)?;
        let limits = written_limits(&element);
        let joints =
            path.into_iter().map(|j| convert_joint(file, &robot, j, &limits)).collect::<Result<Vec<_>, _>>()?;
        Self::from_joints(file, joints)
    }
}

/// The joints from `base_link` to `tip_link`, base first.
fn joint_path<'a>(
    robot: &'a urdf_rs::Robot,
    file: &str,
    base_link: &str,
    tip_link: &str,
) -> Result<Vec<&'a urdf_rs::Joint>, KinematicsError> {
    let links: HashSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    for (role, link) in [("base", base_link), ("tip", tip_link)] {
        if !links.contains(link) {
            return Err(KinematicsError::MissingLink { file: file.to_string(), role, link: link.to_string() });
        }
    }
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    for joint in &robot.joints {
        if let Some(first) = parent_joint.insert(joint.child.link.as_str(), joint) {
            return Err(KinematicsError::TwoParents {
                file: file.to_string(),
                link: joint.child.link.clone(),
                first: first.name.clone(),
                second: joint.name.clone(),
            });
        }
    }
    let mut path = Vec::new();
    let mut visited = HashSet::from([tip_link]);
    let mut current = tip_link;
    while current != base_link {
        let Some(joint) = parent_joint.get(current) else {
            return Err(KinematicsError::TipNotBelowBase {
                file: file.to_string(),
                base: base_link.to_string(),
                tip: tip_link.to_string(),
                root: current.to_string(),
            });
        };
        path.push(*joint);
        current = joint.parent.link.as_str();
        if !visited.insert(current) {
            return Err(KinematicsError::Loop { file: file.to_string(), link: current.to_string() });
        }
    }
    path.reverse();
    Ok(path)
}

/// True for a xacro file: a `xacro:` element, or a `${...}` or `$(...)` expression in an
/// attribute (text a URDF reader would take for a number or a name). The namespace declaration
/// alone is not enough: processed files and the makers' own often keep it.
fn is_xacro(text: &str, root: Option<&xml::Element>) -> bool {
    fn expressions(e: &xml::Element) -> bool {
        e.attributes.values().any(|v| v.contains("${") || v.contains("$("))
            || e.children.iter().any(|c| matches!(c, xml::Xml::ElementNode(child) if expressions(child)))
    }
    text.contains("<xacro:") || root.is_some_and(expressions)
}

/// Per joint name: which of `<limit>`'s `lower` and `upper` the file writes (`None`: no `<limit>`).
fn written_limits(root: &xml::Element) -> HashMap<String, Option<(bool, bool)>> {
    root.get_children("joint", None)
        .filter_map(|joint| {
            let limit = joint
                .get_child("limit", None)
                .map(|l| (l.get_attribute("lower", None).is_some(), l.get_attribute("upper", None).is_some()));
            Some((joint.get_attribute("name", None)?.to_string(), limit))
        })
        .collect()
}

/// `joint`'s `<mimic>` followed through the file's joints to the joint that moves them all:
/// `q_joint = multiplier * q_source + offset`.
fn final_mimic(file: &str, robot: &urdf_rs::Robot, joint: &urdf_rs::Joint) -> Result<Option<Mimic>, KinematicsError> {
    let Some(first) = &joint.mimic else { return Ok(None) };
    let (mut multiplier, mut offset) = (1.0, 0.0);
    let mut next = first;
    let mut seen = vec![joint.name.as_str()];
    loop {
        (multiplier, offset) =
            (multiplier * next.multiplier.unwrap_or(1.0), multiplier * next.offset.unwrap_or(0.0) + offset);
        let Some(source) = robot.joints.iter().find(|j| j.name == next.joint) else {
            return Err(KinematicsError::MimicUnknown {
                file: file.to_string(),
                joint: joint.name.clone(),
                source_joint: next.joint.clone(),
            });
        };
        if seen.contains(&source.name.as_str()) {
            return Err(KinematicsError::MimicLoop { file: file.to_string(), joint: joint.name.clone() });
        }
        seen.push(&source.name);
        match &source.mimic {
            Some(m) => next = m,
            None => return Ok(Some(Mimic { joint: source.name.clone(), multiplier, offset })),
        }
    }
}

fn convert_joint(
    file: &str,
    robot: &urdf_rs::Robot,
    joint: &urdf_rs::Joint,
    written: &HashMap<String, Option<(bool, bool)>>,
) -> Result<SpatialJoint, KinematicsError> {
    use urdf_rs::JointType as U;
    let kind = match joint.joint_type {
        U::Revolute => JointKind::Revolute,
        U::Continuous => JointKind::Continuous,
        U::Prismatic => JointKind::Prismatic,
        U::Fixed => JointKind::Fixed,
        ref other => {
            return Err(KinematicsError::UnsupportedJoint {
                file: file.to_string(),
                joint: joint.name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            });
        }
    };
    let limited = matches!(kind, JointKind::Revolute | JointKind::Prismatic);
    if limited {
        let missing = match written.get(&joint.name).copied().flatten() {
            None => Some("element"),
            Some((false, false)) => Some("lower and upper"),
            Some((false, true)) => Some("lower"),
            Some((true, false)) => Some("upper"),
            Some((true, true)) => None,
        };
        if let Some(missing) = missing {
            let kind = if kind == JointKind::Revolute { "revolute" } else { "prismatic" };
            return Err(KinematicsError::MissingLimit {
                file: file.to_string(),
                joint: joint.name.clone(),
                kind,
                missing,
            });
        }
    }
    let limits = limited.then_some((joint.limit.lower, joint.limit.upper));
    let mimic = final_mimic(file, robot, joint)?;
    Ok(SpatialJoint {
        name: joint.name.clone(),
        kind,
        xyz: joint.origin.xyz.0,
        rpy: joint.origin.rpy.0,
        axis: joint.axis.xyz.0,
        limits,
        velocity_limit: joint.limit.velocity,
        mimic,
    })
}

/// Error texts of the XML stack may span lines; a report wants one.
fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}
