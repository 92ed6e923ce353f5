//! Proximal Policy Optimisation (clipped surrogate, GAE, CleanRL's continuous-action recipe)
//! over any [`tsl_envs::VecEnv`]: how a task's learned expert is trained.
//!
//! - [`PpoConfig`]: every hyper-parameter, CleanRL defaults.
//! - [`Policy`] / [`DensePolicy`]: Gaussian actor with learned log-std and a critic; the dense
//!   copy does batched rollout inference in plain Rust.
//! - [`RunningNorm`], [`RewardScaler`]: observation normalisation and reward scaling.
//! - [`RolloutBuffer`], [`compute_gae`]: storage and GAE(lambda) with truncation bootstraps.
//! - [`ppo_loss`] and its parts: clipped surrogate, clipped value loss, entropy.
//! - [`Ppo`]: the loop (rollouts, minibatch epochs with a persistent Adam, lr annealing,
//!   progress, checkpoints, resume); [`Agent`] acts with a trained policy, [`evaluate`] scores it.
//!   [`Ppo::from_actor`] starts from a given actor (a copied controller, `tsl boost`), with
//!   critic-only warm-up updates and frozen observation statistics ([`PpoConfig`]);
//!   [`Ppo::train_until`] stops at an update, for learning curves measured along the way.
//!
//! Depends on burn, the `envs` crate (the `VecEnv` interface), `models` (MLP, dense forward,
//! the optimiser step, progress), `rng` and `artifacts` (atomic files, hashes).

mod buffer;
mod checkpoint;
mod config;
mod loss;
mod normalizer;
mod policy;
mod trainer;

pub use buffer::{RolloutBuffer, compute_gae};
pub use checkpoint::EvalPoint;
pub use checkpoint::{PpoCheckpointMeta, UpdateRecord, load_policy, save_policy};
pub use config::PpoConfig;
pub use loss::{
    ActorTerms, LossTargets, LossWeights, PpoLoss, actor_terms, clipped_surrogate, normalize_advantages, objective,
    ppo_loss, value_loss,
};
pub use normalizer::{RewardScaler, RunningNorm};
pub use policy::{DensePolicy, Policy, entropy, log_prob, log_prob_plain};
pub use trainer::selection::{Selection, best_point, reached};
pub use trainer::{Agent, Ppo, TrainSummary, evaluate};

/// Errors of PPO training and checkpoints.
#[derive(Debug, thiserror::Error)]
pub enum PpoError {
    #[error("PPO diverged at update {update}: {what} is NaN or infinite (lower the learning rate)")]
    NonFinite { update: usize, what: &'static str },
    #[error("the environment does not fit the policy: {0}")]
    Mismatch(String),
    #[error(transparent)]
    Model(#[from] tsl_models::ModelError),
    #[error(transparent)]
    Artifact(#[from] tsl_artifacts::ArtifactError),
}
