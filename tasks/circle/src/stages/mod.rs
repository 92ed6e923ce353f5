//! The stages of a Circle run, in the paper's order: IK expert -> teacher VAE -> each student's
//! transfer (and, for Sect. 6.3's comparison, its direct VAE) -> evaluation. Each reads what the
//! stage before it wrote in the run folder and writes its own files and a record of what it
//! measured.

mod eval;
mod teacher;
pub(crate) mod transfer;

use anyhow::Result;
use tsl_pipeline::{StudentJobs, train_students};

pub use eval::eval;
pub use teacher::{direct_vae, gen_expert, train_teacher};
pub use transfer::transfer;

pub use crate::records::{Context, ExpertRecord, StudentEval, TransferRecord, VaeRecord};

use crate::summary::Summary;

pub(crate) use tsl_pipeline::seconds;

/// Every stage in order: expert, teacher, each student's transfer (and its direct VAE when
/// enabled), then the evaluation, which writes summary.json, the figures and report.html.
///
/// With [`StudentJobs::Processes`] the students train side by side in child processes while
/// this one trains the direct VAEs: one transfer's small steps keep about one core busy. Each
/// child's weights are those of `tsl transfer` alone (see `tsl_pipeline::student_jobs`).
pub fn run(ctx: &Context, jobs: &StudentJobs) -> Result<Summary> {
    gen_expert(ctx)?;
    train_teacher(ctx)?;
    let students: Vec<String> = ctx.settings().students.keys().cloned().collect();
    let direct = |name: &str| direct_vae(ctx, name).map(|_| ());
    let side: Option<&dyn Fn(&str) -> Result<()>> = if ctx.settings().direct.enabled { Some(&direct) } else { None };
    train_students(ctx, jobs, &students, |name| transfer(ctx, name).map(|_| ()), side)?;
    eval(ctx, &students)
}
