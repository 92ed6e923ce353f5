//! The one interface every task offers the CLI: a [`Task`] opens a config of its own into a
//! [`TaskRun`], whose methods are the subcommands. The CLI's registry lists the tasks; nothing
//! else picks one.

use std::path::{Path, PathBuf};

use anyhow::Result;
use serde_json::Value;
use tsl_assist::{LiveScene, SESSION_FORMAT, SessionHeader};
use tsl_models::DeviceKind;

use crate::context::Context;
use crate::settings::RunSettings;
use crate::student_jobs::StudentJobs;

/// What the command line overrides of a config's run-wide keys.
#[derive(Debug, Clone, Copy, Default)]
pub struct Overrides<'a> {
    pub out: Option<&'a Path>,
    pub seed: Option<u64>,
    pub device: Option<DeviceKind>,
}

/// A task of the workspace, known by the value of its configs' `task` key.
pub trait Task: Sync {
    /// The `task` key's value (`task = "NAME"`).
    fn name(&self) -> &'static str;
    /// Opens a run from the config `text` read from `path`; a broken config is refused in one
    /// line naming the file and the field.
    fn open(&self, text: &str, path: &Path, overrides: Overrides) -> Result<Box<dyn TaskRun>>;
    /// The commands of [`EXTRA_COMMANDS`] this task has (its run answers them in
    /// [`TaskRun::extra`]); `tsl --help` lists them by task.
    fn extras(&self) -> &'static [&'static str] {
        &[]
    }
}

/// A scene ready to play, and the header its recording carries.
pub struct PlaySetup {
    pub scene: Box<dyn LiveScene>,
    pub header: SessionHeader,
}

impl PlaySetup {
    /// `scene` of the run `ctx`, with the header of a recording of it: the scene's task and
    /// agent, the config's hash, the run's `play` seed and whether a ghost is drawn.
    pub fn new<C: RunSettings>(ctx: &Context<C>, scene: impl LiveScene, ghost: bool) -> Self {
        let header = SessionHeader {
            tsl_play: SESSION_FORMAT,
            task: scene.task().to_string(),
            config_hash: ctx.config.hash.clone(),
            seed: ctx.seed_for("play"),
            agent: scene.agent().to_string(),
            ghost,
        };
        Self { scene: Box::new(scene), header }
    }
}

/// The error of an `--agent` that is none of `teacher`, the config's students and their
/// `random-NAME` baselines.
pub fn unknown_agent(path: &Path, agent: &str, students: &[&String]) -> anyhow::Error {
    let names: Vec<String> = students.iter().flat_map(|s| [s.to_string(), format!("random-{s}")]).collect();
    anyhow::anyhow!(
        "{}: --agent {agent}: not an agent of this config (it has teacher, {})",
        path.display(),
        names.join(", ")
    )
}

/// What `tsl play` asks of a scene.
#[derive(Debug, Clone, Copy)]
pub struct SceneRequest<'a> {
    /// The agent in control at the start: `teacher`, a student's name, or `random-NAME`.
    pub agent: &'a str,
    /// Draw the teacher beside it on the same z.
    pub ghost: bool,
    /// Which of the task's teachers, where it has several.
    pub teacher: Option<&'a str>,
    /// The person whose games are saved afterwards (`--player`), checked before the session.
    pub player: Option<&'a str>,
}

/// A command only some tasks have (a task lists its own in [`Task::extras`]).
pub enum Extra<'a> {
    /// `tsl train-expert`: a learned expert (anew when `restart`).
    TrainExpert { restart: bool },
    /// `tsl eval --expert`: the learned expert's evaluation.
    EvalExpert,
    /// `tsl coachgan --student NAME`: the CoachGAN baseline.
    Coachgan { student: &'a str },
    /// `tsl boost --student NAME`: PPO from the TSL student against PPO from scratch.
    Boost { student: &'a str },
    /// `tsl play --player NAME`: keeps the games that ended in `scene` as NAME's.
    SavePlayed { player: &'a str, scene: &'a dyn LiveScene, driver: &'a str },
}

/// Every command of [`Extra`], as `tsl` spells it.
pub const EXTRA_COMMANDS: [&str; 5] = ["train-expert", "eval --expert", "coachgan", "boost", "play --player"];

impl Extra<'_> {
    /// The command as `tsl` spells it (one of [`EXTRA_COMMANDS`]).
    pub fn command(&self) -> &'static str {
        let at = match self {
            Extra::TrainExpert { .. } => 0,
            Extra::EvalExpert => 1,
            Extra::Coachgan { .. } => 2,
            Extra::Boost { .. } => 3,
            Extra::SavePlayed { .. } => 4,
        };
        EXTRA_COMMANDS[at]
    }
}

/// What an extra command did: a line to say, and a report to print, when it makes one.
pub struct ExtraDone {
    pub line: String,
    pub report: Option<Value>,
}

/// A run of one task with its folder, seed and device settled: the CLI's subcommands. A stage
/// the task does not have answers with [`TaskRun::unsupported`].
pub trait TaskRun {
    /// The task's name (its configs' `task` value).
    fn task(&self) -> &'static str;
    /// The config the run was opened from.
    fn config_path(&self) -> &Path;
    /// The run folder.
    fn root(&self) -> &Path;
    /// `tsl gen-expert`: the teacher's expert dataset; returns a line saying what was written.
    fn gen_expert(&self) -> Result<String>;
    /// `tsl train-teacher`: the task's teacher VAEs.
    fn train_teacher(&self) -> Result<String>;
    /// `tsl transfer --student NAME`.
    fn transfer(&self, student: &str) -> Result<String>;
    /// `tsl eval`: summary.json, the figures and report.html (of `student` alone, or all).
    fn eval(&self, student: Option<&str>) -> Result<Value>;
    /// `tsl run`: every stage the task has, in order; returns the summary. `students` says where
    /// students that train in processes of their own train.
    fn run(&self, students: &StudentJobs) -> Result<Value>;
    /// `tsl play`: the live scene of the run's models.
    fn live_scene(&self, request: SceneRequest) -> Result<PlaySetup>;
    /// A command of [`Task::extras`]; any other is refused with [`TaskRun::unsupported`].
    fn extra(&self, command: Extra<'_>) -> Result<ExtraDone> {
        Err(self.unsupported(command.command()))
    }
    /// Where the run's report page is.
    fn report_path(&self) -> PathBuf {
        self.root().join("report.html")
    }
    /// The run folder's writer lock for `command` (held until dropped): a second writer of the
    /// same folder is refused with the holder's pid and command.
    fn lock(&self, command: &str) -> Result<tsl_artifacts::FolderLock> {
        Ok(tsl_artifacts::FolderLock::acquire(self.root(), command)?)
    }
    /// The error of a command this task does not have.
    fn unsupported(&self, command: &str) -> anyhow::Error {
        anyhow::anyhow!(
            "{}: field `task`: the {} task has no `tsl {command}` (`tsl --help` says which tasks have it)",
            self.config_path().display(),
            self.task()
        )
    }
}
