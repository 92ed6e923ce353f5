//! The tabletop task, whole: real arms from URDF. A Franka Panda's gripper moves over a table,
//! along and between two arcs around the base, pointing down; a Panda teacher learns it from an
//! IK expert, and a UR5e and a Kinova Gen3 (or any arm a config names) learn it from the teacher
//! alone, through the spatial FK, within their joint limits.
//!
//! - [`region`]: the task region and the held orientation; [`arm`]: an arm from its URDF, its
//!   ready posture and IK; [`limits`]: its velocity clamp and position limits, and the count of
//!   limit events; [`expert`]: the resolved-rate IK expert.
//! - [`transfer`]: the [`tsl_transfer::TransferTask`] (Eq. 12 on [`pose_loss`], the position and
//!   geodesic orientation distance) and its start pairs; [`drift`]: the fixed-z measurement;
//!   [`steering`]: steering with a z that moves every step; [`own_states`]: pairs at the states
//!   the student reaches when steered (beyond the paper).
//! - [`stages`]: expert, teacher, transfer, direct VAEs and evaluation; [`config`]: the run's
//!   TOML; [`records`]: the run's context and what each stage records, below the stages and
//!   what reads them; [`summary`], [`figures`] and [`report`]: what a run writes.
//! - [`live`]: the scene of `tsl play` (top and front views; `scene.rs` loads its agents).
//! - [`Tabletop`]: the task's entry in the CLI's registry ([`tsl_pipeline::Task`]).
//!
//! Depends on the arm tasks' skeleton `arm_task` (the live frame, the VAE stages) and the
//! task-independent crates: `kinematics` (spatial chains, the tensor FK), `envs`
//! (datasets), `models`, `transfer`, `report`, `assist`, `pipeline`, `artifacts` and `rng`.

pub mod arm;
pub mod config;
pub mod drift;
pub mod expert;
pub mod figures;
pub mod limits;
pub mod live;
#[cfg(test)]
mod live_tests;
pub mod own_states;
mod placing;
pub mod pose_loss;
pub mod ready;
pub mod records;
pub mod region;
mod report;
mod scene;
pub mod stages;
pub mod steering;
pub mod summary;
mod task;
#[cfg(test)]
mod task_tests;
pub mod transfer;

pub use config::{Config, LoadedConfig};
pub use task::Tabletop;
