//! The PPO loop: collect `num_steps` steps of every game with the dense policy (one batched
//! forward per step for all games), compute GAE, then `update_epochs` passes of minibatch Adam
//! steps on the Burn policy (persistent optimiser, gradient clipping, linear lr annealing).

use std::collections::VecDeque;
use std::path::Path;
use std::time::Instant;

use burn::tensor::{Device, Tensor, TensorData};
use tsl_envs::{StepOutput, VecEnv};
use tsl_models::{Mlp, OptimConfig, Progress, Trainer};

use crate::PpoError;
use crate::checkpoint::{
    EvalPoint, PpoCheckpointMeta, UpdateRecord, load_optimizer, load_policy, save_optimizer, save_policy,
};
use crate::config::PpoConfig;
use crate::loss::LossWeights;
use crate::normalizer::{RewardScaler, RunningNorm};
use crate::policy::{DensePolicy, Policy};
use minibatch::MinibatchStats;
use rollout::Games;
use selection::{Selection, reached};

mod minibatch;
mod rollout;
pub(crate) mod selection;

/// A PPO learner: the policy, its optimiser and the running statistics.
pub struct Ppo {
    pub config: PpoConfig,
    policy: Policy,
    optimizer: Trainer,
    obs_norm: Option<RunningNorm>,
    reward_scaler: Option<RewardScaler>,
    /// Env steps (all games) trained on so far.
    pub env_steps: usize,
    pub updates: usize,
    /// Names the run in progress output and checkpoints.
    pub label: String,
    /// Wall-clock training seconds so far, summed over resumed sessions.
    pub train_seconds: f64,
    /// The learning curve: one record per update.
    pub history: Vec<UpdateRecord>,
    /// The evaluation curve of a run trained with a [`Selection`]: one point per evaluation.
    pub evaluations: Vec<EvalPoint>,
    device: Device,
}

/// What a [`Ppo::train`] call did.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSummary {
    pub env_steps: usize,
    pub updates: usize,
    pub seconds: f64,
    /// Of `seconds`: collecting rollouts (env steps and the policy's inference) and the
    /// minibatch updates.
    pub rollout_seconds: f64,
    pub update_seconds: f64,
    /// Mean undiscounted return and length of the last (up to) 100 finished games.
    pub mean_return: f64,
    pub mean_length: f64,
}

/// A trained policy acting deterministically (the Gaussian mean, clipped to [-1, 1]).
#[derive(Debug, Clone)]
pub struct Agent {
    pub policy: DensePolicy,
    pub obs_norm: Option<RunningNorm>,
    pub obs_clip: f64,
}

impl Agent {
    /// Actions `[batch, action_dim]` for raw observations `[batch, obs_dim]`.
    pub fn act(&self, obs: &[f32]) -> Vec<f32> {
        let mut x = obs.to_vec();
        if let Some(norm) = &self.obs_norm {
            norm.normalize(&mut x, self.obs_clip);
        }
        let mut a = self.policy.mean(&x);
        a.iter_mut().for_each(|v| *v = v.clamp(-1.0, 1.0));
        a
    }
}

/// Undiscounted returns of the first `episodes` games `agent` finishes in `env` (reset with `seed`).
pub fn evaluate<E: VecEnv>(agent: &Agent, env: &mut E, episodes: usize, seed: u64) -> Vec<f64> {
    let n = env.num_envs();
    let mut obs = vec![0.0; n * env.obs_dim()];
    env.reset(seed, &mut obs);
    let mut out = StepOutput::new(n, env.obs_dim());
    let mut running = vec![0.0f64; n];
    let mut returns = Vec::with_capacity(episodes + n);
    while returns.len() < episodes {
        env.step(&agent.act(&obs), &mut out);
        for (i, sum) in running.iter_mut().enumerate() {
            *sum += f64::from(out.rewards[i]);
            if out.terminated[i] || out.truncated[i] {
                returns.push(std::mem::take(sum));
            }
        }
        obs.copy_from_slice(&out.obs);
    }
    returns.truncate(episodes);
    returns
}

