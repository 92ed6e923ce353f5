//! The Circle task behind the CLI's one interface: each subcommand of [`TaskRun`] on a Circle run.

use std::path::Path;

use anyhow::Result;
use serde_json::Value;
use tsl_pipeline::{Loaded, Overrides, PlaySetup, SceneRequest, StudentJobs, Task, TaskRun};

use crate::config::Config;
use crate::stages::{self, Context};

/// The Circle task (`task = "circle"`, the default when a config names none).
pub struct Circle;

impl Task for Circle {
    fn name(&self) -> &'static str {
        "circle"
    }

    fn open(&self, text: &str, path: &Path, o: Overrides) -> Result<Box<dyn TaskRun>> {
        let config: Loaded<Config> = Loaded::parse(text, path)?;
        Ok(Box::new(CircleRun(Context::new(config, o.out, o.seed, o.device))))
    }
}

/// A Circle run.
struct CircleRun(Context);

impl TaskRun for CircleRun {
    fn task(&self) -> &'static str {
        "circle"
    }

    fn config_path(&self) -> &Path {
        &self.0.config.path
    }

    fn root(&self) -> &Path {
        self.0.dir.root()
    }

    fn gen_expert(&self) -> Result<String> {
        let r = stages::gen_expert(&self.0)?;
        Ok(format!("expert: {} samples in {:.2} s", r.samples, r.seconds))
    }

    fn train_teacher(&self) -> Result<String> {
        Ok(stages::train_teacher(&self.0)?.line())
    }

    fn transfer(&self, student: &str) -> Result<String> {
        let r = stages::transfer(&self.0, student)?;
        Ok(format!("transfer {student}: final TSL loss {:.3e}, {:.1} s", r.final_loss, r.seconds))
    }

    fn eval(&self, student: Option<&str>) -> Result<Value> {
        let students = match student {
            Some(s) => vec![s.to_string()],
            None => self.0.settings().students.keys().cloned().collect(),
        };
        Ok(serde_json::to_value(stages::eval(&self.0, &students)?)?)
    }

    fn run(&self, students: &StudentJobs) -> Result<Value> {
        Ok(serde_json::to_value(stages::run(&self.0, students)?)?)
    }

    fn live_scene(&self, request: SceneRequest) -> Result<PlaySetup> {
        crate::scene::play_setup(&self.0, request)
    }
}
