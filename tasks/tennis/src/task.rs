//! The Tennis task behind the CLI's one interface: each subcommand of [`TaskRun`] on a Tennis run.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use serde_json::Value;
use tsl_assist::LiveScene;
use tsl_pipeline::{Loaded, Overrides, PlaySetup, SceneRequest, StudentJobs, Task, TaskRun};

use crate::config::TennisRun;
use crate::live::TennisLive;
use crate::paths::TennisPaths;
use crate::stages::{self, Context};

/// The Tennis task (`task = "tennis"`).
pub struct Tennis;

impl Task for Tennis {
    fn name(&self) -> &'static str {
        "tennis"
    }

    fn open(&self, text: &str, path: &Path, o: Overrides) -> Result<Box<dyn TaskRun>> {
        let config: Loaded<TennisRun> = Loaded::parse(text, path)?;
        Ok(Box::new(TennisTaskRun(Context::new(config, o.out, o.seed, o.device))))
    }
}

/// A Tennis run.
struct TennisTaskRun(Context<TennisRun>);

impl TaskRun for TennisTaskRun {
    fn task(&self) -> &'static str {
        "tennis"
    }

    fn config_path(&self) -> &Path {
        &self.0.config.path
    }

    fn root(&self) -> &Path {
        self.0.dir.root()
    }

    fn train_expert(&self, restart: bool) -> Result<String> {
        let r = stages::train_expert(&self.0, restart)?;
        Ok(format!(
            "expert: {} env steps in {:.1} s ({:.0} env steps/s), training return {:.1}",
            r.env_steps,
            r.train_s,
            r.env_steps_per_s,
            r.final_training_return.unwrap_or(f64::NAN)
        ))
    }

    fn gen_expert(&self) -> Result<String> {
        Ok(stages::gen_tennis_datasets(&self.0)?.describe())
    }

    fn train_teacher(&self) -> Result<String> {
        let lines: Vec<String> = stages::train_tennis_teachers(&self.0)?
            .iter()
            .map(|(kind, r)| {
                format!(
                    "teacher {kind}: reconstruction {:.4}, KL {:.4}, {:.1} s",
                    r.final_reconstruction_loss, r.final_kl, r.seconds
                )
            })
            .collect();
        Ok(lines.join("\n"))
    }

    fn transfer(&self, student: &str) -> Result<String> {
        let lines: Vec<String> =
            stages::transfer_tennis(&self.0, student)?.iter().map(|r| r.describe(student)).collect();
        Ok(lines.join("\n"))
    }

    fn coachgan(&self, student: &str) -> Result<String> {
        Ok(stages::coachgan(&self.0, student)?.describe(student))
    }

    fn boost(&self, student: &str) -> Result<String> {
        Ok(crate::boost_summary::describe(&stages::boost(&self.0, student)?, student))
    }

    fn eval(&self, student: Option<&str>) -> Result<Value> {
        if let Some(s) = student {
            bail!("{}: --student {s}: the Tennis run has no students yet", self.0.config.path.display());
        }
        Ok(serde_json::to_value(stages::eval_tennis(&self.0)?)?)
    }

    fn eval_expert(&self) -> Result<(Value, String)> {
        let report = stages::eval_expert(&self.0)?;
        let line =
            format!("wrote {} and {}", self.0.dir.expert_report().display(), self.0.dir.root().join("plots").display());
        Ok((serde_json::to_value(report)?, line))
    }

    fn run(&self, _students: &StudentJobs) -> Result<Value> {
        Ok(serde_json::to_value(stages::run(&self.0)?)?)
    }

    fn live_scene(&self, request: SceneRequest) -> Result<PlaySetup> {
        crate::scene::play_setup(&self.0, request)
    }

    fn save_played(&self, player: &str, scene: &dyn LiveScene, driver: &str) -> Result<PathBuf> {
        match scene.as_any().downcast_ref::<TennisLive>() {
            Some(t) => crate::people::save_games(&self.0, player, t.finished(), driver),
            None => bail!("--player: only Tennis games are saved for the study (use a Tennis config)"),
        }
    }
}
