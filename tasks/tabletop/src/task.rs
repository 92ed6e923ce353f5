//! The tabletop task behind the CLI's one interface: its stages as every arm task's
//! ([`tsl_arm_task::ArmStages`]).

use std::path::Path;

use anyhow::Result;
use tsl_arm_task::{ArmStages, ArmTaskRun, VaeRecord};
use tsl_pipeline::{Loaded, Overrides, PlaySetup, SceneRequest, Task, TaskRun};

use crate::config::{Arms, Config};
use crate::stages::{self, Context, Run};
use crate::summary::Summary;

/// The tabletop task (`task = "tabletop"`): real arms from URDF.
pub struct Tabletop;

impl Task for Tabletop {
    fn name(&self) -> &'static str {
        "tabletop"
    }

    fn open(&self, text: &str, path: &Path, o: Overrides) -> Result<Box<dyn TaskRun>> {
        let config: Loaded<Config> = Loaded::parse(text, path)?;
        let arms = Arms::load(&config.config, path)?;
        Ok(Box::new(ArmTaskRun(Run { ctx: Context::new(config, o.out, o.seed, o.device), arms })))
    }
}

impl ArmStages for Run {
    type Settings = Config;
    type Summary = Summary;
    const TASK: &'static str = "tabletop";

    fn ctx(&self) -> &Context {
        &self.ctx
    }

    fn students(&self) -> Vec<String> {
        self.arms.students.keys().cloned().collect()
    }

    fn gen_expert(&self) -> Result<String> {
        let r = stages::gen_expert(self)?;
        Ok(format!("expert: {} samples, {} limit events, {:.2} s", r.samples, r.limit_events, r.seconds))
    }

    fn train_teacher(&self) -> Result<VaeRecord> {
        stages::train_teacher(self)
    }

    fn transfer(&self, student: &str) -> Result<String> {
        let r = stages::transfer(self, student)?;
        let (mm, deg) =
            (r.task.position_mm.last().copied().unwrap_or(f64::NAN), r.task.orientation_deg.last().copied());
        Ok(format!(
            "transfer {student}: final TSL loss {:.3e}, {mm:.3} mm, {:.3} deg after the horizon, {:.1} s",
            r.final_loss,
            deg.unwrap_or(f64::NAN),
            r.seconds
        ))
    }

    fn direct_vae(&self, student: &str) -> Result<VaeRecord> {
        stages::direct_vae(self, student)
    }

    fn eval(&self, students: &[String]) -> Result<Summary> {
        stages::eval(self, students)
    }

    fn live_scene(&self, request: SceneRequest) -> Result<PlaySetup> {
        crate::scene::play_setup(self, request)
    }
}
