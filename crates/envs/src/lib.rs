//! The tasks of `tsl` and the experts that perform them.
//!
//! - [`Arm`]: a named planar robot with the posture its IK keeps.
//! - [`CircleTask`] (Sect. 5.1 of the paper): move the effector along and between two quarter
//!   circles; its IK expert writes a [`Dataset`] of (state, action) pairs.
//! - [`VecEnv`]: N games stepped together, the interface reinforcement learning trains on.
//! - [`tennis`] (Sect. 5.1, 6.2): the ball, the wall and the bat in the vertical plane; whole
//!   games played with any policy ([`tennis::play_games`]) and cut into shots for a dataset
//!   balanced over impact heights; [`pendulum`]: gymnasium's Pendulum-v1, PPO's sanity check.
//!
//! Depends on the `kinematics`, `rng` and `artifacts` crates; knows nothing of training.

mod arm;
mod circle;
mod dataset;
mod env;
pub mod pendulum;
pub mod tennis;

pub use arm::{Arm, ArmError};
pub use circle::{CircleExpert, CircleTask};
pub use dataset::{Dataset, DatasetMeta};
pub use env::{StepOutput, VecEnv};
