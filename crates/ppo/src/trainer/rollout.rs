//! Collecting one rollout: every game steps `num_steps` times with actions sampled from the
//! policy, into the buffer, with the episode tallies, reward scaling and the bootstrap of
//! truncated games.

use std::collections::VecDeque;

use tsl_envs::{StepOutput, VecEnv};
use tsl_models::gather_rows;
use tsl_rng::Rng;

use super::Ppo;
use crate::buffer::RolloutBuffer;

/// What a training call keeps across its rollouts: the games in play, their episode tallies and
/// the buffer each rollout fills.
pub(super) struct Games {
    pub num_envs: usize,
    /// The call's random stream for sampled actions and minibatch order.
    pub rng: Rng,
    /// The games' current observations, normalised.
    pub norm_obs: Vec<f32>,
    out: StepOutput,
    pub buffer: RolloutBuffer,
    clipped: Vec<f32>,
    final_rows: Vec<f32>,
    ep_return: Vec<f64>,
    ep_len: Vec<usize>,
    /// The last 100 finished episodes' return and length.
    pub recent: VecDeque<(f64, usize)>,
    /// The buffer's rows, shuffled for each epoch.
    pub order: Vec<usize>,
}

impl Ppo {
    /// New games for a training call: the random stream forked from `env_steps`, as a resume
    /// does, so a run cut into calls at the same updates gives the same numbers.
    pub(super) fn start_games<E: VecEnv>(&mut self, env: &mut E) -> Games {
        let c = &self.config;
        let (n, od, ad) = (env.num_envs(), env.obs_dim(), env.action_dim());
        let stream = Rng::seed_from(c.seed).fork(self.env_steps as u64);
        let rng = stream.fork(1);
        let mut obs = vec![0.0; n * od];
        env.reset(stream.fork(2).next_u64(), &mut obs);
        let buffer = RolloutBuffer::new(c.num_steps, n, od, ad);
        let order: Vec<usize> = (0..buffer.len()).collect();
        let mut games = Games {
            num_envs: n,
            rng,
            norm_obs: obs,
            out: StepOutput::new(n, od),
            buffer,
            clipped: vec![0.0; n * ad],
            final_rows: Vec::new(),
            ep_return: vec![0.0f64; n],
            ep_len: vec![0usize; n],
            recent: VecDeque::with_capacity(100),
            order,
        };
        self.observe(&mut games.norm_obs);
        games
    }

    /// Steps every game `num_steps` times with sampled actions and fills the buffer, then its
    /// advantages (GAE).
    pub(super) fn collect_rollout<E: VecEnv>(&mut self, env: &mut E, g: &mut Games) {
        let c = self.config.clone();
        let (n, od, ad) = (g.num_envs, env.obs_dim(), env.action_dim());
        let dense = self.policy.dense();
        for t in 0..c.num_steps {
            let rows = g.buffer.rows(t);
            g.buffer.obs[rows.start * od..rows.end * od].copy_from_slice(&g.norm_obs);
            dense.sample(
                &g.norm_obs,
                &mut g.rng,
                &mut g.buffer.actions[rows.start * ad..rows.end * ad],
                &mut g.clipped,
                &mut g.buffer.log_probs[rows.clone()],
                &mut g.buffer.values[rows.clone()],
            );
            env.step(&g.clipped, &mut g.out);
            self.env_steps += n;
            let out = &g.out;
            for i in 0..n {
                g.ep_return[i] += f64::from(out.rewards[i]);
                g.ep_len[i] += 1;
                if out.terminated[i] || out.truncated[i] {
                    if g.recent.len() == 100 {
                        g.recent.pop_front();
                    }
                    g.recent.push_back((std::mem::take(&mut g.ep_return[i]), std::mem::take(&mut g.ep_len[i])));
                }
            }
            let rewards = &mut g.buffer.rewards[rows.clone()];
            rewards.copy_from_slice(&out.rewards);
            if let Some(s) = &mut self.reward_scaler {
                s.scale(rewards, |i| out.terminated[i] || out.truncated[i], c.gamma, c.reward_clip);
            }
            // Truncated games bootstrap from the value of their last observation.
            g.final_rows.clear();
            let cut: Vec<usize> = (0..n).filter(|&i| out.truncated[i] && !out.terminated[i]).collect();
            if !cut.is_empty() {
                g.final_rows.extend_from_slice(&gather_rows(&out.final_obs, od, &cut));
                if let Some(norm) = &self.obs_norm {
                    norm.normalize(&mut g.final_rows, c.obs_clip);
                }
                for (&i, v) in cut.iter().zip(dense.values(&g.final_rows)) {
                    rewards[i] += (c.gamma * f64::from(v)) as f32;
                }
            }
            for (d, i) in g.buffer.dones[rows].iter_mut().zip(0..n) {
                *d = out.terminated[i] || out.truncated[i];
            }
            g.norm_obs.copy_from_slice(&out.obs);
            self.observe(&mut g.norm_obs);
        }
        g.buffer.compute_gae(&dense.values(&g.norm_obs), c.gamma, c.gae_lambda);
    }
}
