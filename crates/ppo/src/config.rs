//! Every PPO hyper-parameter, with its default (CleanRL's `ppo_continuous_action.py`) beside it.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Env steps (summed over all games) to train for: 1,000,000.
    pub total_env_steps: usize,
    /// Steps per game in one rollout: 2048 (the batch is this times the number of games).
    pub num_steps: usize,
    /// Hidden widths of actor and critic: [64, 64].
    pub hidden: Vec<usize>,
    /// Initial log standard deviation of the Gaussian policy: 0.0.
    pub init_log_std: f64,
    /// Adam learning rate: 3e-4.
    pub lr: f64,
    /// Anneal the learning rate linearly to 0 over the run: true.
    pub anneal_lr: bool,
    /// Discount: 0.99.
    pub gamma: f64,
    /// GAE lambda: 0.95.
    pub gae_lambda: f64,
    /// Surrogate clip range epsilon: 0.2.
    pub clip_coef: f64,
    /// Clip the value loss around the old values with `clip_coef`: true.
    pub clip_value_loss: bool,
    /// Value loss weight: 0.5.
    pub value_coef: f64,
    /// Entropy bonus weight: 0.0.
    pub entropy_coef: f64,
    /// Cap on the L2 norm of all gradients together (PyTorch's clip_grad_norm_): Some(0.5).
    pub max_grad_norm: Option<f64>,
    /// Passes over each rollout: 10.
    pub update_epochs: usize,
    /// Minibatches per pass: 32.
    pub num_minibatches: usize,
    /// Normalise advantages within each minibatch: true.
    pub normalize_advantages: bool,
    /// Normalise observations with running statistics (gym's NormalizeObservation): true.
    pub normalize_obs: bool,
    /// Clip normalised observations to +-this: 10.0.
    pub obs_clip: f64,
    /// Scale rewards by the running std of the discounted return (gym's NormalizeReward): true.
    pub normalize_rewards: bool,
    /// Clip scaled rewards to +-this: 10.0.
    pub reward_clip: f64,
    /// Stop an update's epochs early once the approximate KL exceeds this: None.
    pub target_kl: Option<f64>,
    /// Seed of the weights, the environment and the sampling: 1.
    pub seed: u64,
    /// Write a checkpoint every this many updates (when a checkpoint path is given): 10.
    pub checkpoint_every: usize,
    /// Threads of one minibatch step: 1 is one graph of the whole objective; 2 or more puts the
    /// actor's terms and the critic's on two threads (`tsl_models::term_gradients`), which gives
    /// the same gradients bit for bit, so this is a speed setting only: 1. Left out of the JSON
    /// when 1, so that configs and checkpoints written before the setting existed read the same.
    #[serde(skip_serializing_if = "is_one")]
    pub threads: usize,
    /// The first this many updates train the critic alone (the actor and its log-std get no
    /// gradient): a policy that starts from a copied controller (`tsl boost`) keeps its
    /// behaviour while the value function learns to judge it. 0 (left out of the JSON): 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub critic_warmup_updates: usize,
    /// Keep the observation statistics as they start (normalise, never update): an actor
    /// copied from a controller has those statistics folded into its first layer, and updating
    /// them changes its function outside PPO's clipped steps. false (left out of the JSON): false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub freeze_obs_norm: bool,
    /// Hidden widths of the actor where they differ from `hidden` (the critic's): an actor
    /// copied from a controller of another shape. None (left out of the JSON): `hidden`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actor_hidden: Option<Vec<usize>>,
}

fn is_one(threads: &usize) -> bool {
    *threads == 1
}

fn is_zero(updates: &usize) -> bool {
    *updates == 0
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            total_env_steps: 1_000_000,
            num_steps: 2048,
            hidden: vec![64, 64],
            init_log_std: 0.0,
            lr: 3e-4,
            anneal_lr: true,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_coef: 0.2,
            clip_value_loss: true,
            value_coef: 0.5,
            entropy_coef: 0.0,
            max_grad_norm: Some(0.5),
            update_epochs: 10,
            num_minibatches: 32,
            normalize_advantages: true,
            normalize_obs: true,
            obs_clip: 10.0,
            normalize_rewards: true,
            reward_clip: 10.0,
            target_kl: None,
            seed: 1,
            checkpoint_every: 10,
            threads: 1,
            critic_warmup_updates: 0,
            freeze_obs_norm: false,
            actor_hidden: None,
        }
    }
}

impl PpoConfig {
    /// The settings that shape a trained policy, for labels that tell checkpoints apart: the budget,
    /// the checkpoint interval and the threads of a minibatch step (a speed setting) set to fixed
    /// values, so changing them keeps a checkpoint usable.
    pub fn policy_shaping(&self) -> Self {
        Self { total_env_steps: 0, checkpoint_every: 0, ..self.speed_neutral() }
    }

    /// These settings with the ones that change only the speed, never a number (the threads of
    /// a minibatch step), at fixed values.
    pub fn speed_neutral(&self) -> Self {
        Self { threads: 1, ..self.clone() }
    }

    /// The actor's hidden widths: `actor_hidden`, else `hidden`.
    pub fn actor_widths(&self) -> &[usize] {
        self.actor_hidden.as_deref().unwrap_or(&self.hidden)
    }

    /// Rollout size for `num_envs` games.
    pub fn batch_size(&self, num_envs: usize) -> usize {
        self.num_steps * num_envs
    }

    pub fn minibatch_size(&self, num_envs: usize) -> usize {
        (self.batch_size(num_envs) / self.num_minibatches.max(1)).max(1)
    }

    /// Updates in the run (the last rollout may overshoot `total_env_steps`).
    pub fn num_updates(&self, num_envs: usize) -> usize {
        self.total_env_steps.div_ceil(self.batch_size(num_envs).max(1))
    }

    /// Learning rate of update `update` (0-based) of `updates`.
    pub fn lr_at(&self, update: usize, updates: usize) -> f64 {
        if self.anneal_lr && updates > 0 { self.lr * (1.0 - update as f64 / updates as f64) } else { self.lr }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One thread is left out of the JSON, so checkpoints and training labels written before the
    /// setting existed compare equal; other counts are written and read back.
    #[test]
    fn one_thread_is_not_written() {
        let json = serde_json::to_string(&PpoConfig::default()).unwrap();
        assert!(!json.contains("threads"), "{json}");
        let two = PpoConfig { threads: 2, ..PpoConfig::default() };
        let json = serde_json::to_string(&two).unwrap();
        assert!(json.contains("\"threads\":2"), "{json}");
        assert_eq!(serde_json::from_str::<PpoConfig>(&json).unwrap(), two);
        let old: PpoConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(old.threads, 1);
    }
}
