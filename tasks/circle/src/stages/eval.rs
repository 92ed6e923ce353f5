//! `tsl eval`: the Fig. 10 measurement for every student, its baselines, and the run's summary,
//! figures and report.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::{Context as _, Result};
use tsl_arm_task::Trial;
use tsl_arm_task::vae::load_student_decoders;
use tsl_models::DenseMlp;
use tsl_report::percentiles;

use super::seconds;
use super::transfer::{circle_transfer, load_teacher};
use crate::drift::{DriftReport, evaluate_drift};
use crate::records::{Context, ExpertRecord, StudentEval, TransferRecord, VaeRecord};
use crate::steering::evaluate_steering;
use crate::steering_summary::{SteeringEvals, SteeringSummary};
use crate::summary::{StudentSummary, Summary, TeacherSummary, Timings};

fn evaluate_students(ctx: &Context, students: &[String]) -> Result<Vec<StudentEval>> {
    let cfg = ctx.settings();
    let device = ctx.device()?;
    let teacher = DenseMlp::from_mlp(load_teacher(ctx, &device)?.mlp());
    let eval_seed = ctx.seed_for("eval");
    let bar = ctx.bars.task("eval", students.len() as u64);
    let mut out = Vec::new();
    for name in students {
        let task = circle_transfer(cfg, name)?;
        let drift = |student: &DenseMlp, keep: usize| {
            let trial = Trial { pair: &task, teacher: &teacher, student, seed: eval_seed };
            evaluate_drift(&trial, (cfg.eval.samples, cfg.eval.steps), keep)
        };
        let steer = |student: &DenseMlp| {
            cfg.steering
                .as_ref()
                .map(|st| {
                    let trial = Trial { pair: &task, teacher: &teacher, student, seed: ctx.seed_for("steering") };
                    evaluate_steering(&trial, &st.hand, (st.samples, st.steps))
                })
                .transpose()
        };
        let decoders = load_student_decoders(ctx, &task.student, &device)?;
        let tsl = drift(&decoders.tsl, cfg.eval.examples)?;
        let steered = steer(&decoders.tsl)?;
        let random_init = drift(&decoders.random_init, cfg.eval.examples)?;
        let random_steered = steer(&decoders.random_init)?;
        let (direct, direct_steered) = match &decoders.direct {
            Some(direct) => (Some(drift(direct, 0)?), steer(direct)?),
            None => (None, None),
        };
        let steering = match (steered, random_steered) {
            (Some(tsl), Some(random_init)) => Some(SteeringEvals { tsl, random_init, direct: direct_steered }),
            _ => None,
        };
        out.push(StudentEval { name: name.clone(), tsl, random_init, direct, steering });
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(out)
}

/// Evaluates `students`, then writes summary.json, the figures and report.html from the
/// records of the earlier stages.
pub fn eval(ctx: &Context, students: &[String]) -> Result<Summary> {
    let start = Instant::now();
    let evals = evaluate_students(ctx, students)?;
    let eval_seconds = seconds(start);
    let expert: ExpertRecord = ctx.load_record("expert", "gen-expert")?;
    let teacher: VaeRecord = ctx.load_record("teacher", "train-teacher")?;
    let mut transfer_times = BTreeMap::new();
    let mut summaries = BTreeMap::new();
    let mut transfers = BTreeMap::new();
    let mut directs = BTreeMap::new();
    for e in &evals {
        let record: TransferRecord =
            ctx.load_record(&format!("transfer_{}", e.name), &format!("transfer --student {}", e.name))?;
        let direct: Option<VaeRecord> = ctx.load_record(&format!("direct_{}", e.name), "run").ok();
        transfer_times.insert(e.name.clone(), record.seconds);
        let stats =
            |r: &DriftReport| percentiles(&r.distance_ratio).with_context(|| format!("evaluating student {}", e.name));
        summaries.insert(
            e.name.clone(),
            StudentSummary {
                distance_ratio: stats(&e.tsl)?,
                random_init_distance_ratio: stats(&e.random_init)?,
                direct_vae_distance_ratio: e.direct.as_ref().map(stats).transpose()?,
                direct_vae_train_s: direct.as_ref().filter(|_| e.direct.is_some()).map(|d| d.seconds),
                mean_travel_ratio: tsl_report::mean(&e.tsl.travel_ratio),
                samples: e.tsl.distance_ratio.len(),
                steps: ctx.settings().eval.steps,
                horizon: record.horizon,
                steering: e.steering.as_ref().map(SteeringSummary::new).transpose()?,
            },
        );
        transfers.insert(e.name.clone(), record);
        if let Some(d) = direct {
            directs.insert(e.name.clone(), d);
        }
    }
    let timings =
        Timings { expert: expert.seconds, teacher: teacher.seconds, transfer: transfer_times, eval: eval_seconds };
    let losses =
        TeacherSummary { final_reconstruction_loss: teacher.final_reconstruction_loss, final_kl: teacher.final_kl };
    let summary = Summary::write(ctx, timings, losses, summaries)?;
    let written = crate::figures::write_all(ctx, &teacher, &transfers, &directs, &evals)?;
    crate::report::write(ctx, &summary, &written)?;
    Ok(summary)
}
