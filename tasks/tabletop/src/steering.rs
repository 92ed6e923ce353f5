//! Steering for seconds on real arms: the teacher and the student start on the same gripper
//! pose and decode the same code sequence from a [`HandConfig`], a z that changes every step;
//! the position and orientation errors are measured after the last action.
//!
//! A path counts as *in the region* when the teacher's gripper stays over the region for the
//! whole sequence: outside it the teacher's own behaviour is extrapolation.

use tsl_arm_task::cases::Trial;
use tsl_models::DenseMlp;
use tsl_transfer::{HandConfig, TransferError, parallel_steered};

use crate::limits::ArmMotion;
use crate::pose_loss::geodesic_angle;
use crate::transfer::TabletopTransfer;

/// What [`evaluate_steering`] measured, one value per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SteeringReport {
    pub position_m: Vec<f64>,
    pub orientation_rad: Vec<f64>,
    pub in_region: Vec<bool>,
    /// Per path: the student's velocity and position events (see [`crate::limits`]).
    pub velocity_events: Vec<usize>,
    pub position_events: Vec<usize>,
    /// The student's joint steps of one path: steps x its dof.
    pub joint_steps_per_path: usize,
}

impl SteeringReport {
    /// `values` of the in-region paths.
    pub fn in_region_only(&self, values: &[f64]) -> Vec<f64> {
        values.iter().zip(&self.in_region).filter(|(_, inside)| **inside).map(|(v, _)| *v).collect()
    }

    /// The student's limit events (velocity, position) over the paths that `keep` selects, and
    /// their joint steps.
    pub fn events_where(&self, keep: impl Fn(bool) -> bool) -> (usize, usize, usize) {
        let kept: Vec<usize> = (0..self.in_region.len()).filter(|&b| keep(self.in_region[b])).collect();
        let sum = |events: &[usize]| kept.iter().map(|&b| events[b]).sum();
        (sum(&self.velocity_events), sum(&self.position_events), kept.len() * self.joint_steps_per_path)
    }

    pub fn in_region_share(&self) -> f64 {
        self.in_region.iter().filter(|x| **x).count() as f64 / self.in_region.len().max(1) as f64
    }
}

/// Steers the trial's student and teacher with the same `samples` code sequences of `steps`
/// steps from `hand`, from coinciding starts drawn in the region; the same seed gives the same
/// starts and codes for every student.
pub fn evaluate_steering(
    trial: &Trial<'_, TabletopTransfer>,
    hand: &HandConfig,
    (samples, steps): (usize, usize),
) -> Result<SteeringReport, TransferError> {
    let (task, teacher, student) = (trial.pair, trial.teacher, trial.student);
    let (cases, codes) = trial.steered_cases(hand, (samples, steps))?;
    let (nt, ns, latent) = (task.teacher.dof(), task.student.dof(), cases.latent);
    let tp = parallel_steered(teacher, &cases.teacher_starts, &codes, nt, latent, &task.teacher.motion);
    let sp = parallel_steered(student, &cases.student_starts, &codes, ns, latent, &task.student.motion);
    let (velocity_events, position_events) = events_per_path(student, &sp, &codes, &task.student.motion);
    let mut report = SteeringReport {
        position_m: vec![],
        orientation_rad: vec![],
        in_region: vec![],
        velocity_events,
        position_events,
        joint_steps_per_path: steps * ns,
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

/// Each path's velocity and position events along the states `states` (`steps + 1` blocks) that
/// `decoder` reached under `codes`: its actions are decoded again at each state (a row's
/// forward does not depend on the batch, so they are the rollout's actions to the bit).
fn events_per_path(
    decoder: &DenseMlp,
    states: &[Vec<f64>],
    codes: &[Vec<f32>],
    motion: &ArmMotion,
) -> (Vec<usize>, Vec<usize>) {
    let dof = motion.dof();
    let latent = decoder.input_dim() - dof;
    let paths = states[0].len() / dof;
    let (mut velocity, mut position) = (vec![0; paths], vec![0; paths]);
    for (state, code) in states.iter().zip(codes) {
        let input: Vec<f32> = (0..paths)
            .flat_map(|b| {
                let z = code[b * latent..(b + 1) * latent].iter().copied();
                z.chain(state[b * dof..(b + 1) * dof].iter().map(|&q| q as f32))
            })
            .collect();
        let actions = decoder.forward(&input);
        for b in 0..paths {
            let (v, p) = motion.events(&state[b * dof..(b + 1) * dof], &actions[b * dof..(b + 1) * dof]);
            velocity[b] += v;
            position[b] += p;
        }
    }
    (velocity, position)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::{CountedMotion, LimitCounter};
    use tsl_models::{DeviceKind, Mlp, MlpShape};
    use tsl_transfer::decode_steered;

    #[test]
    fn each_paths_events_add_up_to_the_counted_rollouts_and_tell_the_paths_apart() {
        let device = DeviceKind::Ndarray.device().unwrap();
        // A random decoder of 2 codes and 3 joints, whose commands often exceed +-1 and run into
        // the tight position limits.
        let mlp = tsl_models::seeded(&device, 7, |device| Mlp::new(&MlpShape::new(5, &[16], 3), device));
        let decoder = DenseMlp::from_mlp(&mlp);
        let motion = ArmMotion {
            dt: 0.1,
            speed: vec![0.2, 3.0, 1.0],
            lower: vec![-0.05, -1.0, -5.0],
            upper: vec![0.05, 1.0, 5.0],
        };
        let paths = 40;
        let starts: Vec<f64> = (0..paths * 3).map(|i| ((i * 37 % 17) as f64 / 17.0 - 0.5) * 0.08).collect();
        let codes: Vec<Vec<f32>> =
            (0..12).map(|t| (0..paths * 2).map(|i| (((i + 3 * t) * 13 % 11) as f32 - 5.0) * 0.8).collect()).collect();
        let counter = LimitCounter::default();
        let states = decode_steered(&decoder, &starts, &codes, 3, CountedMotion { motion: &motion, counter: &counter });
        let (velocity, position) = events_per_path(&decoder, &states, &codes, &motion);
        let (v, p) = counter.counts();
        assert!(v > 0 && p > 0, "the fixture meets both limits: {v} velocity, {p} position events");
        assert_eq!((velocity.iter().sum::<usize>(), position.iter().sum::<usize>()), (v, p));
        let per_path: Vec<usize> = velocity.iter().zip(&position).map(|(a, b)| a + b).collect();
        assert!(per_path.iter().min() < per_path.iter().max(), "paths differ: {per_path:?}");
    }
}
