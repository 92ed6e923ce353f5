//! Tabletop pairs at the student's own states, in rounds (`[own_states]`, beyond the paper: the
//! paper's student never moves before it is trained, and only the teacher's states make pairs).
//!
//! The TSL's start pairs put the student at an IK posture onto the teacher's gripper pose. A
//! redundant student steered for seconds drifts through its null space into postures no pair
//! holds, and there its per-step error grows. Here the current student is steered beside the
//! frozen teacher by the simulated hand, from pool-like starts; every `every`-th state it reaches
//! with the teacher's gripper over the region becomes a pair whose teacher is *reattached*: put
//! by IK onto the student's gripper pose, starting from the posture the teacher had at that step
//! (so the teacher keeps a posture of its own behaviour), and decoded on from there under the
//! same codes. The pair starts together, at a posture the student itself reaches, and asks what
//! the teacher would do in its place. Repeated in rounds this is DAgger (Ross, Gordon and
//! Bagnell, 2011) with the frozen teacher as the oracle: no expert data, and the student never
//! acts in the task (its rollouts are its own decoder through its own kinematics).

use serde::{Deserialize, Serialize};
use tsl_arm_task::TeacherPart;
use tsl_kinematics::Pose;
use tsl_models::DenseMlp;
use tsl_report::quantile;
use tsl_rng::Rng;
use tsl_transfer::{StartPool, TransferError, parallel_map, parallel_steered};

use crate::config::OwnStates;
use crate::transfer::{PATH_WIDTH, TabletopTransfer};

/// What one round's pairs were.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OwnStateRound {
    /// Pairs added.
    pub pairs: usize,
    /// States whose teacher IK missed the student's pose (no pair).
    pub missed: usize,
    /// The student's gripper distance from the teacher's at the paired states (mm): median, p99.
    pub gap_p50_mm: f64,
    pub gap_p99_mm: f64,
}

/// One round's pairs at the states `student` reaches when steered beside `teacher` (see the
/// module doc), shaped as the run's pool (`horizon`, `code_steps`: 1 holds the state's code over
/// the horizon).
pub fn own_state_pairs(
    task: &TabletopTransfer,
    teacher: &DenseMlp,
    student: &DenseMlp,
    own: &OwnStates,
    (horizon, code_steps): (usize, usize),
    rng: &mut Rng,
) -> Result<(StartPool, OwnStateRound), TransferError> {
    let (nt, ns) = (task.teacher.dof(), task.student.dof());
    let latent = teacher.input_dim() - nt;
    let teacher_starts = task.teacher_starts(own.paths, rng)?;
    let targets: Vec<Pose> = teacher_starts.chunks(nt).map(|q| task.teacher.pose(q)).collect();
    let (student_starts, _) = task.student_starts(&targets, rng);
    let codes = task.pool.hand.codes(own.paths, own.path_steps, latent, task.region.dt, rng);
    let tp = parallel_steered(teacher, &teacher_starts, &codes, nt, latent, &task.teacher.motion);
    let sp = parallel_steered(student, &student_starts, &codes, ns, latent, &task.student.motion);

    // States (path b, step t) with a code left for the horizon and the teacher over the region.
    let states: Vec<(usize, usize)> = (0..own.paths)
        .flat_map(|b| (1..=own.path_steps.saturating_sub(horizon) / own.every).map(move |k| (b, k * own.every)))
        .filter(|&(b, t)| task.region.contains(task.teacher.pose(&tp[t][b * nt..(b + 1) * nt]).position))
        .collect();
    // The teacher put onto the student's pose, and the student's gap from the teacher (mm).
    let placed = parallel_map(&states, |_, &(b, t)| {
        let (student_pose, teacher_q) = (task.student.pose(&sp[t][b * ns..(b + 1) * ns]), &tp[t][b * nt..(b + 1) * nt]);
        let teacher_pose = task.teacher.pose(teacher_q);
        let gap = (0..3).map(|k| (student_pose.position[k] - teacher_pose.position[k]).powi(2)).sum::<f64>().sqrt();
        Ok::<_, TransferError>((task.teacher.place(&student_pose, teacher_q), 1000.0 * gap))
    })?;
    let kept: Vec<usize> = (0..states.len()).filter(|&i| placed[i].0.converged).collect();
    let mut gaps: Vec<f64> = kept.iter().map(|&i| placed[i].1).collect();
    gaps.sort_by(f64::total_cmp);

    // The reattached teacher decoded on under the path's codes (its first held when code_steps = 1).
    let step_code = |i: usize, s: usize| if code_steps == 1 { states[i].1 } else { states[i].1 + s };
    let reattached: Vec<f64> = kept.iter().flat_map(|&i| placed[i].0.q.iter().copied()).collect();
    let pair_codes: Vec<Vec<f32>> = (0..horizon)
        .map(|s| {
            kept.iter()
                .flat_map(|&i| codes[step_code(i, s)][states[i].0 * latent..(states[i].0 + 1) * latent].iter().copied())
                .collect()
        })
        .collect();
    let path = parallel_steered(teacher, &reattached, &pair_codes, nt, latent, &task.teacher.motion);
    let mut part = TeacherPart::default();
    let mut student_states = Vec::with_capacity(kept.len() * ns);
    for (k, &i) in kept.iter().enumerate() {
        let (b, t) = states[i];
        let pair: Vec<f32> =
            (0..code_steps).flat_map(|s| pair_codes[s][k * latent..(k + 1) * latent].to_vec()).collect();
        part.push(&task.teacher, &path, k, 0, horizon, &pair);
        student_states.extend(sp[t][b * ns..(b + 1) * ns].iter().map(|&v| v as f32));
    }
    let round = OwnStateRound {
        pairs: kept.len(),
        missed: states.len() - kept.len(),
        gap_p50_mm: quantile(&gaps, 0.5),
        gap_p99_mm: quantile(&gaps, 0.99),
    };
    let pool = StartPool {
        teacher: part.states.into_iter().map(|v| v as f32).collect(),
        student: student_states,
        codes: part.codes,
        teacher_path: part.path,
        teacher_state_dim: nt,
        student_state_dim: ns,
        latent_dim: latent,
        code_steps,
        horizon,
        path_width: PATH_WIDTH,
        unreachable: 0,
    };
    Ok((pool, round))
}

#[cfg(test)]
#[path = "own_states_tests.rs"]
mod tests;
