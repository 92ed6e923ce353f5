//! Errors reported by chain construction, input checks and inverse kinematics.

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum KinematicsError {
    #[error("a chain needs at least one link")]
    NoLinks,
    #[error("link {index} has length {length}; lengths must be finite and > 0")]
    BadLink { index: usize, length: f64 },
    #[error("expected {expected} joint values, got {got}")]
    WrongDof { expected: usize, got: usize },
    #[error("inverse kinematics did not converge: residual {residual:.3e} after {iterations} iterations")]
    NotConverged { residual: f64, iterations: usize },
    #[error(
        "the resolved-rate system is not positive definite (a non-finite joint value, or zero damping at a singularity)"
    )]
    Singular,
    // URDF loading and spatial-chain checks: each message is one line naming the file and the joint or link.
    #[error("{file}: cannot read: {message}")]
    UnreadableFile { file: String, message: String },
    #[error("{file}: malformed URDF: {message}")]
    MalformedUrdf { file: String, message: String },
    #[error(
        "{file}: joint '{joint}' on the path is {kind}; only revolute, continuous, prismatic and fixed are supported"
    )]
    UnsupportedJoint { file: String, joint: String, kind: String },
    #[error("{file}: {role} link '{link}' is not in the URDF")]
    MissingLink { file: String, role: &'static str, link: String },
    #[error("{file}: tip link '{tip}' is not below base link '{base}' (walking up from the tip ends at '{root}')")]
    TipNotBelowBase { file: String, base: String, tip: String, root: String },
    #[error("{file}: link '{link}' is visited twice walking from the tip to the base (a loop)")]
    Loop { file: String, link: String },
    #[error("{file}: link '{link}' is the child of two joints, '{first}' and '{second}'")]
    TwoParents { file: String, link: String, first: String, second: String },
    #[error("{file}: joint '{joint}' has a non-finite {field}")]
    NonFinite { file: String, joint: String, field: &'static str },
    #[error("{file}: joint '{joint}' has a zero axis")]
    ZeroAxis { file: String, joint: String },
    #[error("{file}: joint '{joint}' has lower limit {lower} > upper limit {upper}")]
    BadLimits { file: String, joint: String, lower: f64, upper: f64 },
    #[error(
        "{file}: joint '{joint}' is {kind} but has no <limit> {missing}; give <limit lower=\"..\" upper=\"..\" velocity=\"..\"/> (a joint without limits is type=\"continuous\")"
    )]
    MissingLimit { file: String, joint: String, kind: &'static str, missing: &'static str },
    #[error(
        "{file}: a xacro file (it uses xacro: elements); run xacro first (`xacro {file} > robot.urdf`) and load its output"
    )]
    Xacro { file: String },
    #[error("{file}: joint '{joint}' mimics '{source_joint}', which is not in the URDF")]
    MimicUnknown { file: String, joint: String, source_joint: String },
    #[error("{file}: mimic joint '{joint}' follows itself through a loop of <mimic> tags")]
    MimicLoop { file: String, joint: String },
    #[error("{file}: mimic joint '{joint}''s limits leave its source '{driver}' no range within its own")]
    MimicLimits { file: String, joint: String, driver: String },
}
