//! Mimic joints: a URDF joint whose value is `multiplier * q_source + offset` of another joint.
//!
//! A [`SpatialChain`](super::SpatialChain)'s `q` holds its independent joints alone. Every
//! movable joint on the path is driven by one of them: itself, or, for a mimic joint whose
//! source is on the path, that source (resolved through chains of mimics). A mimic whose source
//! is off the path (a gripper's finger joint that follows the other finger's knuckle, the tip on
//! the second finger) follows a joint that moves nothing else on the chain: the first such joint
//! on the path stands for that source, and the others that follow it follow the first. The URDF
//! loader resolves each `<mimic>` to its final source over the whole file first.

use std::collections::HashMap;

use crate::error::KinematicsError;

/// `<mimic joint multiplier offset>`: this joint's value is `multiplier * q_joint + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    pub joint: String,
    pub multiplier: f64,
    pub offset: f64,
}

/// What the coupling needs of one movable joint on the path.
#[derive(Debug, Clone, Copy)]
pub(super) struct PathJoint<'a> {
    pub name: &'a str,
    pub mimic: Option<&'a Mimic>,
    /// `(-inf, inf)` for a joint without limits.
    pub limits: (f64, f64),
    pub velocity_limit: f64,
}

/// How one movable joint on the path takes its value from `q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Drive {
    /// The index in `q` of the independent joint that drives it.
    pub dof: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// The drives of a path's movable joints, and which of them are independent.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Coupling {
    /// One per movable joint on the path, in path order.
    pub drives: Vec<Drive>,
    /// The index among the movable joints of each independent joint, in the order of `q`.
    pub independent: Vec<usize>,
}

impl Coupling {
    /// The drives of `movable` (the path's movable joints, in order); `source` names the file.
    pub(super) fn new(source: &str, movable: &[PathJoint<'_>]) -> Result<Self, KinematicsError> {
        let roots =
            movable.iter().enumerate().map(|(k, _)| root_of(source, movable, k)).collect::<Result<Vec<_>, _>>()?;
        // Joints on the path that follow the same joint off it: the first stands for that joint,
        // and the others follow the first.
        let mut leads: HashMap<&str, (usize, f64, f64)> = HashMap::new();
        let mut driver = Vec::with_capacity(movable.len());
        for (k, root) in roots.iter().enumerate() {
            driver.push(match *root {
                Root::OnPath { joint, multiplier, offset } => (joint, multiplier, offset),
                Root::OffPath { joint, multiplier, offset } => match leads.get(joint) {
                    // q_k = m q_r + o and q_lead = m_a q_r + o_a, so q_k = (m / m_a)(q_lead - o_a) + o.
                    Some(&(lead, m_a, o_a)) if m_a != 0.0 => (lead, multiplier / m_a, offset - multiplier * o_a / m_a),
                    _ => {
                        leads.insert(joint, (k, multiplier, offset));
                        (k, 1.0, 0.0)
                    }
                },
            });
        }
        let independent: Vec<usize> = (0..movable.len()).filter(|&k| driver[k].0 == k).collect();
        let drives = driver
            .iter()
            .map(|&(root, multiplier, offset)| Drive {
                dof: independent.iter().position(|&i| i == root).expect("a root drives itself"),
                multiplier,
                offset,
            })
            .collect();
        Ok(Self { drives, independent })
    }

    /// True when some joint follows another (otherwise every drive is the identity).
    pub(super) fn any(&self) -> bool {
        self.drives.len() != self.independent.len()
    }

    /// Every movable joint's value for the independent joints' `q`.
    pub(super) fn expand(&self, q: &[f64]) -> Vec<f64> {
        self.drives.iter().map(|d| d.multiplier * q[d.dof] + d.offset).collect()
    }

    /// The range of each independent joint that keeps every joint it drives within its own limits.
    pub(super) fn dof_limits(
        &self,
        source: &str,
        movable: &[PathJoint<'_>],
    ) -> Result<Vec<(f64, f64)>, KinematicsError> {
        let mut out = vec![(f64::NEG_INFINITY, f64::INFINITY); self.independent.len()];
        for (k, (d, joint)) in self.drives.iter().zip(movable).enumerate() {
            let (lo, hi) = joint.limits;
            if d.multiplier == 0.0 {
                continue;
            }
            let (a, b) = ((lo - d.offset) / d.multiplier, (hi - d.offset) / d.multiplier);
            let (a, b) = if d.multiplier > 0.0 { (a, b) } else { (b, a) };
            let range = &mut out[d.dof];
            *range = (range.0.max(a), range.1.min(b));
            if range.0 > range.1 {
                return Err(KinematicsError::MimicLimits {
                    file: source.to_string(),
                    joint: movable[k].name.to_string(),
                    driver: movable[self.independent[d.dof]].name.to_string(),
                });
            }
        }
        Ok(out)
    }

    /// Each independent joint's top speed: its own, and every joint it drives at its own.
    pub(super) fn dof_velocity_limits(&self, movable: &[PathJoint<'_>]) -> Vec<f64> {
        let mut out = vec![f64::INFINITY; self.independent.len()];
        for (d, joint) in self.drives.iter().zip(movable) {
            if d.multiplier != 0.0 {
                out[d.dof] = out[d.dof].min(joint.velocity_limit / d.multiplier.abs());
            }
        }
        out
    }

    /// The `[dof, movable]` matrix `C` and `[movable]` offsets with `q_movable = q C + o`.
    pub(super) fn linear_map(&self) -> (Vec<f64>, Vec<f64>) {
        let m = self.drives.len();
        let mut matrix = vec![0.0; self.independent.len() * m];
        for (k, d) in self.drives.iter().enumerate() {
            matrix[d.dof * m + k] = d.multiplier;
        }
        (matrix, self.drives.iter().map(|d| d.offset).collect())
    }
}

/// What finally drives a joint, following its `<mimic>` tags along the path.
#[derive(Debug, Clone, Copy)]
enum Root<'a> {
    /// The movable joint `joint` of the path (an independent one, perhaps the joint itself).
    OnPath { joint: usize, multiplier: f64, offset: f64 },
    /// A joint off the path, named.
    OffPath { joint: &'a str, multiplier: f64, offset: f64 },
}

fn root_of<'a>(source: &str, movable: &[PathJoint<'a>], k: usize) -> Result<Root<'a>, KinematicsError> {
    let (mut root, mut multiplier, mut offset) = (k, 1.0, 0.0);
    let mut seen = vec![k];
    while let Some(m) = movable[root].mimic {
        // q_k = multiplier * q_root + offset, and q_root = m.multiplier * q_next + m.offset.
        let (next_multiplier, next_offset) = (multiplier * m.multiplier, multiplier * m.offset + offset);
        let Some(next) = movable.iter().position(|j| j.name == m.joint) else {
            return Ok(Root::OffPath { joint: m.joint.as_str(), multiplier: next_multiplier, offset: next_offset });
        };
        if seen.contains(&next) {
            return Err(KinematicsError::MimicLoop { file: source.to_string(), joint: movable[k].name.to_string() });
        }
        seen.push(next);
        (root, multiplier, offset) = (next, next_multiplier, next_offset);
    }
    Ok(Root::OnPath { joint: root, multiplier, offset })
}
