//! The Circle task of the paper (Sect. 5.1, 6.1), whole: a planar arm's effector moves along and
//! between two quarter circles, a 5R teacher learns it from an IK expert, and 4R and 3R students
//! learn it from the teacher alone.
//!
//! - [`env`]: the task region and its IK expert, which writes the teacher's dataset.
//! - [`transfer`]: the [`tsl_transfer::TransferTask`] of Circle (Eq. 11-12 on the effector),
//!   its start pools and the steering phase; [`drift`]: the Fig. 10 measurement; [`steering`]:
//!   steering for seconds with a z that moves every step (beyond the paper).
//! - [`stages`]: expert, teacher, transfer, direct VAEs and evaluation; [`config`]: the run's
//!   TOML; [`records`]: the run's context and what each stage records, below the stages and
//!   what reads them; [`summary`], [`figures`] and [`report`]: what a run writes.
//! - [`bench`]: the task's loop of `tsl bench`.
//! - [`live`]: the scene of `tsl play`.
//! - [`Circle`]: the task's entry in the CLI's registry ([`tsl_pipeline::Task`]).
//!
//! Depends on the arm tasks' skeleton `arm_task` (the live frame, the VAE stages) and the
//! task-independent crates: `envs`, `kinematics`, `models`, `transfer`,
//! `report`, `assist`, `pipeline`, `artifacts` and `rng`.

pub mod bench;
pub mod config;
pub mod drift;
pub mod env;
pub mod figures;
pub mod live;
#[cfg(test)]
mod live_tests;
pub mod records;
mod report;
mod scene;
pub mod stages;
pub mod steering;
pub mod steering_summary;
#[cfg(test)]
mod steering_tests;
pub mod summary;
mod task;
pub mod transfer;
#[cfg(test)]
mod transfer_tests;

pub use config::{Config, LoadedConfig};
pub use task::Circle;
