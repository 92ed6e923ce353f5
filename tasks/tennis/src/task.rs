//! The Tennis task behind the CLI's one interface: each subcommand of [`TaskRun`] on a Tennis run.

use std::path::Path;

use anyhow::{Result, bail};
use serde_json::Value;
use tsl_pipeline::{Extra, ExtraDone, Loaded, Overrides, PlaySetup, SceneRequest, StudentJobs, Task, TaskRun};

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

    /// A learned expert, the CoachGAN baseline, boost and the people's games.
    fn extras(&self) -> &'static [&'static str] {
        &tsl_pipeline::EXTRA_COMMANDS
    }
}

/// A Tennis run.
struct TennisTaskRun(Context);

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

    fn eval(&self, student: Option<&str>) -> Result<Value> {
        if let Some(s) = student {
            bail!("{}: --student {s}: the Tennis run has no students yet", self.0.config.path.display());
        }
        Ok(serde_json::to_value(stages::eval_tennis(&self.0)?)?)
    }

    fn run(&self, _students: &StudentJobs) -> Result<Value> {
        Ok(serde_json::to_value(stages::run(&self.0)?)?)
    }

    fn live_scene(&self, request: SceneRequest) -> Result<PlaySetup> {
        crate::scene::play_setup(&self.0, request)
    }

    fn extra(&self, command: Extra<'_>) -> Result<ExtraDone> {
        let line = |line: String| ExtraDone { line, report: None };
        Ok(match command {
            Extra::TrainExpert { restart } => line(self.train_expert(restart)?),
            Extra::EvalExpert => {
                let report = serde_json::to_value(stages::eval_expert(&self.0)?)?;
                let (json, plots) = (self.0.dir.expert_report(), self.0.dir.root().join("plots"));
                ExtraDone { line: format!("wrote {} and {}", json.display(), plots.display()), report: Some(report) }
            }
            Extra::Coachgan { student } => line(stages::coachgan(&self.0, student)?.describe(student)),
            Extra::Boost { student } => {
                line(crate::report::boost::describe(&stages::boost(&self.0, student)?, student))
            }
            Extra::SavePlayed { player, scene, driver } => match scene.as_any().downcast_ref::<TennisLive>() {
                Some(t) => {
                    let path = crate::people::save_games(&self.0, player, t.finished(), driver)?;
                    line(format!("wrote {}", path.display()))
                }
                None => bail!("--player: only Tennis games are saved for the study (use a Tennis config)"),
            },
        })
    }
}

impl TennisTaskRun {
    /// `tsl train-expert`, and its line.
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
}
