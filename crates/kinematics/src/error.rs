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
}
