//! `tsl eval`: the fixed-z and steering measurements of every student and its baselines, and
//! the run's summary, figures and report.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::Result;
use tsl_arm_task::Trial;
use tsl_arm_task::vae::load_student_decoders;
use tsl_models::DenseMlp;

use super::seconds;
use super::transfer::{load_teacher, tabletop_transfer};
use crate::drift::evaluate_drift;
use crate::records::{DecoderEval, ExpertRecord, Run, StudentEval, TransferRecord, VaeRecord};
use crate::steering::evaluate_steering;
use crate::summary::{PoseErrors, PoseStats, SteeringSummary, StudentSummary, Summary, TeacherSummary, Timings};
use crate::transfer::TabletopTransfer;

fn evaluate(
    run: &Run,
    task: &TabletopTransfer,
    teacher: &DenseMlp,
    student: &DenseMlp,
    keep: usize,
) -> Result<DecoderEval> {
    let (ctx, cfg) = (&run.ctx, run.ctx.settings());
    let trial = |seed| Trial { pair: task, teacher, student, seed };
    let drift = evaluate_drift(&trial(ctx.seed_for("eval")), (cfg.eval.samples, cfg.eval.steps), keep)?;
    let steering = cfg
        .steering
        .as_ref()
        .map(|s| evaluate_steering(&trial(ctx.seed_for("steering")), &s.hand, (s.samples, s.steps)))
        .transpose()?;
    Ok(DecoderEval { drift, steering })
}

fn evaluate_student(run: &Run, teacher: &DenseMlp, name: &str) -> Result<StudentEval> {
    let ctx = &run.ctx;
    let task = tabletop_transfer(run, name)?;
    let decoders = load_student_decoders(ctx, &task.student, &ctx.device()?)?;
    let examples = ctx.settings().eval.examples;
    let tsl = evaluate(run, &task, teacher, &decoders.tsl, examples)?;
    let random_init = evaluate(run, &task, teacher, &decoders.random_init, examples)?;
    let direct = decoders.direct.map(|direct| evaluate(run, &task, teacher, &direct, 0)).transpose()?;
    Ok(StudentEval { name: name.to_string(), tsl, random_init, direct })
}

fn student_summary(run: &Run, e: &StudentEval, record: &TransferRecord, reach: f64) -> Result<StudentSummary> {
    let cfg = run.ctx.settings();
    let steering = match (&e.tsl.steering, &e.random_init.steering, &cfg.steering) {
        (Some(tsl), Some(random), Some(s)) => {
            let direct = e.direct.as_ref().and_then(|d| d.steering.as_ref());
            Some(SteeringSummary::new(tsl, random, direct, s.steps, reach)?)
        }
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
    let bar = ctx.bars.task("eval", students.len() as u64);
    let mut evals = Vec::new();
    for name in students {
        evals.push(evaluate_student(run, &teacher, name)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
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
