//! [`SpatialChain`]: joints, validation, forward kinematics and the geometric Jacobian.

use super::math::{Pose, V3, cross, mat_vec, norm, rot_axis_angle, scale, sub};
use super::mimic::{Coupling, Mimic, PathJoint};
use crate::error::KinematicsError;

/// How a joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within position limits.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis, within position limits.
    Prismatic,
    /// No motion: folded into the constant transforms.
    Fixed,
}

impl JointKind {
    pub fn is_movable(self) -> bool {
        self != JointKind::Fixed
    }
}

/// One joint as URDF describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialJoint {
    pub name: String,
    pub kind: JointKind,
    /// `<origin xyz>`: child frame in the parent link frame at q = 0.
    pub xyz: [f64; 3],
    /// `<origin rpy>`, R = Rz(yaw) * Ry(pitch) * Rx(roll).
    pub rpy: [f64; 3],
    /// The axis in the joint frame; normalised by [`SpatialChain::from_joints`].
    pub axis: [f64; 3],
    /// `(lower, upper)` position limits; `None` for continuous and fixed joints.
    pub limits: Option<(f64, f64)>,
    pub velocity_limit: f64,
    /// `<mimic>`: the joint follows another ([`super::mimic`]); `None` for an independent joint.
    pub mimic: Option<Mimic>,
}

/// A movable joint with every fixed transform since the previous movable joint folded into `pre`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Segment {
    pub(super) pre: Pose,
    pub(super) prismatic: bool,
    pub(super) axis: V3,
}

/// A serial chain of URDF joints from a base link to a tip link, plus a tool frame after the tip
/// and a base pose in the world. Its `q` holds the independent joints: a mimic joint on the path
/// follows its source ([`super::mimic`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialChain {
    joints: Vec<SpatialJoint>,
    /// Indices into `joints` of the movable joints, in path order (one per segment).
    movable: Vec<usize>,
    /// How each movable joint takes its value from `q`.
    coupling: Coupling,
    /// Per independent joint: its range, within which every joint it drives stays in its own.
    limits: Vec<(f64, f64)>,
    segments: Vec<Segment>,
    /// Fixed joints after the last movable joint.
    tail: Pose,
    tool: Pose,
    base: Pose,
}

impl SpatialChain {
    /// Builds a chain from its joints, base first; `source` names the file (or other origin) in errors.
    ///
    /// Checks that every number is finite, that axes of movable joints are non-zero and that
    /// `lower <= upper`; axes are normalised.
    pub fn from_joints(source: &str, mut joints: Vec<SpatialJoint>) -> Result<Self, KinematicsError> {
        for joint in &mut joints {
            check_joint(source, joint)?;
            if joint.kind.is_movable() {
                joint.axis = scale(joint.axis, 1.0 / norm(joint.axis));
            }
        }
        let mut movable = Vec::new();
        let mut segments = Vec::new();
        let mut acc = Pose::IDENTITY;
        for (index, joint) in joints.iter().enumerate() {
            acc = acc.compose(&Pose::from_xyz_rpy(joint.xyz, joint.rpy));
            if joint.kind.is_movable() {
                movable.push(index);
                segments.push(Segment { pre: acc, prismatic: joint.kind == JointKind::Prismatic, axis: joint.axis });
                acc = Pose::IDENTITY;
            }
        }
        let path = path_joints(&joints, &movable);
        let coupling = Coupling::new(source, &path)?;
        let limits = coupling.dof_limits(source, &path)?;
        Ok(Self { joints, movable, coupling, limits, segments, tail: acc, tool: Pose::IDENTITY, base: Pose::IDENTITY })
    }

    /// Sets the tool frame, an offset (URDF xyz, rpy) after the tip link.
    pub fn with_tool(mut self, xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        self.tool = Pose::from_xyz_rpy(xyz, rpy);
        self
    }

    /// Sets the pose of the base link in the world (default identity).
    pub fn with_base(mut self, xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        self.base = Pose::from_xyz_rpy(xyz, rpy);
        self
    }

    /// Number of independent joints: the movable joints on the path less the mimic joints that
    /// follow another joint on it.
    pub fn dof(&self) -> usize {
        self.coupling.independent.len()
    }

    /// Number of movable joints on the path, mimic joints included: one frame each in
    /// [`Self::joint_frames`].
    pub fn movable_count(&self) -> usize {
        self.movable.len()
    }

    /// All joints on the path, fixed ones included, base first.
    pub fn joints(&self) -> &[SpatialJoint] {
        &self.joints
    }

    /// The independent joints, in the order of `q`.
    pub fn movable_joints(&self) -> impl Iterator<Item = &SpatialJoint> {
        self.coupling.independent.iter().map(|&k| &self.joints[self.movable[k]])
    }

    /// Position limits per dof; `(-inf, inf)` for continuous joints. A joint that drives mimic
    /// joints gets the range that keeps them within theirs too.
    pub fn position_limits(&self) -> Vec<(f64, f64)> {
        self.limits.clone()
    }

    /// Top speed per dof (URDF `velocity`, rad/s or m/s), tightened so that no mimic joint it
    /// drives exceeds its own.
    pub fn velocity_limits(&self) -> Vec<f64> {
        self.coupling.dof_velocity_limits(&path_joints(&self.joints, &self.movable))
    }

