//! The Circle task's entry in the CLI's registry: a planar task
//! ([`tsl_planar_task::open`]) of Circle's config.

use std::path::Path;

use anyhow::Result;
use tsl_pipeline::{Overrides, Task, TaskRun};
use tsl_planar_task::PlanarRegion;

use crate::config::Config;
use crate::env::CircleTask;

/// The Circle task (`task = "circle"`, the default when a config names none).
pub struct Circle;

impl Task for Circle {
    fn name(&self) -> &'static str {
        CircleTask::NAME
    }

    fn open(&self, text: &str, path: &Path, o: Overrides) -> Result<Box<dyn TaskRun>> {
        tsl_planar_task::open::<Config>(text, path, o)
    }
}
