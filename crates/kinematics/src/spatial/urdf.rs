//! Loading a [`SpatialChain`] from URDF text through `urdf-rs`, walking parent links from the
//! tip back to the base. Meshes, materials, inertials and everything else kinematics does not
//! need are ignored; `mimic` tags are ignored too (a mimic joint on the path is an independent dof).

use std::collections::{HashMap, HashSet};
use std::path::Path;

use super::chain::{JointKind, SpatialChain, SpatialJoint};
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
        let robot = urdf_rs::read_from_string(text).map_err(|e| KinematicsError::MalformedUrdf {
            file: file.to_string(),
            message: one_line(&e.to_string()),
        })?;
        let path = joint_path(&robot, file, base_link, tip_link)?;
        let joints = path.into_iter().map(|j| convert_joint(file, j)).collect::<Result<Vec<_>, _>>()?;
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

fn convert_joint(file: &str, joint: &urdf_rs::Joint) -> Result<SpatialJoint, KinematicsError> {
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
    let limits =
        matches!(kind, JointKind::Revolute | JointKind::Prismatic).then_some((joint.limit.lower, joint.limit.upper));
    Ok(SpatialJoint {
        name: joint.name.clone(),
        kind,
        xyz: joint.origin.xyz.0,
        rpy: joint.origin.rpy.0,
        axis: joint.axis.xyz.0,
        limits,
        velocity_limit: joint.limit.velocity,
    })
}

/// Error texts of the XML stack may span lines; a report wants one.
fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}
