//! `tsl eval`: the fixed-z and steering measurements of every student and its baselines, and
//! the run's summary, figures and report.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::Result;
use tsl_arm_task::Measures;
use tsl_arm_task::evaluation::evaluate_students;
use tsl_models::DenseMlp;

use super::seconds;
use super::transfer::{load_teacher, tabletop_transfer};
use crate::drift::{DriftReport, evaluate_drift};
use crate::records::{ExpertRecord, Run, StudentEval, TransferRecord, VaeRecord};
use crate::steering::{SteeringReport, evaluate_steering};
use crate::summary::{PoseErrors, PoseStats, SteeringSummary, StudentSummary, Summary, TeacherSummary, Timings};
use crate::transfer::TabletopTransfer;

/// The tabletop's two measurements: the fixed-z pose errors and the steered ones.
const MEASURES: Measures<TabletopTransfer, DriftReport, SteeringReport> =
    Measures { drift: evaluate_drift, steering: evaluate_steering };

fn student_summary(run: &Run, e: &StudentEval, record: &TransferRecord, reach: f64) -> Result<StudentSummary> {
    let cfg = run.ctx.settings();
    let steering = match (e.steering(), &cfg.steering) {
        (Some((tsl, random, direct)), Some(s)) => Some(SteeringSummary::new(tsl, random, direct, s.steps, reach)?),
        _ => None,
    };
    Ok(StudentSummary {
        tsl: PoseStats::new(&e.tsl.drift, reach)?,
        random_init: PoseStats::new(&e.random_init.drift, reach)?,
        never_moving: PoseErrors::never_moving(&e.tsl.drift, reach)?,
        direct_vae: e.direct.as_ref().map(|d| PoseStats::new(&d.drift, reach)).transpose()?,
        steering,
        samples: cfg.eval.samples,
        steps: cfg.eval.steps,
        unreachable_pairs: record.task.unreachable_pairs,
    })
}

/// Evaluates `students`, then writes summary.json, the figures and report.html from the records
/// of the earlier stages.
pub fn eval(run: &Run, students: &[String]) -> Result<Summary> {
    let ctx = &run.ctx;
    let start = Instant::now();
    let teacher = DenseMlp::from_mlp(load_teacher(run, &ctx.device()?)?.mlp());
    let evals = evaluate_students(ctx, (&teacher, students), |name| tabletop_transfer(run, name), MEASURES)?;
    let eval_seconds = seconds(start);
    let expert: ExpertRecord = ctx.load_record("expert", "gen-expert")?;
    let teacher_record: VaeRecord = ctx.load_record("teacher", "train-teacher")?;
    let reach = run.arms.teacher.reach();
    let (mut transfers, mut summaries, mut times) = (BTreeMap::new(), BTreeMap::new(), BTreeMap::new());
    for e in &evals {
        let record: TransferRecord =
            ctx.load_record(&format!("transfer_{}", e.name), &format!("transfer --student {}", e.name))?;
        times.insert(e.name.clone(), record.seconds);
        summaries.insert(e.name.clone(), student_summary(run, e, &record, reach)?);
        transfers.insert(e.name.clone(), record);
    }
    let timings =
        Timings { expert: expert.seconds, teacher: teacher_record.seconds, transfer: times, eval: eval_seconds };
    let teacher = TeacherSummary {
        robot: run.arms.teacher.name.clone(),
        reach_m: reach,
        final_reconstruction_loss: teacher_record.final_reconstruction_loss,
        final_kl: teacher_record.final_kl,
        expert_limit_events: expert.limit_events,
    };
    let summary = Summary::write(ctx, timings, teacher, summaries)?;
    let written = crate::figures::write_all(run, &teacher_record, &transfers, &evals)?;
    crate::report::write(run, &summary, &written)?;
    Ok(summary)
}
