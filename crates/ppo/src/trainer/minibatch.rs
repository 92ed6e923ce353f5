//! One minibatch step of the PPO update: the rows gathered from the rollout, the clipped
//! objective (on one graph, or the actor's and the critic's terms on two threads), Adam's step,
//! and the loss's statistics read back.

use burn::tensor::Tensor;
use tsl_models::{BatchPart, StepLoss, StepValues, batch_gradients, gather_rows, matrix, term_gradients};

use super::{Ppo, vector};
use crate::PpoError;
use crate::buffer::RolloutBuffer;
use crate::loss::{ActorTerms, LossWeights, actor_terms, normalize_advantages, objective, value_loss};
use crate::policy::Policy;

impl Ppo {
    /// One Adam step on the rows `mb` of the rollout; returns the loss's statistics. With
    /// `critic_only` the step's loss is the value term alone, so the actor gets no gradient.
    pub(super) fn minibatch_step(
        &mut self,
        buffer: &RolloutBuffer,
        mb: &[usize],
        weights: &LossWeights,
        lr: f64,
        critic_only: bool,
    ) -> Result<MinibatchStats, PpoError> {
        let d = &self.device;
        let pick = |v: &[f32]| mb.iter().map(|&i| v[i]).collect::<Vec<f32>>();
        let mut advantages = pick(&buffer.advantages);
        if self.config.normalize_advantages {
            // Over the whole minibatch, before it is split into parts.
            normalize_advantages(&mut advantages);
        }
        let rows = Minibatch {
            obs: gather_rows(&buffer.obs, buffer.obs_dim, mb),
            actions: gather_rows(&buffer.actions, buffer.action_dim, mb),
            advantages,
            log_probs: pick(&buffer.log_probs),
            returns: pick(&buffer.returns),
            values: pick(&buffer.values),
        };
        let (obs_dim, action_dim) = (buffer.obs_dim, buffer.action_dim);
        let n = rows.advantages.len();
        let obs = || matrix(rows.obs.clone(), n, obs_dim, d);
        let value_term = |values| {
            let (old_values, returns) = (vector(rows.values.clone(), d), vector(rows.returns.clone(), d));
            value_loss(values, old_values, returns, weights.clip_value.then_some(weights.clip))
        };
        let actor_terms_of = |policy: &Policy, obs| {
            let (log_probs, entropy) = policy.evaluate(obs, matrix(rows.actions.clone(), n, action_dim, d));
            let old_log_probs = vector(rows.log_probs.clone(), d);
            (actor_terms(log_probs, old_log_probs, vector(rows.advantages.clone(), d), weights), entropy)
        };
        let (values, grads) = if self.config.threads <= 1 || critic_only {
            // One graph of the whole objective.
            let whole = |policy: &Policy, _: &(), _: BatchPart| {
                let obs = obs();
                let (actor, entropy) = actor_terms_of(policy, obs.clone());
                let value = value_term(policy.value(obs));
                let total = if critic_only {
                    value.clone().mul_scalar(weights.value_coef)
                } else {
                    objective(actor.policy.clone(), value.clone(), entropy.clone(), weights)
                };
                StepLoss { total, parts: loss_parts(actor, Some(value), entropy) }
            };
            batch_gradients(&self.policy, &(), &whole, 1)?
        } else {
            // The actor's terms and the critic's on two threads: no parameter is in both, so
            // the gradients are the one graph's bit for bit.
            let actor = |policy: &Policy| {
                let (actor, entropy) = actor_terms_of(policy, obs());
                let total = actor.policy.clone() - entropy.clone().mul_scalar(weights.entropy_coef);
                StepLoss { total, parts: loss_parts(actor, None, entropy) }
            };
            let critic = |policy: &Policy| {
                let value = value_term(policy.value(obs()));
                StepLoss { total: value.clone().mul_scalar(weights.value_coef), parts: vec![("value", value)] }
            };
            term_gradients(&self.policy, &[&actor, &critic])?
        };
        let stats = MinibatchStats::from_values(&values);
        if let Some((what, _)) = stats.named().into_iter().find(|(_, v)| !v.is_finite()) {
            return Err(PpoError::NonFinite { update: self.updates, what });
        }
        let policy = self.policy.clone();
        self.policy = self.optimizer.step_gradients(policy, grads, lr);
        Ok(stats)
    }
}

/// The named parts of a minibatch's loss that [`MinibatchStats`] reads.
fn loss_parts(actor: ActorTerms, value: Option<Tensor<1>>, entropy: Tensor<1>) -> Vec<(&'static str, Tensor<1>)> {
    let mut parts = vec![("policy", actor.policy)];
    parts.extend(value.map(|v| ("value", v)));
    parts.extend([("entropy", entropy), ("approx_kl", actor.approx_kl), ("clip_fraction", actor.clip_fraction)]);
    parts
}

/// The rows of one minibatch, gathered from the rollout (row-major, advantages normalised).
struct Minibatch {
    obs: Vec<f32>,
    actions: Vec<f32>,
    advantages: Vec<f32>,
    log_probs: Vec<f32>,
    returns: Vec<f32>,
    values: Vec<f32>,
}

/// The statistics of one minibatch step, read back from the device in one transfer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct MinibatchStats {
    pub total: f32,
    pub policy: f32,
    pub value: f32,
    pub entropy: f32,
    pub approx_kl: f32,
    pub clip_fraction: f32,
}

impl MinibatchStats {
    pub(super) fn from_values(values: &StepValues) -> Self {
        let part = |name: &str| values.parts.iter().find(|(n, _)| *n == name).map_or(f32::NAN, |(_, v)| *v as f32);
        Self {
            total: values.total as f32,
            policy: part("policy"),
            value: part("value"),
            entropy: part("entropy"),
            approx_kl: part("approx_kl"),
            clip_fraction: part("clip_fraction"),
        }
    }

    /// Every value with the name errors use.
    pub(super) fn named(&self) -> [(&'static str, f32); 6] {
        [
            ("loss", self.total),
            ("policy loss", self.policy),
            ("value loss", self.value),
            ("entropy", self.entropy),
            ("approx KL", self.approx_kl),
            ("clip fraction", self.clip_fraction),
        ]
    }
}
