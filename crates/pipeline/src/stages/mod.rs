//! The stages of a run, in the paper's order: expert -> teacher -> transfer -> evaluation (Tennis:
//! PPO expert -> its evaluation -> datasets -> teachers -> assistive games).
//! Each reads what the stage before it wrote in the run folder and writes its own files and a
//! record of what it measured.

mod boost;
mod coachgan;
mod eval;
mod expert_eval;
mod expert_training;
mod student_jobs;
mod teacher;
mod tennis_dataset;
pub(crate) mod tennis_eval;
mod tennis_teacher;
pub(crate) mod tennis_transfer;
pub(crate) mod transfer;

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::tensor::Device;
use serde::{Serialize, de::DeserializeOwned};

pub use boost::{BoostRecord, BoostRun, CurvePoint, boost};
pub use coachgan::{CoachGanStudentRecord, CoachGanTeacherRecord, coachgan};
pub use eval::{StudentEval, eval};
pub use expert_eval::{DrawnGame, ExpertReport, TargetReport, eval_expert};
pub use expert_training::{ExpertTrainingRecord, load_expert, train_expert};
pub use student_jobs::{StudentJobs, exit_with_parent};
pub use teacher::{ExpertRecord, VaeRecord, direct_vae, gen_expert, train_teacher};
pub use tennis_dataset::{TennisDatasetRecord, TennisDatasetsRecord, gen_tennis_datasets};
pub use tennis_eval::{
    AgentGames, RANDOM_INIT, TennisEvalRecord, agent_name, eval_tennis, random_student_name, run_tennis, student_name,
};
pub use tennis_teacher::{AimScale, TennisTeacherRecord, train_tennis_teachers};
pub use tennis_transfer::{TennisTransferRecord, transfer_tennis};
pub use transfer::{TransferRecord, transfer};

use crate::config::Config;
use crate::layout::RunDir;
use crate::progress::Bars;
use crate::settings::{Loaded, RunSettings};
use crate::summary::Summary;
use tsl_models::DeviceKind;

/// Everything a stage needs: the config (of a Circle run unless said), the run folder, the
/// device and the seed.
pub struct Context<C = Config> {
    pub config: Loaded<C>,
    pub dir: RunDir,
    pub device_kind: DeviceKind,
    pub seed: u64,
    pub bars: Bars,
}

impl<C: RunSettings> Context<C> {
    /// `out`, `seed` and `device` override the config's when given.
    pub fn new(config: Loaded<C>, out: Option<&Path>, seed: Option<u64>, device: Option<DeviceKind>) -> Self {
        let header = config.config.header();
        let dir = RunDir::new(out.unwrap_or(header.out));
        let seed = seed.unwrap_or(header.seed);
        let device_kind = device.unwrap_or(header.device);
        Self { config, dir, device_kind, seed, bars: Bars::new() }
    }

    pub fn device(&self) -> Result<Device> {
        Ok(self.device_kind.device()?)
    }

    /// An independent seed per stage and robot, fixed by the run's seed.
    pub fn seed_for(&self, what: &str) -> u64 {
        tsl_rng::Rng::seed_from(self.seed ^ tsl_artifacts::fnv1a(what.as_bytes())).next_u64()
    }

    pub(crate) fn save_record<T: Serialize>(&self, stage: &str, record: &T) -> Result<()> {
        Ok(tsl_artifacts::write_json_atomic(&self.dir.record(stage), record)?)
    }

    pub(crate) fn load_record<T: DeserializeOwned>(&self, stage: &str, hint: &str) -> Result<T> {
        let path = self.dir.record(stage);
        tsl_artifacts::read_json(&path).with_context(|| format!("run `tsl {hint}` first"))
    }
}

/// Seconds since `start`.
pub(crate) fn seconds(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

/// Every stage in order: expert, teacher, each student's transfer (and its direct VAE when
/// enabled), then the evaluation, which writes summary.json, the figures and report.html.
///
/// With [`StudentJobs::Processes`] the students train side by side in child processes while
/// this one trains the direct VAEs: one transfer's small steps keep about one core busy. Each
/// child's weights are those of `tsl transfer` alone (see `student_jobs`).
pub fn run(ctx: &Context, jobs: &StudentJobs) -> Result<Summary> {
    gen_expert(ctx)?;
    train_teacher(ctx)?;
    let students: Vec<String> = ctx.config.config.students.keys().cloned().collect();
    let direct = ctx.config.config.direct.enabled;
    match jobs {
        StudentJobs::InTurn => {
            for name in &students {
                transfer(ctx, name)?;
                if direct {
                    direct_vae(ctx, name)?;
                }
            }
        }
        StudentJobs::Processes { exe, env, at_once } => {
            for (i, group) in students.chunks((*at_once).max(1)).enumerate() {
                let children = group
                    .iter()
                    .map(|name| student_jobs::StudentProcess::spawn(ctx, exe, env, name))
                    .collect::<Result<Vec<_>>>()?;
                // The parent trains the direct VAEs while the first students train. An error
                // drops (kills) the children: their files are written whole or not at all.
                if i == 0 && direct {
                    for name in &students {
                        direct_vae(ctx, name)?;
                    }
                }
                for child in children {
                    child.wait()?;
                }
            }
        }
    }
    eval(ctx, &students)
}
