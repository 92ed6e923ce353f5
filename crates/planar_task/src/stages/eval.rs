//! `tsl eval`: the Fig. 10 measurement for every student, its baselines, and the run's summary,
//! figures and report.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::{Context as _, Result};
use tsl_arm_task::Measures;
use tsl_arm_task::evaluation::evaluate_students;
use tsl_models::DenseMlp;
use tsl_report::percentiles;

use super::seconds;
use super::transfer::{load_teacher, planar_transfer};
use crate::drift::{DriftReport, evaluate_drift};
use crate::records::{Context, ExpertRecord, TransferRecord, VaeRecord};
use crate::settings::PlanarSettings;
use crate::steering::{SteeringReport, evaluate_steering};
use crate::steering_summary::{SteeringEvals, SteeringSummary};
use crate::summary::{StudentSummary, Summary, TeacherSummary, Timings};

/// Evaluates `students`, then writes summary.json, the figures and report.html from the
/// records of the earlier stages.
pub fn eval<C: PlanarSettings>(ctx: &Context<C>, students: &[String]) -> Result<Summary> {
    let start = Instant::now();
    let teacher = DenseMlp::from_mlp(load_teacher(ctx, &ctx.device()?)?.mlp());
    // The planar tasks' two measurements: Fig. 10's drift and steering for seconds.
    let measures: Measures<_, DriftReport, SteeringReport> =
        Measures { drift: evaluate_drift::<C::Region>, steering: evaluate_steering::<C::Region> };
    let evals = evaluate_students(ctx, (&teacher, students), |name| planar_transfer(ctx.settings(), name), measures)?;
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
                distance_ratio: stats(&e.tsl.drift)?,
                random_init_distance_ratio: stats(&e.random_init.drift)?,
                direct_vae_distance_ratio: e.direct.as_ref().map(|d| stats(&d.drift)).transpose()?,
                direct_vae_train_s: direct.as_ref().filter(|_| e.direct.is_some()).map(|d| d.seconds),
                mean_travel_ratio: tsl_report::mean(&e.tsl.drift.travel_ratio),
                samples: e.tsl.drift.distance_ratio.len(),
                steps: ctx.settings().eval().steps,
                horizon: record.horizon,
                steering: SteeringEvals::of(e).map(SteeringSummary::new).transpose()?,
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
