//! The teacher's side of an arm task's start pairs. The TSL teaches only pairs that start
//! together (Eq. 9), so a pair is a teacher state on its own path under a code z, the codes of
//! the horizon, the teacher's effector path over it (Eq. 11's targets) and the effector the
//! student's IK must reach. The task draws the teacher's starts and places the students.

use tsl_models::DenseMlp;
use tsl_rng::Rng;
use tsl_transfer::{HandConfig, JointStep, parallel_rollout, parallel_steered};

use crate::settings::ArmEffector;

/// The teacher's side of a batch of pairs: its states, the codes (`code_steps` per pair), its
/// effector path over the horizon, and the targets the students must reach.
pub struct TeacherPart<T> {
    pub states: Vec<f64>,
    pub codes: Vec<f32>,
    pub path: Vec<f32>,
    pub targets: Vec<T>,
}

impl<T> Default for TeacherPart<T> {
    fn default() -> Self {
        Self { states: Vec::new(), codes: Vec::new(), path: Vec::new(), targets: Vec::new() }
    }
}

impl<T> TeacherPart<T> {
    pub fn extend(&mut self, other: TeacherPart<T>) {
        self.states.extend(other.states);
        self.codes.extend(other.codes);
        self.path.extend(other.path);
        self.targets.extend(other.targets);
    }

    /// Records pair `b` of `path` (rollout blocks of `arm`) from `step` on, with `codes` for its
    /// steps.
    pub fn push<A: ArmEffector<Target = T>>(
        &mut self,
        arm: &A,
        path: &[Vec<f64>],
        b: usize,
        step: usize,
        horizon: usize,
        codes: &[f32],
    ) {
        let n = arm.dof();
        let q = &path[step][b * n..(b + 1) * n];
        self.states.extend_from_slice(q);
        self.targets.push(arm.target(q));
        for later in &path[step..=step + horizon] {
            arm.path_row(&later[b * n..(b + 1) * n], &mut self.path);
        }
        self.codes.extend_from_slice(codes);
    }
}

/// The steered share of a pool: `size` pairs whose codes `hand` moves (control period `dt` s),
/// each starting within `max_steps` steps at a state where `inside` holds.
pub struct SteeredPairs<'a, F> {
    pub size: usize,
    pub hand: &'a HandConfig,
    pub dt: f64,
    pub max_steps: usize,
    pub inside: F,
}

/// The frozen teacher decoding pairs: its arm, its decoder, its step and the TSL's horizon.
pub struct TeacherPairs<'a, A, M> {
    pub arm: &'a A,
    pub teacher: &'a DenseMlp,
    pub motion: M,
    pub horizon: usize,
}

impl<A: ArmEffector, M: JointStep + Copy> TeacherPairs<'_, A, M> {
    fn latent(&self) -> usize {
        self.teacher.input_dim() - self.arm.dof()
    }

    /// `held` pairs that hold one code (the paper's), `code_steps` copies of it each, after
    /// 0..=`burn_in` steps; then the `steered` ones. `starts` draws each batch's teacher starts.
    pub fn draw<E>(
        &self,
        mut starts: impl FnMut(usize, &mut Rng) -> Result<Vec<f64>, E>,
        (held, burn_in, code_steps): (usize, usize, usize),
        steered: Option<SteeredPairs<'_, impl Fn(&[f64]) -> bool>>,
        rng: &mut Rng,
    ) -> Result<TeacherPart<A::Target>, E> {
        let held_starts = starts(held, rng)?;
        let mut part = self.held(&held_starts, burn_in, code_steps, rng);
        if let Some(steered) = steered {
            let steered_starts = starts(steered.size, rng)?;
            part.extend(self.steered(
                &steered_starts,
                (steered.hand, steered.dt),
                steered.max_steps,
                steered.inside,
                rng,
            ));
        }
        Ok(part)
    }

    /// A pair from each of `starts`, decoding one random code held for 0..=`burn_in` steps and
    /// the horizon (the paper's pairs); each pair repeats its code `code_steps` times.
    fn held(&self, starts: &[f64], burn_in: usize, code_steps: usize, rng: &mut Rng) -> TeacherPart<A::Target> {
        let (n, latent, horizon) = (self.arm.dof(), self.latent(), self.horizon);
        let size = starts.len() / n;
        let codes = rng.normals_f32(size * latent);
        let path = parallel_rollout(self.teacher, starts, &codes, n, latent, burn_in + horizon, self.motion);
        let mut part = TeacherPart::default();
        for b in 0..size {
            let step = rng.below(burn_in + 1);
            part.push(self.arm, &path, b, step, horizon, &codes[b * latent..(b + 1) * latent].repeat(code_steps));
        }
        part
    }

    /// A pair from each of `starts`, steered by `hand` (control period `dt` s) for up to
    /// `max_steps` steps and the horizon; it starts at a step drawn among those at which
    /// `inside` holds for the teacher's state (at step 0 where none does).
    fn steered(
        &self,
        starts: &[f64],
        (hand, dt): (&HandConfig, f64),
        max_steps: usize,
        inside: impl Fn(&[f64]) -> bool,
        rng: &mut Rng,
    ) -> TeacherPart<A::Target> {
        let (n, latent, horizon) = (self.arm.dof(), self.latent(), self.horizon);
        let size = starts.len() / n;
        let codes = hand.codes(size, max_steps + horizon, latent, dt, rng);
        let path = parallel_steered(self.teacher, starts, &codes, n, latent, self.motion);
        let mut part = TeacherPart::default();
        for b in 0..size {
            let steps: Vec<usize> = (0..=max_steps).filter(|&t| inside(&path[t][b * n..(b + 1) * n])).collect();
            let step = if steps.is_empty() { 0 } else { steps[rng.below(steps.len())] };
            let pair_codes: Vec<f32> =
                (step..step + horizon).flat_map(|t| codes[t][b * latent..(b + 1) * latent].iter().copied()).collect();
            part.push(self.arm, &path, b, step, horizon, &pair_codes);
        }
        part
    }
}