    /// Every movable joint's value on the path (mimic joints included) for the dof values `q`.
    pub fn path_values(&self, q: &[f64]) -> Result<Vec<f64>, KinematicsError> {
        self.check_dof(q.len())?;
        Ok(self.coupling.expand(q))
    }

    /// `q` with each entry clamped into its joint's position limits.
    pub fn clamp(&self, q: &[f64]) -> Vec<f64> {
        q.iter().zip(self.position_limits()).map(|(v, (lo, hi))| v.clamp(lo, hi)).collect()
    }

    /// The movable joints' segments, the fixed transform after the last one (tail then tool), and
    /// the base pose: what [`TensorSpatialChain`](super::TensorSpatialChain) is built from.
    pub(super) fn parts(&self) -> (&[Segment], Pose, Pose) {
        (&self.segments, self.tail.compose(&self.tool), self.base)
    }

    /// `[dof, movable]` and `[movable]` with `q_movable = q C + o`, when a mimic joint is on the path.
    pub(super) fn mimic_map(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        self.coupling.any().then(|| self.coupling.linear_map())
    }

    pub(crate) fn check_dof(&self, got: usize) -> Result<(), KinematicsError> {
        if got == self.dof() { Ok(()) } else { Err(KinematicsError::WrongDof { expected: self.dof(), got }) }
    }

    /// Pose of the tool frame in the world.
    pub fn fk(&self, q: &[f64]) -> Result<Pose, KinematicsError> {
        Ok(self.joint_frames(q)?.1)
    }

    /// World frame of each movable joint on the path, mimic joints included (before its own
    /// motion, so its axis is fixed in it) and the tool frame.
    pub fn joint_frames(&self, q: &[f64]) -> Result<(Vec<Pose>, Pose), KinematicsError> {
        let values = self.path_values(q)?;
        let mut frames = Vec::with_capacity(self.segments.len());
        let mut t = self.base;
        for (segment, &qi) in self.segments.iter().zip(&values) {
            t = t.compose(&segment.pre);
            frames.push(t);
            let motion = if segment.prismatic {
                Pose { position: scale(segment.axis, qi), ..Pose::IDENTITY }
            } else {
                Pose { rotation: rot_axis_angle(segment.axis, qi), ..Pose::IDENTITY }
            };
            t = t.compose(&motion);
        }
        Ok((frames, t.compose(&self.tail).compose(&self.tool)))
    }

    /// Geometric Jacobian of the tool frame, 6 x dof in the world frame: rows 0..3 linear
    /// velocity of the tool origin, rows 3..6 angular velocity.
    pub fn jacobian(&self, q: &[f64]) -> Result<[Vec<f64>; 6], KinematicsError> {
        let (frames, tool) = self.joint_frames(q)?;
        Ok(self.jacobian_from_frames(&frames, &tool))
    }

    /// A mimic joint's column adds to its source's, times the multiplier (the chain rule).
    pub(crate) fn jacobian_from_frames(&self, frames: &[Pose], tool: &Pose) -> [Vec<f64>; 6] {
        let mut jac: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; self.dof()]);
        for ((frame, segment), drive) in frames.iter().zip(&self.segments).zip(&self.coupling.drives) {
            let z = mat_vec(&frame.rotation, segment.axis);
            let (linear, angular) =
                if segment.prismatic { (z, [0.0; 3]) } else { (cross(z, sub(tool.position, frame.position)), z) };
            let col = drive.dof;
            for r in 0..3 {
                jac[r][col] += drive.multiplier * linear[r];
                jac[r + 3][col] += drive.multiplier * angular[r];
            }
        }
        jac
    }
}

/// The movable joints `movable` of `joints` as the coupling sees them.
fn path_joints<'a>(joints: &'a [SpatialJoint], movable: &[usize]) -> Vec<PathJoint<'a>> {
    movable
        .iter()
        .map(|&i| {
            let j = &joints[i];
            PathJoint {
                name: &j.name,
                mimic: j.mimic.as_ref(),
                limits: j.limits.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
                velocity_limit: j.velocity_limit,
            }
        })
        .collect()
}

fn check_joint(source: &str, joint: &SpatialJoint) -> Result<(), KinematicsError> {
    let non_finite =
        |field: &'static str| KinematicsError::NonFinite { file: source.to_string(), joint: joint.name.clone(), field };
    if !joint.xyz.iter().all(|v| v.is_finite()) {
        return Err(non_finite("origin xyz"));
    }
    if !joint.rpy.iter().all(|v| v.is_finite()) {
        return Err(non_finite("origin rpy"));
    }
    if !joint.kind.is_movable() {
        return Ok(());
    }
    if !joint.axis.iter().all(|v| v.is_finite()) {
        return Err(non_finite("axis"));
    }
    if norm(joint.axis) < 1e-12 {
        return Err(KinematicsError::ZeroAxis { file: source.to_string(), joint: joint.name.clone() });
    }
    if let Some((lower, upper)) = joint.limits {
        if !lower.is_finite() || !upper.is_finite() {
            return Err(non_finite("position limit"));
        }
        if lower > upper {
            return Err(KinematicsError::BadLimits {
                file: source.to_string(),
                joint: joint.name.clone(),
                lower,
                upper,
            });
        }
    }
    if !joint.velocity_limit.is_finite() {
        return Err(non_finite("velocity limit"));
    }
    if let Some(m) = &joint.mimic
        && !(m.multiplier.is_finite() && m.offset.is_finite())
    {
        return Err(non_finite("mimic multiplier or offset"));
    }
    Ok(())
}
