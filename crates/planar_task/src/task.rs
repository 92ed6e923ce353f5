//! A planar task behind the CLI's one interface: its stages as every arm task's
//! ([`tsl_arm_task::ArmStages`]).

use std::path::Path;

use anyhow::Result;
use serde::de::DeserializeOwned;
use tsl_arm_task::{ArmStages, ArmTaskRun, VaeRecord};
use tsl_pipeline::{Loaded, Overrides, PlaySetup, SceneRequest, TaskRun};

use crate::region::PlanarRegion;
use crate::settings::PlanarSettings;
use crate::stages::{self, Context};
use crate::summary::Summary;

/// Opens a planar task's run of config `C` from its text: a task's `Task::open`.
pub fn open<C: PlanarSettings + DeserializeOwned>(text: &str, path: &Path, o: Overrides) -> Result<Box<dyn TaskRun>> {
    let config: Loaded<C> = Loaded::parse(text, path)?;
    Ok(Box::new(ArmTaskRun(PlanarRun(Context::new(config, o.out, o.seed, o.device)))))
}

/// A planar run.
struct PlanarRun<C>(Context<C>);

impl<C: PlanarSettings> ArmStages for PlanarRun<C> {
    type Settings = C;
    type Summary = Summary;
    const TASK: &'static str = C::Region::NAME;

    fn ctx(&self) -> &Context<C> {
        &self.0
    }

    fn students(&self) -> Vec<String> {
        self.0.settings().students().keys().cloned().collect()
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
