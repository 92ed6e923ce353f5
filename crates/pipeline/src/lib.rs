//! The `tsl` pipeline: configs, the stages of a run and what they write.
//!
//! Circle: expert -> dataset -> teacher -> transfer -> student -> evaluation -> report; Tennis:
//! PPO expert -> its evaluation (`expert.json`, Fig. 11) -> its balanced dataset. One function
//! per CLI subcommand in [`stages`]; [`AnyConfig`] tells the tasks' TOML configs apart
//! ([`LoadedConfig`] for Circle, [`TennisRun`] for Tennis) and checks them; [`bench`] times the
//! hot loops. Depends on every library crate of the workspace; the `tsl` binary only parses
//! arguments and calls in here.

pub mod bench;
pub mod config;
pub mod figures;
pub mod layout;
pub mod progress;
mod report_page;
pub mod stages;
pub mod summary;
pub mod tennis_config;
pub mod tennis_figures;

pub use config::{AnyConfig, Config, Loaded, LoadedConfig, RunSettings};
pub use stages::Context;
pub use summary::Summary;
pub use tennis_config::TennisRun;
