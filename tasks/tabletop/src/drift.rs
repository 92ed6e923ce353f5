//! The Fig. 10 measurement on real arms: the teacher's and the student's grippers start on the
//! same pose, both decode the same z for `steps` actions with no correction, and the position
//! distance (m, and / the teacher's reach) and the orientation error (the geodesic angle) between
//! them are measured at the end. The student's limit events are counted over every step.

use tsl_arm_task::cases::{CaseExample, Trial};
use tsl_transfer::{TransferError, parallel_rollout};

use crate::limits::{CountedMotion, LimitCounter};
use crate::pose_loss::geodesic_angle;
use crate::transfer::TabletopTransfer;

/// What [`evaluate_drift`] measured, one value per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct DriftReport {
    pub position_m: Vec<f64>,
    pub orientation_rad: Vec<f64>,
    /// The student's commands beyond its velocity limits, and its steps stopped by a position limit.
    pub velocity_events: usize,
    pub position_events: usize,
    /// Starts whose student IK missed the teacher's pose (they start apart).
    pub unreachable_starts: usize,
    /// The errors of a student that never moves: its start against the teacher's end, per sample.
    pub still_position_m: Vec<f64>,
    pub still_orientation_rad: Vec<f64>,
    /// The first few cases in full (their errors are the first values above).
    pub examples: Vec<CaseExample>,
}

/// Evaluates the trial's student against its teacher on `samples` coinciding starts, `steps`
/// actions each with codes z ~ N(0, I). The same seed gives the same starts and codes for every
/// student.
pub fn evaluate_drift(
    trial: &Trial<'_, TabletopTransfer>,
    (samples, steps): (usize, usize),
    keep_examples: usize,
) -> Result<DriftReport, TransferError> {
    let task = trial.pair;
    let (cases, codes) = trial.fixed_z_cases(samples)?;
    let (teacher_starts, student_starts, unreachable_starts) =
        (cases.teacher_starts, cases.student_starts, cases.unreachable);
    let (nt, ns, latent) = (task.teacher.dof(), task.student.dof(), cases.latent);
    let counter = LimitCounter::default();
    let counted = CountedMotion { motion: &task.student.motion, counter: &counter };
    let tp = parallel_rollout(trial.teacher, &teacher_starts, &codes, nt, latent, steps, &task.teacher.motion);
    let sp = parallel_rollout(trial.student, &student_starts, &codes, ns, latent, steps, counted);
    let (velocity_events, position_events) = counter.counts();
    let mut report = DriftReport {
        position_m: Vec::with_capacity(samples),
        orientation_rad: Vec::with_capacity(samples),
        velocity_events,
        position_events,
        unreachable_starts,
        still_position_m: Vec::with_capacity(samples),
        still_orientation_rad: Vec::with_capacity(samples),
        examples: trial.examples((&tp, &sp), &codes, keep_examples),
    };
    for b in 0..samples {
        let et = task.teacher.pose(&tp[steps][b * nt..(b + 1) * nt]);
        let es = task.student.pose(&sp[steps][b * ns..(b + 1) * ns]);
        let apart = |p: &[f64; 3]| (0..3).map(|i| (et.position[i] - p[i]).powi(2)).sum::<f64>().sqrt();
        report.position_m.push(apart(&es.position));
        report.orientation_rad.push(geodesic_angle(&et.rotation, &es.rotation));
        let still = task.student.pose(&sp[0][b * ns..(b + 1) * ns]);
        report.still_position_m.push(apart(&still.position));
        report.still_orientation_rad.push(geodesic_angle(&et.rotation, &still.rotation));
    }
    Ok(report)
}
