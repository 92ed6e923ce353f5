//! The one place the pipeline picks a task: a config of any task, told apart by its `task` key,
//! and the run it opens, whose methods are the CLI's subcommands.

use std::path::Path;

use anyhow::{Result, bail};
use serde::Deserialize;
use serde_json::Value;
use tsl_models::DeviceKind;

use crate::config::LoadedConfig;
use crate::settings::{Loaded, read_config};
use crate::stages::{self, Context};
use crate::tennis_config::TennisRun;

/// A config of any task, told apart by its `task` key.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one per process: boxing would buy nothing
pub enum AnyConfig {
    Circle(LoadedConfig),
    Tennis(Loaded<TennisRun>),
}

impl AnyConfig {
    pub fn load(path: &Path) -> Result<Self> {
        let text = read_config(path)?;
        #[derive(Deserialize)]
        struct TaskOnly {
            task: String,
        }
        // Only the `task` key is read here; the full parse below reports every other problem.
        let task = toml::from_str::<TaskOnly>(&text).map(|t| t.task).unwrap_or_default();
        match task.as_str() {
            "tennis" => Ok(Self::Tennis(Loaded::parse(&text, path)?)),
            "circle" | "" => Ok(Self::Circle(Loaded::parse(&text, path)?)),
            other => {
                bail!("{}: field `task`: unknown task `{other}` (this build knows circle, tennis)", path.display())
            }
        }
    }
}

/// A run of either task, with its folder, seed and device settled.
#[allow(clippy::large_enum_variant)] // one per process: boxing would buy nothing
pub enum TaskRun {
    Circle(Context),
    Tennis(Context<TennisRun>),
}

impl TaskRun {
    /// Loads `config`; `out`, `seed` and `device` override the config's when given.
    pub fn open(config: &Path, out: Option<&Path>, seed: Option<u64>, device: Option<DeviceKind>) -> Result<Self> {
        Ok(match AnyConfig::load(config)? {
            AnyConfig::Circle(c) => Self::Circle(Context::new(c, out, seed, device)),
            AnyConfig::Tennis(c) => Self::Tennis(Context::new(c, out, seed, device)),
        })
    }

    fn path(&self) -> &Path {
        match self {
            Self::Circle(ctx) => &ctx.config.path,
            Self::Tennis(ctx) => &ctx.config.path,
        }
    }

    /// The Tennis run, or an error naming the command and the config it needs.
    pub fn tennis(&self, command: &str) -> Result<&Context<TennisRun>> {
        match self {
            Self::Tennis(ctx) => Ok(ctx),
            Self::Circle(_) => bail!(
                "{}: field `task`: `tsl {command}` needs a Tennis config (task = \"tennis\"), e.g. configs/tennis.toml",
                self.path().display()
            ),
        }
    }

    /// `tsl gen-expert`: the teacher's expert dataset; returns a line saying what was written.
    pub fn gen_expert(&self) -> Result<String> {
        Ok(match self {
            Self::Circle(ctx) => {
                let r = stages::gen_expert(ctx)?;
                format!("expert: {} samples in {:.2} s", r.samples, r.seconds)
            }
            Self::Tennis(ctx) => stages::gen_tennis_datasets(ctx)?.describe(),
        })
    }

    /// `tsl train-teacher`: the teacher VAE (Circle) or every teacher kind (Tennis).
    pub fn train_teacher(&self) -> Result<String> {
        Ok(match self {
            Self::Circle(ctx) => {
                let r = stages::train_teacher(ctx)?;
                format!(
                    "teacher: reconstruction {:.4}, KL {:.4}, {:.1} s",
                    r.final_reconstruction_loss, r.final_kl, r.seconds
                )
            }
            Self::Tennis(ctx) => {
                let lines: Vec<String> = stages::train_tennis_teachers(ctx)?
                    .iter()
                    .map(|(kind, r)| {
                        format!(
                            "teacher {kind}: reconstruction {:.4}, KL {:.4}, {:.1} s",
                            r.final_reconstruction_loss, r.final_kl, r.seconds
                        )
                    })
                    .collect();
                lines.join("\n")
            }
        })
    }

    /// `tsl transfer --student NAME`.
    pub fn transfer(&self, student: &str) -> Result<String> {
        match self {
            Self::Circle(ctx) => {
                let r = stages::transfer(ctx, student)?;
                Ok(format!("transfer {student}: final TSL loss {:.3e}, {:.1} s", r.final_loss, r.seconds))
            }
            Self::Tennis(ctx) => {
                let lines: Vec<String> = stages::transfer_tennis(ctx, student)?
                    .iter()
                    .map(|r| {
                        format!(
                            "transfer {}/{student}: final loss {:.3e}, bat point {:.4} L after the horizon, {} of {} pairs unreachable, {:.1} s ({:.1} s of training steps, {:.1} s of replays)",
                            r.teacher,
                            r.final_loss,
                            r.distance_ratio.last().copied().unwrap_or(f64::NAN),
                            r.unreachable_pairs,
                            r.pairs,
                            r.seconds,
                            r.training_seconds,
                            r.replay_seconds
                        ) + &r.warning.as_ref().map(|w| format!("\nwarning: {}/{student}: {w}", r.teacher)).unwrap_or_default()
                    })
                    .collect();
                Ok(lines.join("\n"))
            }
        }
    }

