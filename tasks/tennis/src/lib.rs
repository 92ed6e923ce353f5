//! The Tennis task of the paper (Sect. 5.1, 6.2), whole: an nR planar arm whose last link is a
//! bat keeps a ball bouncing against a wall, aiming each impact at a target height, and a person
//! steers it with a 1-D code z.
//!
//! - [`env`](mod@env): the ball, the wall and the bat; whole games with any policy, cut into shots.
//! - [`expert`]: the expert, trained with PPO ([`expert::training`]) and evaluated (Fig. 11,
//!   [`expert::evaluation`]); [`expert::datasets`] cuts its games into datasets balanced over
//!   impact heights; [`teachers`] trains the teacher VAEs; [`agents`] loads any of them by name.
//! - [`transfer`]: the [`tsl_transfer::TransferTask`] of Tennis: the pairs of the teacher's
//!   recorded games ([`transfer::pairs`]), the Eq. 13 loss ([`transfer::loss`]), the ball terms
//!   ([`transfer::ball`]), its written-out gradient ([`transfer::gradient`]) and the own-state
//!   rounds ([`transfer::own_states`]); the stage is [`transfer::stage`].
//! - [`retarget`]: a student's own joint path to the frozen teacher's strikes (issue 40's
//!   retargeter; its bounds: the `retarget_bound` example).
//! - [`coachgan`]: the CoachGAN baseline of Sect. 3 (its stage: [`coachgan::stage`]); [`boost`]:
//!   PPO from a TSL student against PPO from scratch.
//! - [`assistive`]: decoders as controllers, the players that steer them and seeded whole games;
//!   [`stages::eval`] plays the assistive games (Fig. 12, 13); [`people`] keeps the games people
//!   played.
//! - [`bench`](mod@bench): the task's loop of `tsl bench`.
//! - [`live`]: the scene of `tsl play`; [`report`] writes what a run shows (the summary, the
//!   figures, the page).
//! - [`Tennis`]: the task's entry in the CLI's registry ([`tsl_pipeline::Task`]).
//!
//! Depends on the task-independent crates: `envs`, `kinematics`, `models`, `ppo`, `transfer`,
//! `report`, `assist`, `pipeline`, `artifacts` and `rng`.

pub mod agents;
pub mod assistive;
pub mod bench;
pub mod boost;
pub mod coachgan;
pub mod config;
pub mod env;
pub mod expert;
pub mod impact_figure;
pub mod live;
#[cfg(test)]
mod live_tests;
pub mod paths;
pub mod people;
pub mod records;
pub mod report;
pub mod retarget;
mod scene;
pub mod stages;
mod task;
pub mod teachers;
pub mod transfer;

pub use config::TennisRun;
pub use task::Tennis;
