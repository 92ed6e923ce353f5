//! The planar arm tasks' skeleton: a planar chain's effector moves over a region of the plane,
//! steered by z, and everything of such a task but its region and its expert's walk, written
//! once. Circle is its instance; a new planar task gives a region ([`PlanarRegion`]), an IK
//! expert and one line declaring its config ([`planar_config!`]).
//!
//! - [`region`]: what a planar task gives, its region; [`config`]: the config struct every
//!   planar task declares ([`planar_config!`]); [`settings`]: what the stages read of it, its
//!   arms and their checks.
//! - [`transfer`]: the [`tsl_transfer::TransferTask`] of a planar pair (Eq. 11-12 on the
//!   effector), its start pools and the steering phase; [`drift`]: the Fig. 10 measurement;
//!   [`steering`]: steering for seconds with a z that moves every step (beyond the paper).
//! - [`stages`]: expert, teacher, transfer, direct VAEs and evaluation; [`records`]: the run's
//!   context and what each stage records, below the stages and what reads them; [`summary`],
//!   [`figures`] and [`report`]: what a run writes.
//! - [`live`]: the scene of `tsl play`; [`task`]: a planar run behind the CLI's interface.
//!
//! Depends on the arm tasks' skeleton `arm_task` (the live frame, the VAE stages, the
//! evaluation) and the task-independent crates: `envs`, `kinematics`, `models`, `transfer`,
//! `report`, `assist`, `pipeline` and `rng`.

pub mod config;
pub mod drift;
pub mod figures;
pub mod live;
pub mod records;
pub mod region;
mod report;
mod scene;
pub mod settings;
pub mod stages;
pub mod steering;
pub mod steering_summary;
pub mod summary;
pub mod task;
pub mod transfer;

pub use live::{Planar, PlanarAgent, PlanarLive, PlanarState};
pub use region::PlanarRegion;
pub use settings::{PlanarSettings, RobotConfig, TeacherRobot};
pub use task::open;
pub use transfer::{PlanarTransfer, PoolConfig, PoolSteering};
