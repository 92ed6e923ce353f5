//! Kinematics of planar serial nR arms in plain `f64`.
//!
//! The entry type is [`PlanarChain`]: a chain of revolute joints with the base at
//! the origin. It provides forward kinematics (joint positions, effector position
//! and orientation), the position and pose Jacobians, damped-least-squares inverse
//! kinematics with an optional null-space [`Posture`] term, and resolved-rate
//! control ([`PlanarChain::joint_velocity`]), and the closed-form pose of a chain whose middle links'
//! angles are given ([`PlanarChain::pose_with_middle_angles`]).
//!
//! Conventions: joint angles `q` (radians) are relative; the absolute angle of link
//! `i` is `theta_i = q_0 + ... + q_i`, and link `i` runs from `p_i` to
//! `p_{i+1} = p_i + l_i (cos theta_i, sin theta_i)`. The effector is the end of the
//! last link and its orientation is `theta_{n-1}`.
//!
//! [`TensorChain`] is the same forward kinematics batched on Burn tensors, differentiable
//! through autodiff (the F of Eq. 11 of the paper), used by the transfer losses.
//!
//! [`SpatialChain`] (module [`spatial`]) is a spatial serial chain loaded from URDF: forward
//! kinematics, the geometric Jacobian and damped-least-squares inverse kinematics in plain `f64`.
//!
//! Depends on burn (for [`TensorChain`] only), urdf-rs (for [`SpatialChain`] only) and thiserror;
//! knows nothing of learning.

mod chain;
mod error;
mod ik;
mod jacobian;
mod middle;
pub mod spatial;
mod tensor_fk;

pub use chain::PlanarChain;
pub use error::KinematicsError;
pub use ik::{IkOptions, IkSolution, IkTarget, Posture, wrap_angle};
pub use middle::{MiddlePose, relative_angles};
pub use spatial::{
    JointKind, Pose, SpatialChain, SpatialIkOptions, SpatialIkSolution, SpatialIkTarget, SpatialJoint,
    TensorSpatialChain, pose_row,
};
pub use tensor_fk::TensorChain;
