//! Steering for seconds (beyond the paper's Fig. 10, which holds z still for 10 actions): the
//! teacher and the student start on the same effector point and decode the same code sequence
//! from a [`HandConfig`], a z that changes every step, for many actions; the effector distance is
//! recorded at every step.
//!
//! A path counts as *in the region* when the teacher's effector stays in the task region for the
//! whole sequence: outside it the teacher's own behaviour is extrapolation, and a student that
//! differs there is not wrong in any sense the task defines.
//!
//! The *null-space share* of an arm is the part of its squared joint speed that moves no
//! effector: for each step's executed joint speed a, the range part J⁺J a (J the effector
//! Jacobian) and the rest a - J⁺J a are orthogonal, and the share is sum |a - J⁺J a|² / sum |a|²
//! over all steps and paths. A redundant student that spends its speed there drifts in posture
//! while its effector follows.

use tsl_arm_task::cases::Trial;
use tsl_kinematics::PlanarChain;
use tsl_transfer::HandConfig;
use tsl_transfer::JointMotion;
use tsl_transfer::TransferError;
use tsl_transfer::parallel_steered;

use crate::region::PlanarRegion;
use crate::transfer::PlanarTransfer;

/// What [`evaluate_steering`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct SteeringReport {
    /// Effector distance / L after each action: `[step - 1][sample]`, steps 1..=steps.
    pub distance_ratio: Vec<Vec<f64>>,
    /// Per sample: whether the teacher's effector stayed in the task region throughout.
    pub in_region: Vec<bool>,
    pub null_space_share_teacher: f64,
    pub null_space_share_student: f64,
}

impl SteeringReport {
    /// The distances after the last action, of the in-region paths only when `in_region`.
    pub fn final_distances(&self, in_region: bool) -> Vec<f64> {
        let last = self.distance_ratio.last().map(Vec::as_slice).unwrap_or_default();
        last.iter().zip(&self.in_region).filter(|(_, inside)| !in_region || **inside).map(|(d, _)| *d).collect()
    }

    /// The distances after action `step` (1-based) of the in-region paths.
    pub fn in_region_at(&self, step: usize) -> Vec<f64> {
        self.distance_ratio[step - 1]
            .iter()
            .zip(&self.in_region)
            .filter(|(_, inside)| **inside)
            .map(|(d, _)| *d)
            .collect()
    }

    pub fn in_region_share(&self) -> f64 {
        self.in_region.iter().filter(|x| **x).count() as f64 / self.in_region.len().max(1) as f64
    }
}

/// Steers the trial's student (for `task.student`) and teacher (for `task.teacher`) with the same
/// `samples` code sequences of `steps` steps from `hand`, from coinciding effector starts drawn
/// in the task region. The same seed gives the same starts and codes for every student.
pub fn evaluate_steering<R: PlanarRegion>(
    trial: &Trial<'_, PlanarTransfer<R>>,
    hand: &HandConfig,
    (samples, steps): (usize, usize),
) -> Result<SteeringReport, TransferError> {
    let (task, teacher, student) = (trial.pair, trial.teacher, trial.student);
    let (cases, codes) = trial.steered_cases(hand, (samples, steps))?;
    let (teacher_arm, student_arm) = (&task.teacher, &task.student);
    let (nt, ns, latent) = (teacher_arm.dof(), student_arm.dof(), cases.latent);
    let motion = task.motion();
    let tp = parallel_steered(teacher, &cases.teacher_starts, &codes, nt, latent, motion);
    let sp = parallel_steered(student, &cases.student_starts, &codes, ns, latent, motion);
    let length = teacher_arm.total_length();
    let effector = |chain: &PlanarChain, block: &[f64], n: usize, b: usize| chain.effector(&block[b * n..(b + 1) * n]);
    let distance_ratio = (1..=steps)
        .map(|t| {
            (0..samples)
                .map(|b| {
                    let (et, es) =
                        (effector(&teacher_arm.chain, &tp[t], nt, b), effector(&student_arm.chain, &sp[t], ns, b));
                    (et[0] - es[0]).hypot(et[1] - es[1]) / length
                })
                .collect()
        })
        .collect();
    let in_region = (0..samples)
        .map(|b| tp.iter().all(|block| task.region.contains(effector(&teacher_arm.chain, block, nt, b), length)))
        .collect();
    Ok(SteeringReport {
        distance_ratio,
        in_region,
        null_space_share_teacher: null_space_share(&teacher_arm.chain, &tp, motion),
        null_space_share_student: null_space_share(&student_arm.chain, &sp, motion),
    })
}

