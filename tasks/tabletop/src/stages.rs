//! The stages of a tabletop run: IK expert -> teacher VAE -> each student's transfer (and its
//! direct VAE, for the comparison) -> evaluation. Each reads what the stage before it wrote in
//! the run folder and writes its own files and a record of what it measured.

mod eval;
mod teacher;
mod transfer;

use anyhow::Result;
use tsl_pipeline::{StudentJobs, train_students};

pub use eval::eval;
pub use teacher::{direct_vae, gen_expert, train_teacher};
pub use transfer::{load_teacher, tabletop_transfer, transfer};

pub use crate::records::{Context, DecoderEval, ExpertRecord, Run, StudentEval, TransferRecord, VaeRecord};

use crate::summary::Summary;

pub(crate) use tsl_pipeline::seconds;

/// Every stage in order: expert, teacher, each student's transfer (and its direct VAE when
/// enabled), then the evaluation, which writes summary.json, the figures and report.html.
pub fn run(run: &Run, jobs: &StudentJobs) -> Result<Summary> {
    gen_expert(run)?;
    train_teacher(run)?;
    let students: Vec<String> = run.arms.students.keys().cloned().collect();
    let direct = |name: &str| direct_vae(run, name).map(|_| ());
    let side: Option<&dyn Fn(&str) -> Result<()>> =
        if run.ctx.settings().direct.enabled { Some(&direct) } else { None };
    train_students(&run.ctx, jobs, &students, |name| transfer(run, name).map(|_| ()), side)?;
    eval(run, &students)
}