    /// `tsl coachgan --student NAME` (Tennis): the CoachGAN baseline; returns a line per result.
    pub fn coachgan(&self, student: &str) -> Result<String> {
        let r = stages::coachgan(self.tennis("coachgan")?, student)?;
        let tsl: Vec<String> = r.tsl_first_return.iter().map(|(k, v)| format!("TSL {k}/{student} {v:.3}")).collect();
        Ok(format!(
            "coachgan {student}: {:.1} s; proposal error / L p50 {:.4} p90 {:.4} (untrained {:.4}, teacher {:.4}); \
             interception {:.3} of {} serves (untrained {:.3}, teacher {:.3}); first return: {}expert {:.3}",
            r.seconds,
            r.proposal_error.p50,
            r.proposal_error.p90,
            r.random_init_proposal_error.p50,
            r.teacher_proposal_error.p50,
            r.interception,
            r.serves,
            r.random_init_interception,
            r.teacher_interception,
            tsl.iter().map(|t| format!("{t}, ")).collect::<String>(),
            r.expert_first_return
        ))
    }

    /// `tsl boost --student NAME` (Tennis): PPO from the TSL student against PPO from scratch;
    /// returns a line per run and the speedup.
    pub fn boost(&self, student: &str) -> Result<String> {
        let r = stages::boost(self.tennis("boost")?, student)?;
        let mut lines: Vec<String> = r
            .runs
            .iter()
            .map(|run| {
                let at = |s: Option<usize>| s.map_or("not reached".to_string(), |s| format!("{s} env steps"));
                let last = run.curve.last().map_or(f64::NAN, |p| p.mean_bounces);
                format!(
                    "boost {student} {} (seed {}): 10 contacts at {}, the expert's {:.1} at {}; {last:.2} contacts at the end, {:.1} s",
                    run.mode,
                    run.seed,
                    at(run.steps_to_10),
                    r.expert_mean_bounces,
                    at(run.steps_to_expert),
                    run.train_s
                )
            })
            .collect();
        let row = crate::boost_summary::row(&r);
        lines.push(match (row.speedup_to_10, row.speedup_to_10_at_least) {
            (Some(s), _) => format!("boost {student}: speedup to 10 contacts {s:.2}x"),
            (None, Some(s)) => {
                format!("boost {student}: speedup to 10 contacts more than {s:.2}x (scratch's median not reached)")
            }
            _ => format!("boost {student}: boost's median did not reach 10 contacts"),
        });
        Ok(lines.join("\n"))
    }

    /// `tsl eval`: summary.json, the figures and report.html (Circle: of `student` or all).
    pub fn eval(&self, student: Option<&str>) -> Result<Value> {
        Ok(match self {
            Self::Circle(ctx) => {
                let students = match student {
                    Some(s) => vec![s.to_string()],
                    None => ctx.config.config.students.keys().cloned().collect(),
                };
                serde_json::to_value(stages::eval(ctx, &students)?)?
            }
            Self::Tennis(ctx) => {
                if let Some(s) = student {
                    bail!("{}: --student {s}: the Tennis run has no students yet", self.path().display());
                }
                serde_json::to_value(stages::eval_tennis(ctx)?)?
            }
        })
    }

    /// `tsl run`: every stage in order; returns the summary. `students` says where the Circle
    /// students train (Tennis trains its own in turn).
    pub fn run(&self, students: &stages::StudentJobs) -> Result<Value> {
        Ok(match self {
            Self::Circle(ctx) => serde_json::to_value(stages::run(ctx, students)?)?,
            Self::Tennis(ctx) => serde_json::to_value(stages::run_tennis(ctx)?)?,
        })
    }

    /// The run folder's writer lock for `command` (held until dropped): a second writer of the
    /// same folder is refused with the holder's pid and command. Read-only commands take none.
    pub fn lock(&self, command: &str) -> Result<tsl_artifacts::FolderLock> {
        let dir = match self {
            Self::Circle(ctx) => ctx.dir.root(),
            Self::Tennis(ctx) => ctx.dir.root(),
        };
        Ok(tsl_artifacts::FolderLock::acquire(dir, command)?)
    }

    /// Where the run's report page is.
    pub fn report_path(&self) -> std::path::PathBuf {
        match self {
            Self::Circle(ctx) => ctx.dir.report(),
            Self::Tennis(ctx) => ctx.dir.report(),
        }
    }
}
