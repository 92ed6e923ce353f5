//! Steering for seconds on real arms: the teacher and the student start on the same gripper
//! pose and decode the same code sequence from a [`HandConfig`], a z that changes every step;
//! the position and orientation errors are measured after the last action.
//!
//! A path counts as *in the region* when the teacher's gripper stays over the region for the
//! whole sequence: outside it the teacher's own behaviour is extrapolation.

use tsl_models::DenseMlp;
use tsl_transfer::{HandConfig, TransferError, parallel_steered};

use crate::drift::coinciding_starts;
use crate::limits::{CountedMotion, LimitCounter};
use crate::pose_loss::geodesic_angle;
use crate::transfer::TabletopTransfer;

/// What [`evaluate_steering`] measured, one value per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SteeringReport {
    pub position_m: Vec<f64>,
    pub orientation_rad: Vec<f64>,
    pub in_region: Vec<bool>,
    pub velocity_events: usize,
    pub position_events: usize,
    /// The student's joint steps: samples x steps x its dof (where the events are counted).
    pub joint_steps: usize,
}

impl SteeringReport {
    /// `values` of the in-region paths.
    pub fn in_region_only(&self, values: &[f64]) -> Vec<f64> {
        values.iter().zip(&self.in_region).filter(|(_, inside)| **inside).map(|(v, _)| *v).collect()
    }

    pub fn in_region_share(&self) -> f64 {
        self.in_region.iter().filter(|x| **x).count() as f64 / self.in_region.len().max(1) as f64
    }
}

/// Steers `student` and `teacher` with the same `samples` code sequences of `steps` steps from
/// `hand`, from coinciding starts drawn in the region; the same `seed` gives the same starts and
/// codes for every student.
pub fn evaluate_steering(
    task: &TabletopTransfer,
    teacher: &DenseMlp,
    student: &DenseMlp,
    hand: &HandConfig,
    samples: usize,
    steps: usize,
    seed: u64,
) -> Result<SteeringReport, TransferError> {
    let (teacher_starts, student_starts, _, mut rng) = coinciding_starts(task, teacher, student, samples, seed)?;
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    let latent = teacher.input_dim() - nt;
    let codes = hand.codes(samples, steps, latent, task.region.dt, &mut rng);
    let counter = LimitCounter::default();
    let counted = CountedMotion { motion: &task.student.motion, counter: &counter };
    let tp = parallel_steered(teacher, &teacher_starts, &codes, nt, latent, &task.teacher.motion);
    let sp = parallel_steered(student, &student_starts, &codes, ns, latent, counted);
    let (velocity_events, position_events) = counter.counts();
    let mut report = SteeringReport {
        position_m: vec![],
        orientation_rad: vec![],
        in_region: vec![],
        velocity_events,
        position_events,
        joint_steps: samples * steps * ns,
    };
    for b in 0..samples {
        let et = task.teacher.pose(&tp[steps][b * nt..(b + 1) * nt]);
        let es = task.student.pose(&sp[steps][b * ns..(b + 1) * ns]);
        report.position_m.push((0..3).map(|i| (et.position[i] - es.position[i]).powi(2)).sum::<f64>().sqrt());
        report.orientation_rad.push(geodesic_angle(&et.rotation, &es.rotation));
        let inside =
            tp.iter().all(|block| task.region.contains(task.teacher.pose(&block[b * nt..(b + 1) * nt]).position));
        report.in_region.push(inside);
    }
    Ok(report)
}
