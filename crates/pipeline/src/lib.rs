//! What every task's run shares: the [`Task`] interface the CLI dispatches through, the run
//! folder's layout ([`layout`]), the stages' [`Context`], the configs' common keys and strict TOML
//! reading ([`settings`]), progress bars ([`progress`]), the figures of a run
//! ([`FigureWriter`]) and students trained in child processes ([`student_jobs`]). It names no
//! task: each task's crate implements [`Task`] over these. Depends on `tsl-artifacts`,
//! `tsl-models` (the device), `tsl-assist` (the live-scene interface) and `tsl-rng`.

pub mod context;
mod figure_writer;
pub mod layout;
pub mod progress;
pub mod settings;
pub mod student_jobs;
pub mod task;

pub use context::{Context, require, seconds};
pub use figure_writer::{Figure, FigureWriter};
pub use layout::RunDir;
pub use settings::{Loaded, RunHeader, RunSettings};
pub use student_jobs::{StudentJobs, StudentProcess, exit_with_parent, train_students};
pub use task::{EXTRA_COMMANDS, Extra, ExtraDone, Overrides, PlaySetup, SceneRequest, Task, TaskRun, unknown_agent};
