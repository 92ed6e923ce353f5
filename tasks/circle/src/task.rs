//! The Circle task behind the CLI's one interface: its stages as every arm task's
//! ([`tsl_arm_task::ArmStages`]).

use std::path::Path;

use anyhow::Result;
use tsl_arm_task::{ArmStages, ArmTaskRun, VaeRecord};
use tsl_pipeline::{Loaded, Overrides, PlaySetup, SceneRequest, Task, TaskRun};

use crate::config::Config;
use crate::stages::{self, Context};
use crate::summary::Summary;

/// The Circle task (`task = "circle"`, the default when a config names none).
pub struct Circle;

impl Task for Circle {
    fn name(&self) -> &'static str {
        "circle"
    }

    fn open(&self, text: &str, path: &Path, o: Overrides) -> Result<Box<dyn TaskRun>> {
        let config: Loaded<Config> = Loaded::parse(text, path)?;
        Ok(Box::new(ArmTaskRun(CircleRun(Context::new(config, o.out, o.seed, o.device)))))
    }
}

/// A Circle run.
struct CircleRun(Context);

impl ArmStages for CircleRun {
    type Settings = Config;
    type Summary = Summary;
    const TASK: &'static str = "circle";

    fn ctx(&self) -> &Context {
        &self.0
    }

    fn students(&self) -> Vec<String> {
        self.0.settings().students.keys().cloned().collect()
    }

    fn gen_expert(&self) -> Result<String> {
        let r = stages::gen_expert(&self.0)?;
        Ok(format!("expert: {} samples in {:.2} s", r.samples, r.seconds))
    }

    fn train_teacher(&self) -> Result<VaeRecord> {
        stages::train_teacher(&self.0)
    }

    fn transfer(&self, student: &str) -> Result<String> {
        let r = stages::transfer(&self.0, student)?;
        Ok(format!("transfer {student}: final TSL loss {:.3e}, {:.1} s", r.final_loss, r.seconds))
    }

    fn direct_vae(&self, student: &str) -> Result<VaeRecord> {
        stages::direct_vae(&self.0, student)
    }

    fn eval(&self, students: &[String]) -> Result<Summary> {
        stages::eval(&self.0, students)
    }

    fn live_scene(&self, request: SceneRequest) -> Result<PlaySetup> {
        crate::scene::play_setup(&self.0, request)
    }
}
