//! Spatial serial chains loaded from URDF, in plain `f64`.
//!
//! [`SpatialChain`] is the path of joints (revolute, continuous, prismatic or fixed) from a base
//! link to a tip link, plus a tool-frame offset after the tip and a base pose in the world. It
//! provides forward kinematics ([`SpatialChain::fk`], [`SpatialChain::joint_frames`]), the
//! geometric Jacobian ([`SpatialChain::jacobian`]) and damped-least-squares inverse kinematics
//! with a null-space posture term and the joint limits ([`SpatialChain::ik`]).
//!
//! Depends on `urdf-rs` (parsing only) and the crate's [`KinematicsError`](crate::KinematicsError);
//! the 3-D algebra is hand-written in `math`.

mod chain;
mod ik;
mod math;
mod urdf;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_errors;

pub use chain::{JointKind, SpatialChain, SpatialJoint};
pub use ik::{SpatialIkOptions, SpatialIkSolution, SpatialIkTarget};
pub use math::Pose;
