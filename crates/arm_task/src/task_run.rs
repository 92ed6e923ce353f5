//! An arm task's run behind the CLI's one interface ([`TaskRun`]): the stages every arm task
//! has ([`ArmStages`]), run in the paper's order by [`run_stages`], and the subcommands that
//! answer with them ([`ArmTaskRun`]).

use std::path::Path;

use anyhow::Result;
use serde::Serialize;
use serde_json::Value;
use tsl_pipeline::{Context, PlaySetup, SceneRequest, StudentJobs, TaskRun, train_students};

use crate::records::VaeRecord;
use crate::settings::ArmSettings;

/// The stages of an arm task's run, each as its subcommand runs it.
pub trait ArmStages {
    type Settings: ArmSettings;
    /// What `tsl eval` and `tsl run` write into summary.json.
    type Summary: Serialize;
    /// The configs' `task` value.
    const TASK: &'static str;

    fn ctx(&self) -> &Context<Self::Settings>;
    /// The students' names, in the config's order.
    fn students(&self) -> Vec<String>;
    /// `tsl gen-expert`: the teacher's expert dataset; a line saying what was written.
    fn gen_expert(&self) -> Result<String>;
    /// `tsl train-teacher`.
    fn train_teacher(&self) -> Result<VaeRecord>;
    /// `tsl transfer --student NAME`; a line saying how it ended.
    fn transfer(&self, student: &str) -> Result<String>;
    /// The "no transfer" route: the student's own expert data and VAE.
    fn direct_vae(&self, student: &str) -> Result<VaeRecord>;
    /// `tsl eval` of `students`: summary.json, the figures and report.html.
    fn eval(&self, students: &[String]) -> Result<Self::Summary>;
    /// `tsl play`'s scene.
    fn live_scene(&self, request: SceneRequest) -> Result<PlaySetup>;
}

/// Every stage in order: expert, teacher, each student's transfer (and its direct VAE when
/// `[direct]` enables it), then the evaluation, which writes summary.json, the figures and
/// report.html.
///
/// With [`StudentJobs::Processes`] the students train side by side in child processes while
/// this one trains the direct VAEs: one transfer's small steps keep about one core busy. Each
/// child's weights are those of `tsl transfer` alone (see `tsl_pipeline::student_jobs`).
pub fn run_stages<S: ArmStages>(stages: &S, jobs: &StudentJobs) -> Result<S::Summary> {
    stages.gen_expert()?;
    stages.train_teacher()?;
    let students = stages.students();
    let direct = |name: &str| stages.direct_vae(name).map(|_| ());
    let side: Option<&dyn Fn(&str) -> Result<()>> =
        if stages.ctx().settings().direct().enabled { Some(&direct) } else { None };
    train_students(stages.ctx(), jobs, &students, |name| stages.transfer(name).map(|_| ()), side)?;
    stages.eval(&students)
}

/// An arm task's run as the CLI sees it.
pub struct ArmTaskRun<S>(pub S);

impl<S: ArmStages> TaskRun for ArmTaskRun<S> {
    fn task(&self) -> &'static str {
        S::TASK
    }

    fn config_path(&self) -> &Path {
        &self.0.ctx().config.path
    }

    fn root(&self) -> &Path {
        self.0.ctx().dir.root()
    }

    fn gen_expert(&self) -> Result<String> {
        self.0.gen_expert()
    }

    fn train_teacher(&self) -> Result<String> {
        Ok(self.0.train_teacher()?.line())
    }

    fn transfer(&self, student: &str) -> Result<String> {
        self.0.transfer(student)
    }

    fn eval(&self, student: Option<&str>) -> Result<Value> {
        let students = match student {
            Some(s) => vec![s.to_string()],
            None => self.0.students(),
        };
        Ok(serde_json::to_value(self.0.eval(&students)?)?)
    }

    fn run(&self, students: &StudentJobs) -> Result<Value> {
        Ok(serde_json::to_value(run_stages(&self.0, students)?)?)
    }

    fn live_scene(&self, request: SceneRequest) -> Result<PlaySetup> {
        self.0.live_scene(request)
    }
}