/// The share of the squared joint speed along `path` (`[steps + 1]` blocks of `[batch, dof]`)
/// that moves no effector (see the module doc).
pub fn null_space_share(chain: &PlanarChain, path: &[Vec<f64>], motion: JointMotion) -> f64 {
    let n = chain.dof();
    let (mut null, mut all) = (0.0, 0.0);
    for w in path.windows(2) {
        for (q, next) in w[0].chunks_exact(n).zip(w[1].chunks_exact(n)) {
            let a = motion.executed_action(q, next);
            let range = range_part(&chain.jacobian(q), &a);
            null += a.iter().zip(&range).map(|(a, r)| (a - r).powi(2)).sum::<f64>();
            all += a.iter().map(|a| a * a).sum::<f64>();
        }
    }
    if all > 0.0 { null / all } else { 0.0 }
}

/// J⁺J a = Jᵀ (J Jᵀ)⁻¹ J a for the 2 x n Jacobian `j` (given as columns); a singular J (a
/// stretched arm) gets a tiny damping so the inverse exists.
fn range_part(j: &[[f64; 2]], a: &[f64]) -> Vec<f64> {
    let ja = j.iter().zip(a).fold([0.0; 2], |s, (c, a)| [s[0] + c[0] * a, s[1] + c[1] * a]);
    let (mut m00, mut m01, mut m11) = (0.0, 0.0, 0.0);
    for c in j {
        m00 += c[0] * c[0];
        m01 += c[0] * c[1];
        m11 += c[1] * c[1];
    }
    let damping = 1e-12 * (m00 + m11).max(1e-300);
    let (m00, m11) = (m00 + damping, m11 + damping);
    let det = m00 * m11 - m01 * m01;
    let y = [(m11 * ja[0] - m01 * ja[1]) / det, (m00 * ja[1] - m01 * ja[0]) / det];
    j.iter().map(|c| c[0] * y[0] + c[1] * y[1]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_part_moves_the_effector_as_the_whole_speed_and_the_rest_moves_nothing() {
        let chain = PlanarChain::new(vec![0.25; 4]).unwrap();
        let q = [0.3, -0.5, 0.8, 0.2];
        let a = [0.7, -0.2, 0.4, -1.1];
        let j = chain.jacobian(&q);
        let r = range_part(&j, &a);
        let effector_speed = |v: &[f64]| j.iter().zip(v).fold([0.0; 2], |s, (c, v)| [s[0] + c[0] * v, s[1] + c[1] * v]);
        let (whole, range) = (effector_speed(&a), effector_speed(&r));
        assert!((whole[0] - range[0]).abs() < 1e-9 && (whole[1] - range[1]).abs() < 1e-9, "{whole:?} {range:?}");
        let rest: Vec<f64> = a.iter().zip(&r).map(|(a, r)| a - r).collect();
        let moved = effector_speed(&rest);
        assert!(moved[0].abs() < 1e-9 && moved[1].abs() < 1e-9);
        // The two parts are orthogonal, so their squares add up.
        let dot: f64 = rest.iter().zip(&r).map(|(x, y)| x * y).sum();
        assert!(dot.abs() < 1e-9);
    }

    #[test]
    fn pure_null_space_motion_has_share_one_and_effector_motion_share_zero() {
        let chain = PlanarChain::new(vec![0.25; 4]).unwrap();
        let motion = JointMotion::Velocity { dt: 0.05 };
        let q = vec![0.3, -0.5, 0.8, 0.2];
        let j = chain.jacobian(&q);
        // A joint speed made orthogonal to both Jacobian rows moves no effector.
        let a = [0.7, -0.2, 0.4, -1.1];
        let r = range_part(&j, &a);
        let null: Vec<f64> = a.iter().zip(&r).map(|(a, r)| a - r).collect();
        let step = |v: &[f64]| vec![q.clone(), q.iter().zip(v).map(|(q, v)| q + 0.05 * v).collect()];
        assert!((null_space_share(&chain, &step(&null), motion) - 1.0).abs() < 1e-6);
        assert!(null_space_share(&chain, &step(&r), motion) < 1e-6);
        let share = null_space_share(&chain, &step(&a), motion);
        let expected = null.iter().map(|x| x * x).sum::<f64>() / a.iter().map(|x| x * x).sum::<f64>();
        assert!((share - expected).abs() < 1e-6, "{share} vs {expected}");
    }
}
