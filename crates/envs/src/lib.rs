//! What every task's world offers: arms, environments and expert datasets.
//!
//! - [`Arm`]: a named planar robot with the posture its IK keeps.
//! - [`VecEnv`]: N games stepped together, the interface reinforcement learning trains on;
//!   [`pendulum`]: gymnasium's Pendulum-v1, PPO's sanity check.
//! - [`Dataset`]: an expert's (state, action) pairs with the metadata that says whose they are.
//!
//! Depends on the `kinematics`, `rng` and `artifacts` crates; knows nothing of training. The
//! tasks' own worlds live in their folders under `tasks/`.

mod arm;
mod dataset;
mod env;
pub mod pendulum;

pub use arm::{Arm, ArmError};
pub use dataset::{Dataset, DatasetMeta};
pub use env::{StepOutput, VecEnv};
