//! The `tsl` pipeline: configs, the stages of a run and what they write.
//!
//! Circle: expert -> dataset -> teacher -> transfer -> student -> evaluation -> report; Tennis:
//! PPO expert -> its evaluation (`expert.json`, Fig. 11) -> its balanced datasets -> the teacher
//! VAEs -> the students -> (beyond the paper) PPO boosted from the students against PPO from scratch
//! (`stages::boost`, summarised by `boost_summary`) -> the assistive games with scripted players
//! (Fig. 12, 13) -> report. The stages live in
//! [`stages`]; [`TaskRun`] is the one place a task is picked (it holds the subcommands);
//! [`AnyConfig`] tells the tasks' TOML configs apart ([`LoadedConfig`] for Circle, [`TennisRun`]
//! for Tennis) and [`settings`] reads and checks them; [`bench`] times the hot loops; [`play`] builds
//! the live scenes of `tsl play` from a run's models and [`people`] keeps the games people played. Depends on every library crate of the workspace; the `tsl` binary only parses
//! arguments and calls in here.

pub mod bench;
mod boost_summary;
pub mod config;
pub mod figures;
pub mod layout;
pub mod people;
pub mod play;
pub mod progress;
mod report_page;
pub mod settings;
pub mod stages;
pub mod steering;
pub mod summary;
pub mod task;
pub mod tennis_config;
pub mod tennis_figures;
mod tennis_report;
pub mod tennis_students;
pub mod tennis_summary;

pub use config::{Config, LoadedConfig};
pub use play::PlaySetup;
pub use settings::{Loaded, RunSettings};
pub use stages::Context;
pub use stages::tennis_eval::run_teacher_agent;
pub use summary::Summary;
pub use task::{AnyConfig, TaskRun};
pub use tennis_config::TennisRun;
pub use tennis_summary::TennisSummary;
