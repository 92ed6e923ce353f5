//! The tasks this build knows, registered once: the CLI opens every config through [`open`], and
//! a task is picked here and nowhere else.

use std::path::Path;

use anyhow::{Result, bail};
use serde::Deserialize;
use tsl_pipeline::settings::read_config;
use tsl_pipeline::{Overrides, Task, TaskRun};

pub mod bench;

/// Every task of this build; the first is the one a config without a `task` key runs. Adding a
/// task is adding its crate's [`Task`] here.
pub const TASKS: &[&dyn Task] = &[&tsl_circle::Circle, &tsl_tennis::Tennis, &tsl_tabletop::Tabletop];

/// The lines `tsl --help` ends with: each command only some tasks have, and which tasks have it.
pub fn extras_help() -> String {
    let mut text = String::from("Commands only some tasks have (every task has the others):");
    for command in tsl_pipeline::EXTRA_COMMANDS {
        let tasks: Vec<&str> = TASKS.iter().filter(|t| t.extras().contains(&command)).map(|t| t.name()).collect();
        let tasks = if tasks.is_empty() { "none in this build".to_string() } else { tasks.join(", ") };
        text.push_str(&format!("\n  tsl {command}: {tasks}"));
    }
    text
}

/// Loads `config` as a run of the task its `task` key names; `overrides` replace the config's
/// `out`, `seed` and `device` when given.
pub fn open(config: &Path, overrides: Overrides) -> Result<Box<dyn TaskRun>> {
    let text = read_config(config)?;
    task_of(&text, config)?.open(&text, config, overrides)
}

/// The task a config's text names (only its `task` key is read here; the task's own parse
/// reports every other problem).
pub fn task_of(text: &str, path: &Path) -> Result<&'static dyn Task> {
    #[derive(Deserialize)]
    struct TaskOnly {
        task: String,
    }
    let name = toml::from_str::<TaskOnly>(text).map(|t| t.task).unwrap_or_default();
    if name.is_empty() {
        return Ok(TASKS[0]);
    }
    match TASKS.iter().find(|t| t.name() == name) {
        Some(task) => Ok(*task),
        None => {
            let known: Vec<&str> = TASKS.iter().map(|t| t.name()).collect();
            bail!("{}: field `task`: unknown task `{name}` (this build knows {})", path.display(), known.join(", "))
        }
    }
}
