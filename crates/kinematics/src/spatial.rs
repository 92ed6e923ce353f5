//! Spatial serial chains loaded from URDF, in plain `f64`.
//!
//! [`SpatialChain`] is the path of joints (revolute, continuous, prismatic or fixed) from a base
//! link to a tip link, plus a tool-frame offset after the tip and a base pose in the world. It
//! provides forward kinematics ([`SpatialChain::fk`], [`SpatialChain::joint_frames`]), the
//! geometric Jacobian ([`SpatialChain::jacobian`]) and damped-least-squares inverse kinematics
//! with a null-space posture term and the joint limits ([`SpatialChain::ik`]).
//! [`SpatialChain::joint_velocity`] is resolved-rate control (file `rate.rs`).
//! [`TensorSpatialChain`] is the batched, differentiable FK on Burn tensors (file `tensor.rs`).
//! Mimic joints follow their source joint (file `mimic.rs`): `q` holds the independent joints.
//!
//! Depends on `urdf-rs` (parsing only), `burn` (the tensor FK) and the crate's
//! [`KinematicsError`](crate::KinematicsError); the 3-D algebra is hand-written in `math`.

mod chain;
mod ik;
mod math;
mod mimic;
mod rate;
mod tensor;
mod urdf;

#[cfg(test)]
mod tensor_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_errors;
#[cfg(test)]
mod tests_mimic;

pub use chain::{JointKind, SpatialChain, SpatialJoint};
pub use ik::{SpatialIkOptions, SpatialIkSolution, SpatialIkTarget};
pub use math::Pose;
pub use mimic::Mimic;
pub use tensor::{TensorSpatialChain, pose_row};
