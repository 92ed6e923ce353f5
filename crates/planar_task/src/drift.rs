//! The Fig. 10 measurement: teacher and student effectors start at the same place, both decode
//! the same z for `steps` successive actions with no correction, and the distance between the
//! effectors at the end is reported as a fraction of the body length L.

use tsl_arm_task::cases::{CaseExample, Trial};
use tsl_envs::Arm;
use tsl_transfer::TransferError;
use tsl_transfer::decode_rollout;

use crate::region::PlanarRegion;
use crate::transfer::PlanarTransfer;

#[derive(Debug, Clone, PartialEq)]
pub struct DriftReport {
    /// Effector distance after the last action, / L, one per sample.
    pub distance_ratio: Vec<f64>,
    /// Path length of the teacher's effector over the actions, / L, one per sample.
    pub travel_ratio: Vec<f64>,
    /// The first few samples in full.
    pub examples: Vec<CaseExample>,
}

/// Evaluates the trial's student (a decoder for `task.student`) against its teacher (for
/// `task.teacher`) on `samples` starts in `task.region`, `steps` actions each, codes
/// z ~ N(0, I). The same seed gives the same starts and codes for every student, so students are
/// compared on identical cases.
pub fn evaluate_drift<R: PlanarRegion>(
    trial: &Trial<'_, PlanarTransfer<R>>,
    (samples, steps): (usize, usize),
    keep_examples: usize,
) -> Result<DriftReport, TransferError> {
    let (task, teacher, student) = (trial.pair, trial.teacher, trial.student);
    let (cases, codes) = trial.fixed_z_cases(samples)?;
    let (teacher_arm, student_arm) = (&task.teacher, &task.student);
    let (nt, ns) = (teacher_arm.dof(), student_arm.dof());
    let tp = decode_rollout(teacher, &cases.teacher_starts, &codes, nt, steps, task.motion());
    let sp = decode_rollout(student, &cases.student_starts, &codes, ns, steps, task.motion());
    let length = teacher_arm.total_length();
    let effector = |arm: &Arm, path: &[Vec<f64>], n: usize, step: usize, b: usize| {
        arm.chain.effector(&path[step][b * n..(b + 1) * n])
    };
    let examples = trial.examples((&tp, &sp), &codes, keep_examples);
    let mut report = DriftReport { distance_ratio: Vec::new(), travel_ratio: Vec::new(), examples };
    for b in 0..samples {
        let teacher_path: Vec<[f64; 2]> = (0..=steps).map(|i| effector(teacher_arm, &tp, nt, i, b)).collect();
        let (et, es) = (teacher_path[steps], effector(student_arm, &sp, ns, steps, b));
        let distance = (et[0] - es[0]).hypot(et[1] - es[1]) / length;
        let travel: f64 = teacher_path.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
        report.distance_ratio.push(distance);
        report.travel_ratio.push(travel / length);
    }
    Ok(report)
}