fn vector(data: Vec<f32>, device: &Device) -> Tensor<1> {
    let n = data.len();
    Tensor::from_data(TensorData::new(data, [n]), device)
}

impl Ppo {
    /// A fresh learner for games of `obs_dim` / `action_dim`; `device` must have autodiff.
    pub fn new(config: PpoConfig, obs_dim: usize, action_dim: usize, num_envs: usize, device: &Device) -> Self {
        device.seed(config.seed);
        let policy =
            Policy::new(obs_dim, action_dim, config.actor_widths(), &config.hidden, config.init_log_std, device);
        Self::around(config, policy, num_envs, device)
    }

    /// A fresh learner whose actor is `actor` (e.g. a controller copied into an actor's shape),
    /// with a fresh critic of `config.hidden` drawn from the stream of `config.seed`, and
    /// observation statistics gathered beforehand (kept when `config.normalize_obs`); `device`
    /// must have autodiff.
    pub fn from_actor(
        config: PpoConfig,
        actor: Mlp,
        obs_norm: Option<RunningNorm>,
        num_envs: usize,
        device: &Device,
    ) -> Self {
        device.seed(config.seed);
        let policy = Policy::from_actor(actor, &config.hidden, config.init_log_std, device);
        let mut ppo = Self::around(config, policy, num_envs, device);
        if ppo.config.normalize_obs {
            ppo.obs_norm = obs_norm.or(ppo.obs_norm);
        }
        ppo
    }

    /// A learner at update 0 around `policy`, with a fresh optimiser and statistics.
    fn around(config: PpoConfig, policy: Policy, num_envs: usize, device: &Device) -> Self {
        let obs_dim = policy.obs_dim();
        Self {
            optimizer: Trainer::new(&optim_config(&config)),
            obs_norm: config.normalize_obs.then(|| RunningNorm::new(obs_dim)),
            reward_scaler: config.normalize_rewards.then(|| RewardScaler::new(num_envs)),
            config,
            policy,
            env_steps: 0,
            updates: 0,
            label: "ppo".into(),
            train_seconds: 0.0,
            history: Vec::new(),
            evaluations: Vec::new(),
            device: device.clone(),
        }
    }

    /// Continues from a checkpoint: policy, statistics, step counts and Adam's state (both moments
    /// and step count per parameter, checked against the sidecar's `optimizer_hash`; keyed by the
    /// parameters' places, or in older checkpoints by saved ids the policy takes back), so Adam goes on from its moments
    /// instead of from zero (the games are still reset and the random stream re-forked from
    /// `env_steps`). A checkpoint without `optimizer_file` (written before the optimiser state was
    /// saved) resumes with Adam afresh.
    pub fn resume(meta_path: &Path, device: &Device) -> Result<Self, PpoError> {
        let (policy, meta) = load_policy(meta_path, device)?;
        let mut optimizer = Trainer::new(&optim_config(&meta.config));
        load_optimizer(&mut optimizer, &policy, meta_path, &meta)?;
        Ok(Self {
            optimizer,
            config: meta.config,
            policy,
            obs_norm: meta.obs_norm,
            reward_scaler: meta.reward_scaler,
            env_steps: meta.env_steps,
            updates: meta.updates,
            label: meta.label,
            train_seconds: meta.train_seconds,
            history: meta.history,
            evaluations: meta.evaluations,
            device: device.clone(),
        })
    }

    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    pub fn agent(&self) -> Agent {
        Agent { policy: self.policy.dense(), obs_norm: self.obs_norm.clone(), obs_clip: self.config.obs_clip }
    }

