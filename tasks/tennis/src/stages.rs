//! The stages of a Tennis run, in order: PPO expert -> its evaluation -> the balanced datasets ->
//! the teacher VAEs -> the students (TSL) -> PPO boosted from the students -> the assistive games
//! with scripted players -> CoachGAN beside the students ([`run`]). Each reads what the stage before it
//! wrote in the run folder and writes its own files and a record of what it measured.

pub mod eval;

pub use crate::agents::{RANDOM_INIT, agent_name, random_student_name, student_name};
pub use crate::boost::boost;
pub use crate::coachgan::stage::NoContacts;
pub use crate::coachgan::stage::{CoachGanStudentRecord, CoachGanTeacherRecord, coachgan};
pub use crate::expert::datasets::{TennisDatasetRecord, TennisDatasetsRecord, gen_tennis_datasets};
pub use crate::expert::evaluation::{DrawnGame, ExpertReport, TargetReport, eval_expert};
pub use crate::expert::training::{ExpertTrainingRecord, load_expert, train_expert};
pub use crate::records::Context;
pub use crate::records::{AgentGames, TennisEvalRecord};
pub use crate::records::{AimScale, TennisTeacherRecord};
pub use crate::records::{BoostRecord, BoostRun, CurvePoint};
pub use crate::teachers::train_tennis_teachers;
pub use crate::transfer::stage::{TennisTransferRecord, transfer_tennis};
pub use eval::eval_tennis;

use anyhow::Result;
pub(crate) use tsl_pipeline::seconds;

use crate::report::summary::TennisSummary;

/// `tsl run` for Tennis: train (or resume) the expert, evaluate it, make its datasets, train the
/// teachers, transfer the students, boost them if `[boost]` is enabled, play the assistive games,
/// run CoachGAN beside each student if `[coachgan]` is set (its comparison with the TSL students
/// reads the games), then write the summary, figures and report of them all.
pub fn run(ctx: &Context) -> Result<TennisSummary> {
    let cfg = ctx.settings();
    train_expert(ctx, false)?;
    eval_expert(ctx)?;
    gen_tennis_datasets(ctx)?;
    train_tennis_teachers(ctx)?;
    for name in cfg.students.keys() {
        transfer_tennis(ctx, name)?;
    }
    if let Some(b) = cfg.boost.as_ref().filter(|b| b.enabled) {
        for name in &b.students {
            boost(ctx, name)?;
        }
    }
    let played = eval::play_all(ctx)?;
    if cfg.coachgan.is_some() {
        for name in cfg.students.keys() {
            match coachgan(ctx, name) {
                Ok(_) => {}
                // An expert that never meets the ball beyond the line leaves CoachGAN nothing to
                // learn from: the run goes on, and its summary has no CoachGAN row.
                Err(e) if e.is::<NoContacts>() => ctx.bars.note(&format!("warning: coachgan {name}: {e}")),
                Err(e) => return Err(e),
            }
        }
    }
    eval::write_summary(ctx, &played)
}
