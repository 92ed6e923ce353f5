//! The tabletop task behind the CLI's one interface: each subcommand of [`TaskRun`] on a run.

use std::path::Path;

use anyhow::Result;
use serde_json::Value;
use tsl_pipeline::{Loaded, Overrides, PlaySetup, SceneRequest, StudentJobs, Task, TaskRun};

use crate::config::{Arms, Config};
use crate::stages::{self, Context, Run};

/// The tabletop task (`task = "tabletop"`): real arms from URDF.
pub struct Tabletop;

impl Task for Tabletop {
    fn name(&self) -> &'static str {
        "tabletop"
    }

    fn open(&self, text: &str, path: &Path, o: Overrides) -> Result<Box<dyn TaskRun>> {
        let config: Loaded<Config> = Loaded::parse(text, path)?;
        let arms = Arms::load(&config.config, path)?;
        Ok(Box::new(TabletopRun(Run { ctx: Context::new(config, o.out, o.seed, o.device), arms })))
    }
}

/// A tabletop run.
struct TabletopRun(Run);

impl TaskRun for TabletopRun {
    fn task(&self) -> &'static str {
        "tabletop"
    }

    fn config_path(&self) -> &Path {
        &self.0.ctx.config.path
    }

    fn root(&self) -> &Path {
        self.0.ctx.dir.root()
    }

    fn gen_expert(&self) -> Result<String> {
        let r = stages::gen_expert(&self.0)?;
        Ok(format!("expert: {} samples, {} limit events, {:.2} s", r.samples, r.limit_events, r.seconds))
    }

    fn train_teacher(&self) -> Result<String> {
        Ok(stages::train_teacher(&self.0)?.line())
    }

    fn transfer(&self, student: &str) -> Result<String> {
        let r = stages::transfer(&self.0, student)?;
        let (mm, deg) =
            (r.task.position_mm.last().copied().unwrap_or(f64::NAN), r.task.orientation_deg.last().copied());
        Ok(format!(
            "transfer {student}: final TSL loss {:.3e}, {mm:.3} mm, {:.3} deg after the horizon, {:.1} s",
            r.final_loss,
            deg.unwrap_or(f64::NAN),
            r.seconds
        ))
    }

    fn eval(&self, student: Option<&str>) -> Result<Value> {
        let students = match student {
            Some(s) => vec![s.to_string()],
            None => self.0.arms.students.keys().cloned().collect(),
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