    /// Writes a checkpoint (weights, Adam's state and metadata, each atomically, metadata last) at
    /// `meta_path`.
    pub fn save(&self, meta_path: &Path) -> Result<PpoCheckpointMeta, PpoError> {
        let (optimizer_file, optimizer_hash) = save_optimizer(&self.optimizer, &self.policy, meta_path, self.updates)?;
        let meta = PpoCheckpointMeta {
            label: self.label.clone(),
            config: self.config.clone(),
            obs_dim: self.policy.obs_dim(),
            action_dim: self.policy.action_dim(),
            env_steps: self.env_steps,
            updates: self.updates,
            obs_norm: self.obs_norm.clone(),
            reward_scaler: self.reward_scaler.clone(),
            weights_file: String::new(),
            weights_hash: String::new(),
            train_seconds: self.train_seconds,
            history: self.history.clone(),
            evaluations: self.evaluations.clone(),
            param_ids: Vec::new(),
            optimizer_by_place: true,
            optimizer_file,
            optimizer_hash,
        };
        save_policy(&self.policy, meta_path, meta)
    }

    /// Trains until `config.total_env_steps`, checkpointing to `checkpoint` every
    /// `checkpoint_every` updates and at the end.
    pub fn train<E: VecEnv>(
        &mut self,
        env: &mut E,
        checkpoint: Option<&Path>,
        progress: &mut dyn Progress,
    ) -> Result<TrainSummary, PpoError> {
        self.train_until(env, usize::MAX, checkpoint, progress)
    }

    /// Trains until update `stop_update` (or the run's last, if sooner), with the learning-rate
    /// schedule of the whole run, checkpointing as [`Ppo::train`] does and when it stops. Each
    /// call starts new games (the random stream forked from `env_steps`, as a resume does), so a
    /// run cut into calls at the same updates gives the same numbers.
    pub fn train_until<E: VecEnv>(
        &mut self,
        env: &mut E,
        stop_update: usize,
        checkpoint: Option<&Path>,
        progress: &mut dyn Progress,
    ) -> Result<TrainSummary, PpoError> {
        self.train_selecting(env, stop_update, checkpoint, None, progress)
    }

    /// [`Ppo::train_until`], scoring the policy every `selection.every` updates and at the last,
    /// saving each best so far to `selection.best_path`, and stopping once a score reaches
    /// `selection.target` (a resumed run that had reached it trains no more).
    pub fn train_selecting<E: VecEnv>(
        &mut self,
        env: &mut E,
        stop_update: usize,
        checkpoint: Option<&Path>,
        mut selection: Option<&mut Selection>,
        progress: &mut dyn Progress,
    ) -> Result<TrainSummary, PpoError> {
        let c = self.config.clone();
        self.check_env(env)?;
        let total_updates = c.num_updates(env.num_envs());
        let stop = total_updates.min(stop_update);
        let mut games = self.start_games(env);
        let start = Instant::now();
        let (mut rollout_seconds, mut update_seconds) = (0.0, 0.0);
        let first_steps = self.env_steps;
        let seconds_before = self.train_seconds;
        progress.begin(&self.label, total_updates);
        let at_target =
            |ppo: &Self, s: &Option<&mut Selection>| s.as_ref().is_some_and(|s| reached(&ppo.evaluations, s.target));
        while self.updates < stop && !at_target(self, &selection) {
            let rollout_start = Instant::now();
            self.collect_rollout(env, &mut games);
            rollout_seconds += rollout_start.elapsed().as_secs_f64();
            let update_start = Instant::now();
            let last = self.update_policy(&mut games, total_updates)?;
            update_seconds += update_start.elapsed().as_secs_f64();
            self.updates += 1;
            self.train_seconds = seconds_before + start.elapsed().as_secs_f64();
            self.record_update(&games, &last, first_steps, start, progress);
            if let Some(s) = selection.as_deref_mut()
                && (self.updates.is_multiple_of(s.every.max(1)) || self.updates == stop)
            {
                self.evaluate_for(s)?;
            }
            if let Some(path) = checkpoint
                && (self.updates.is_multiple_of(c.checkpoint_every.max(1))
                    || self.updates == stop
                    || at_target(self, &selection))
            {
                self.save(path)?;
            }
        }
        progress.end();
        let (mean_return, mean_length) = means(&games.recent);
        Ok(TrainSummary {
            env_steps: self.env_steps,
            updates: self.updates,
            seconds: start.elapsed().as_secs_f64(),
            rollout_seconds,
            update_seconds,
            mean_return,
            mean_length,
        })
    }

