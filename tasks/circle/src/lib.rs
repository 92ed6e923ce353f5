//! The Circle task of the paper (Sect. 5.1, 6.1): a planar arm's effector moves along and
//! between two quarter circles, a 5R teacher learns it from an IK expert, and 4R and 3R students
//! learn it from the teacher alone. It is an instance of the planar tasks' skeleton
//! (`planar_task`), which holds its stages, transfer, measurements, figures, report and live
//! scene; this crate gives what is Circle's.
//!
//! - [`env`]: the task region ([`tsl_planar_task::PlanarRegion`]) and its IK expert, which
//!   writes the teacher's dataset.
//! - [`config`]: the run's TOML ([`tsl_planar_task::PlanarSettings`]).
//! - [`bench`]: the task's loop of `tsl bench`.
//! - [`Circle`]: the task's entry in the CLI's registry ([`tsl_pipeline::Task`]).
//!
//! Its tests exercise the skeleton on Circle's region: the transfer's pairs and loss, the drift
//! and steering measurements, and the live scene.
//!
//! Depends on `planar_task` and `arm_task` (the skeletons), and on `envs`, `assist`, `report`,
//! `pipeline`, `models`, `transfer` and `rng`.

pub mod bench;
pub mod config;
pub mod env;
#[cfg(test)]
mod live_tests;
#[cfg(test)]
mod steering_tests;
mod task;
#[cfg(test)]
mod transfer_tests;

pub use config::{Config, LoadedConfig};
pub use task::Circle;

/// The Circle transfer: the planar one on Circle's region.
pub type CircleTransfer = tsl_planar_task::PlanarTransfer<env::CircleTask>;
/// A Circle decoder and the arm it moves.
pub type CircleAgent = tsl_planar_task::PlanarAgent<env::CircleTask>;
/// The Circle scene of `tsl play`.
pub type CircleLive = tsl_planar_task::PlanarLive<env::CircleTask>;
