//! Rollout storage, `[num_steps, num_envs]` row-major, and GAE(lambda) advantages.
//!
//! `done[t]` marks that a game ended with step t (terminated or truncated). At a truncation the
//! game did not really end, so the bootstrap `gamma * V(final_obs)` is folded into that step's
//! reward before GAE (as Stable-Baselines3 does); GAE then treats every `done` as an end.

/// What one rollout collected, plus its advantages and returns once [`compute_gae`] ran.
#[derive(Debug, Clone)]
pub struct RolloutBuffer {
    pub num_steps: usize,
    pub num_envs: usize,
    pub obs_dim: usize,
    pub action_dim: usize,
    /// Normalised observations the actions were chosen on, `[T * N, obs_dim]`.
    pub obs: Vec<f32>,
    /// Unclipped Gaussian samples, `[T * N, action_dim]`.
    pub actions: Vec<f32>,
    pub log_probs: Vec<f32>,
    pub values: Vec<f32>,
    /// Rewards (scaled if configured), truncation bootstraps included.
    pub rewards: Vec<f32>,
    pub dones: Vec<bool>,
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
}

impl RolloutBuffer {
    pub fn new(num_steps: usize, num_envs: usize, obs_dim: usize, action_dim: usize) -> Self {
        let n = num_steps * num_envs;
        Self {
            num_steps,
            num_envs,
            obs_dim,
            action_dim,
            obs: vec![0.0; n * obs_dim],
            actions: vec![0.0; n * action_dim],
            log_probs: vec![0.0; n],
            values: vec![0.0; n],
            rewards: vec![0.0; n],
            dones: vec![false; n],
            advantages: vec![0.0; n],
            returns: vec![0.0; n],
        }
    }

    pub fn len(&self) -> usize {
        self.num_steps * self.num_envs
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row range of step `t` (all games).
    pub fn rows(&self, t: usize) -> std::ops::Range<usize> {
        t * self.num_envs..(t + 1) * self.num_envs
    }

    /// Fills `advantages` and `returns`; `last_values` are the values of the observations after
    /// the last step (one per game).
    pub fn compute_gae(&mut self, last_values: &[f32], gamma: f64, lambda: f64) {
        compute_gae(
            &self.rewards,
            &self.values,
            &self.dones,
            last_values,
            gamma,
            lambda,
            &mut self.advantages,
            &mut self.returns,
        );
    }
}

/// GAE(lambda) over `[T, N]` row-major arrays; see the module doc for `dones`.
#[allow(clippy::too_many_arguments)]
pub fn compute_gae(
    rewards: &[f32],
    values: &[f32],
    dones: &[bool],
    last_values: &[f32],
    gamma: f64,
    lambda: f64,
    advantages: &mut [f32],
    returns: &mut [f32],
) {
    let n = last_values.len();
    let steps = rewards.len() / n;
    for (e, &last_value) in last_values.iter().enumerate() {
        let mut last_gae = 0.0f64;
        for t in (0..steps).rev() {
            let i = t * n + e;
            let next_value = if t + 1 == steps { last_value } else { values[i + n] };
            let live = if dones[i] { 0.0 } else { 1.0 };
            let delta = f64::from(rewards[i]) + gamma * f64::from(next_value) * live - f64::from(values[i]);
            last_gae = delta + gamma * lambda * live * last_gae;
            advantages[i] = last_gae as f32;
            returns[i] = (last_gae + f64::from(values[i])) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gae_matches_a_hand_computed_three_step_case() {
        // Two games, three steps. Game 0: terminated at t=1, then a new game at t=2.
        // Game 1: truncated at t=1 with V(final_obs) = 4, whose bootstrap gamma*4 = 2 is in r.
        let (g, l) = (0.5, 0.5);
        let rewards = [1.0, 1.0, 2.0, 3.0 + 2.0, 3.0, -1.0];
        let values = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
        let dones = [false, false, true, true, false, false];
        let last = [10.0, 6.0];
        let (mut adv, mut ret) = ([0.0f32; 6], [0.0f32; 6]);
        compute_gae(&rewards, &values, &dones, &last, g, l, &mut adv, &mut ret);
        // Game 0: t2: d = 3 + 0.5*10 - 2.5 = 5.5, A = 5.5.
        //         t1 (done): d = 2 - 1.5 = 0.5, A = 0.5.
        //         t0: d = 1 + 0.5*1.5 - 0.5 = 1.25, A = 1.25 + 0.25*0.5 = 1.375.
        // Game 1: t2: d = -1 + 0.5*6 - 3 = -1, A = -1.
        //         t1 (truncated): d = 5 - 2 = 3, A = 3.
        //         t0: d = 1 + 0.5*2 - 1 = 1, A = 1 + 0.25*3 = 1.75.
        let want = [1.375, 1.75, 0.5, 3.0, 5.5, -1.0];
        for (a, w) in adv.iter().zip(want) {
            assert!((a - w).abs() < 1e-6, "{adv:?}");
        }
        for i in 0..6 {
            assert!((ret[i] - (want[i] + values[i])).abs() < 1e-6);
        }
    }
}