    /// Refuses an environment whose widths or game count do not fit the policy and its scaler.
    fn check_env<E: VecEnv>(&self, env: &E) -> Result<(), PpoError> {
        let (n, od, ad) = (env.num_envs(), env.obs_dim(), env.action_dim());
        if od != self.policy.obs_dim() || ad != self.policy.action_dim() {
            return Err(PpoError::Mismatch(format!(
                "env has obs {od} / action {ad}, policy {} / {}",
                self.policy.obs_dim(),
                self.policy.action_dim()
            )));
        }
        if let Some(s) = &self.reward_scaler
            && s.returns.len() != n
        {
            return Err(PpoError::Mismatch(format!("{n} games, the reward scaler has {}", s.returns.len())));
        }
        Ok(())
    }

    /// `update_epochs` passes of minibatches over the rollout just collected, at the schedule's
    /// learning rate (stopping early past `target_kl`); returns the last minibatch's numbers.
    fn update_policy(&mut self, games: &mut Games, total_updates: usize) -> Result<MinibatchStats, PpoError> {
        let c = self.config.clone();
        let weights = LossWeights {
            clip: c.clip_coef,
            clip_value: c.clip_value_loss,
            value_coef: c.value_coef,
            entropy_coef: c.entropy_coef,
        };
        let mb_size = c.minibatch_size(games.num_envs);
        let lr = c.lr_at(self.updates, total_updates);
        let critic_only = self.updates < c.critic_warmup_updates;
        let mut last = MinibatchStats::default();
        'epochs: for _ in 0..c.update_epochs {
            games.rng.shuffle(&mut games.order);
            for mb in games.order.chunks_exact(mb_size) {
                last = self.minibatch_step(&games.buffer, mb, &weights, lr, critic_only)?;
                if c.target_kl.is_some_and(|k| f64::from(last.approx_kl) > k) {
                    break 'epochs;
                }
            }
        }
        Ok(last)
    }

    /// Keeps the update's numbers in the history and reports them.
    fn record_update(
        &mut self,
        games: &Games,
        last: &MinibatchStats,
        first_steps: usize,
        start: Instant,
        progress: &mut dyn Progress,
    ) {
        let (mean_return, mean_length) = means(&games.recent);
        let finite = |v: f64| v.is_finite().then_some(v);
        self.history.push(UpdateRecord {
            update: self.updates,
            env_steps: self.env_steps,
            seconds: self.train_seconds,
            mean_return: finite(mean_return),
            mean_length: finite(mean_length),
            policy_loss: f64::from(last.policy),
            value_loss: f64::from(last.value),
            entropy: f64::from(last.entropy),
            approx_kl: f64::from(last.approx_kl),
        });
        let sps = (self.env_steps - first_steps) as f64 / start.elapsed().as_secs_f64().max(1e-9);
        progress.message(&format!(
            "steps {} return {mean_return:.1} length {mean_length:.0} ent {:.2} kl {:.4} ({sps:.0} steps/s){}",
            self.env_steps,
            last.entropy,
            last.approx_kl,
            selection::eval_status(&self.evaluations)
        ));
        progress.step(self.updates - 1, f64::from(last.total));
    }

    /// Updates the observation statistics with raw `obs` (unless frozen) and normalises it in place.
    fn observe(&mut self, obs: &mut [f32]) {
        if let Some(norm) = &mut self.obs_norm {
            if !self.config.freeze_obs_norm {
                norm.update(obs);
            }
            norm.normalize(obs, self.config.obs_clip);
        }
    }
}

fn optim_config(c: &PpoConfig) -> OptimConfig {
    OptimConfig { lr: c.lr, weight_decay: 0.0, lr_final_ratio: 1.0, grad_clip_norm: c.max_grad_norm, threads: 1 }
}

fn means(recent: &VecDeque<(f64, usize)>) -> (f64, f64) {
    if recent.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let k = recent.len() as f64;
    (recent.iter().map(|r| r.0).sum::<f64>() / k, recent.iter().map(|r| r.1 as f64).sum::<f64>() / k)
}
