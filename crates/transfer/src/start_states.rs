//! Where teacher and student start: the pool of state pairs the TSL learns from.
//!
//! The TSL only teaches when d_0 is small (Eq. 9), so pairs are built to start together:
//! 1. a teacher state: a start in the task region (the teacher's own start distribution), run
//!    for 0..=`burn_in_steps` steps under the frozen teacher decoder with a random code z, so the
//!    pool also covers the states the teacher visits while it is being steered; the teacher then
//!    goes on with the same z for the TSL horizon, and its effector path is stored with the pair
//!    (the teacher is frozen, so its path is a constant of the pair: training never runs it);
//! 2. the student reaches the teacher's effector by IK with its posture term;
//! 3. the student's joints get Gaussian noise (`posture_noise`, radians) and IK moves the effector
//!    back onto the teacher's: the noise survives only in the null space, so the student learns
//!    from postures around its IK posture (those it drifts into when steered) while d_0 stays
//!    below 1e-6 L.
//!
//! Nothing here uses the expert or its data; the student never acts in the task.

use serde::{Deserialize, Serialize};
use tsl_envs::{Arm, CircleTask};
use tsl_models::DenseMlp;
use tsl_rng::Rng;

use crate::TransferError;
use crate::rollout::decode_rollout;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoolConfig {
    /// Number of (teacher, student) start pairs; batches are drawn from it.
    pub size: usize,
    pub burn_in_steps: usize,
    pub posture_noise: f64,
}

/// Start pairs with their codes and the teacher's effector path, row-major:
/// teacher `[size, teacher_dof]`, student `[size, student_dof]`, codes `[size, latent]`,
/// teacher_path `[size, (horizon + 1) * 2]` (effector x, y at steps 0..=horizon).
#[derive(Debug, Clone, PartialEq)]
pub struct StartPool {
    pub teacher: Vec<f32>,
    pub student: Vec<f32>,
    pub codes: Vec<f32>,
    pub teacher_path: Vec<f32>,
    pub teacher_dof: usize,
    pub student_dof: usize,
    pub latent_dim: usize,
    pub horizon: usize,
}

impl StartPool {
    pub fn len(&self) -> usize {
        self.teacher.len() / self.teacher_dof
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn build(
        config: &PoolConfig,
        task: &CircleTask,
        teacher_arm: &Arm,
        teacher: &DenseMlp,
        student_arm: &Arm,
        horizon: usize,
        rng: &mut Rng,
    ) -> Result<Self, TransferError> {
        let (nt, ns) = (teacher_arm.dof(), student_arm.dof());
        let latent = teacher.input_dim() - nt;
        let points: Vec<[f64; 2]> =
            (0..config.size).map(|_| task.sample_point(teacher_arm.total_length(), rng)).collect();
        let starts: Vec<f64> = parallel_map(&points, |_, p| teacher_arm.reach(*p))?.concat();
        let codes = rng.normals_f32(config.size * latent);
        let path = parallel_rollout(teacher, &starts, &codes, nt, latent, config.burn_in_steps + horizon, task.dt);
        let mut teacher_states = Vec::with_capacity(config.size * nt);
        let mut teacher_path = Vec::with_capacity(config.size * (horizon + 1) * 2);
        let mut targets = Vec::with_capacity(config.size);
        for b in 0..config.size {
            let step = rng.below(config.burn_in_steps + 1);
            let q = &path[step][b * nt..(b + 1) * nt];
            teacher_states.extend_from_slice(q);
            targets.push(teacher_arm.chain.effector(q));
            for later in &path[step..=step + horizon] {
                let e = teacher_arm.chain.effector(&later[b * nt..(b + 1) * nt]);
                teacher_path.extend([e[0] as f32, e[1] as f32]);
            }
        }
        let noise: Vec<f64> = (0..config.size * ns).map(|_| rng.normal() * config.posture_noise).collect();
        let student_states = parallel_map(&targets, |b, target| -> Result<Vec<f64>, TransferError> {
            let q = student_arm.reach(*target)?;
            if config.posture_noise == 0.0 {
                return Ok(q);
            }
            let noisy: Vec<f64> = q.iter().zip(&noise[b * ns..(b + 1) * ns]).map(|(a, n)| a + n).collect();
            Ok(student_arm.reattach(&noisy, *target)?)
        })?;
        Ok(Self {
            teacher: teacher_states.into_iter().map(|v| v as f32).collect(),
            student: student_states.into_iter().flatten().map(|v| v as f32).collect(),
            codes,
            teacher_path,
            teacher_dof: nt,
            student_dof: ns,
            latent_dim: latent,
            horizon,
        })
    }
}

/// [`decode_rollout`] split over the cores by rows.
fn parallel_rollout(
    decoder: &DenseMlp,
    starts: &[f64],
    codes: &[f32],
    dof: usize,
    latent: usize,
    steps: usize,
    dt: f64,
) -> Vec<Vec<f64>> {
    let rows: Vec<usize> = (0..starts.len() / dof).collect();
    let workers = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).max(1);
    let chunk = rows.len().div_ceil(workers).max(1);
    let parts: Vec<&[usize]> = rows.chunks(chunk).collect();
    let pieces = parallel_map(&parts, |_, part| -> Result<Vec<Vec<f64>>, TransferError> {
        let (a, b) = (part[0], part[part.len() - 1] + 1);
        Ok(decode_rollout(decoder, &starts[a * dof..b * dof], &codes[a * latent..b * latent], dof, steps, dt))
    })
    .expect("rollouts cannot fail");
    (0..=steps).map(|t| pieces.iter().flat_map(|p| p[t].iter().copied()).collect()).collect()
}

/// Maps `f` over `items` on every core, keeping order; the first error wins.
fn parallel_map<T: Sync, R: Send, E: Send>(
    items: &[T],
    f: impl Fn(usize, &T) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E> {
    let workers = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).max(1);
    let chunk = items.len().div_ceil(workers).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .enumerate()
            .map(|(c, part)| {
                let f = &f;
                scope.spawn(move || {
                    part.iter().enumerate().map(|(i, t)| f(c * chunk + i, t)).collect::<Result<Vec<R>, E>>()
                })
            })
            .collect();
        let mut out = Vec::with_capacity(items.len());
        for h in handles {
            out.extend(h.join().expect("a pool worker panicked")?);
        }
        Ok(out)
    })
}
