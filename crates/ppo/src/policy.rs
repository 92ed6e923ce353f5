//! The Gaussian actor-critic: an actor MLP obs -> hidden -> action mean with a learned,
//! state-independent log standard deviation, and a separate critic MLP obs -> hidden -> value.
//!
//! [`Policy`] is the Burn module that trains; [`DensePolicy`] is its plain-Rust copy for
//! rollouts and evaluation (one batched forward for all games, no autodiff graph).

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor};
use tsl_models::{DenseMlp, Mlp, MlpShape, to_vec};
use tsl_rng::Rng;

/// ln(2 pi) / 2.
pub const HALF_LN_TAU: f64 = 0.918_938_533_204_672_7;

#[derive(Module, Debug)]
pub struct Policy {
    actor: Mlp,
    critic: Mlp,
    log_std: Param<Tensor<1>>,
}

impl Policy {
    /// Fresh networks (Xavier, from the device's random stream) of `actor_hidden` and
    /// `critic_hidden` widths, with every log-std `init_log_std`.
    pub fn new(
        obs_dim: usize,
        action_dim: usize,
        actor_hidden: &[usize],
        critic_hidden: &[usize],
        init_log_std: f64,
        device: &Device,
    ) -> Self {
        Self {
            actor: Mlp::new(&MlpShape::new(obs_dim, actor_hidden, action_dim), device),
            critic: Mlp::new(&MlpShape::new(obs_dim, critic_hidden, 1), device),
            log_std: Param::from_tensor(Tensor::full([action_dim], init_log_std as f32, device)),
        }
    }

    /// A policy whose actor is `actor` (e.g. a controller copied into an actor's shape), with a
    /// fresh critic of `critic_hidden` widths and every log-std `init_log_std`.
    pub fn from_actor(actor: Mlp, critic_hidden: &[usize], init_log_std: f64, device: &Device) -> Self {
        let (obs_dim, action_dim) = (actor.shape().input(), actor.shape().output());
        Self {
            critic: Mlp::new(&MlpShape::new(obs_dim, critic_hidden, 1), device),
            log_std: Param::from_tensor(Tensor::full([action_dim], init_log_std as f32, device)),
            actor,
        }
    }

    pub fn obs_dim(&self) -> usize {
        self.actor.shape().input()
    }

    pub fn action_dim(&self) -> usize {
        self.actor.shape().output()
    }

    /// Action means `[batch, action_dim]` of normalised observations `[batch, obs_dim]`.
    pub fn mean(&self, obs: Tensor<2>) -> Tensor<2> {
        self.actor.forward(obs)
    }

    /// Values `[batch]`.
    pub fn value(&self, obs: Tensor<2>) -> Tensor<1> {
        self.critic.forward(obs).squeeze_dim::<1>(1)
    }

    pub fn log_std(&self) -> Tensor<1> {
        self.log_std.val()
    }

    /// Log-probabilities `[batch]` of `actions` (unclipped samples) and the entropy `[1]`.
    pub fn evaluate(&self, obs: Tensor<2>, actions: Tensor<2>) -> (Tensor<1>, Tensor<1>) {
        let log_std = self.log_std();
        (log_prob(self.mean(obs), log_std.clone(), actions), entropy(log_std))
    }

    /// The plain-Rust copy for rollouts.
    pub fn dense(&self) -> DensePolicy {
        DensePolicy {
            actor: DenseMlp::from_mlp(&self.actor),
            critic: DenseMlp::from_mlp(&self.critic),
            log_std: to_vec(self.log_std()),
        }
    }
}

/// Sum over action dimensions of the diagonal-Gaussian log density.
pub fn log_prob(mean: Tensor<2>, log_std: Tensor<1>, actions: Tensor<2>) -> Tensor<1> {
    let log_std = log_std.unsqueeze::<2>();
    let z = (actions - mean) / log_std.clone().exp();
    let per_dim = z.square().mul_scalar(-0.5) - log_std - HALF_LN_TAU as f32;
    per_dim.sum_dim(1).squeeze_dim::<1>(1)
}

/// Entropy of the diagonal Gaussian, `[1]`: sum of (1/2 + ln(2 pi)/2 + log std).
pub fn entropy(log_std: Tensor<1>) -> Tensor<1> {
    log_std.add_scalar(0.5 + HALF_LN_TAU).sum()
}

/// The same density in plain Rust, for rollouts.
pub fn log_prob_plain(action: &[f32], mean: &[f32], log_std: &[f32]) -> f32 {
    let mut sum = 0.0f64;
    for ((&a, &m), &ls) in action.iter().zip(mean).zip(log_std) {
        let z = (f64::from(a) - f64::from(m)) / f64::from(ls).exp();
        sum += -0.5 * z * z - f64::from(ls) - HALF_LN_TAU;
    }
    sum as f32
}

/// A policy's weights as plain arrays: batched inference without Burn.
#[derive(Debug, Clone, PartialEq)]
pub struct DensePolicy {
    pub actor: DenseMlp,
    pub critic: DenseMlp,
    pub log_std: Vec<f32>,
}

impl DensePolicy {
    pub fn action_dim(&self) -> usize {
        self.log_std.len()
    }

    /// Action means of normalised observations `[batch, obs_dim]`, row-major.
    pub fn mean(&self, obs: &[f32]) -> Vec<f32> {
        self.actor.forward(obs)
    }

    pub fn values(&self, obs: &[f32]) -> Vec<f32> {
        self.critic.forward(obs)
    }

    /// Samples one action per row of `obs`: `raw` gets the Gaussian samples (what is trained
    /// on), `clipped` them clipped to [-1, 1] (what the env gets), `log_probs` the log density
    /// of `raw`, `values` the critic's values.
    pub fn sample(
        &self,
        obs: &[f32],
        rng: &mut Rng,
        raw: &mut [f32],
        clipped: &mut [f32],
        log_probs: &mut [f32],
        values: &mut [f32],
    ) {
        let dim = self.action_dim();
        let means = self.actor.forward(obs);
        let std: Vec<f32> = self.log_std.iter().map(|l| l.exp()).collect();
        for (i, mean) in means.chunks_exact(dim).enumerate() {
            let row = &mut raw[i * dim..(i + 1) * dim];
            for ((x, &m), &s) in row.iter_mut().zip(mean).zip(&std) {
                *x = m + s * rng.normal() as f32;
            }
            log_probs[i] = log_prob_plain(row, mean, &self.log_std);
            for (c, &x) in clipped[i * dim..(i + 1) * dim].iter_mut().zip(row.iter()) {
                *c = x.clamp(-1.0, 1.0);
            }
        }
        values.copy_from_slice(&self.critic.forward(obs));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tsl_models::matrix;

    #[test]
    fn log_prob_and_entropy_follow_the_gaussian_formula() {
        let device = tsl_models::DeviceKind::Ndarray.device().unwrap();
        let mean = matrix(vec![0.0, 1.0, -0.5, 2.0], 2, 2, &device);
        let log_std = Tensor::<1>::from_floats([0.0, -1.0], &device);
        let actions = matrix(vec![0.5, 1.0, -0.5, 3.0], 2, 2, &device);
        let got = to_vec(log_prob(mean, log_std.clone(), actions));
        let n = |x: f64, m: f64, ls: f64| {
            let s = ls.exp();
            -(x - m).powi(2) / (2.0 * s * s) - s.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
        };
        let want = [n(0.5, 0.0, 0.0) + n(1.0, 1.0, -1.0), n(-0.5, -0.5, 0.0) + n(3.0, 2.0, -1.0)];
        for (g, w) in got.iter().zip(want) {
            assert!((f64::from(*g) - w).abs() < 1e-5, "{g} vs {w}");
        }
        assert!(
            (f64::from(log_prob_plain(&[3.0, 0.0], &[2.0, 0.0], &[-1.0, 0.0])) - n(3.0, 2.0, -1.0) - n(0.0, 0.0, 0.0))
                .abs()
                < 1e-5
        );
        let h = to_vec(entropy(log_std))[0];
        let want_h = 2.0 * (0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln()) - 1.0;
        assert!((f64::from(h) - want_h).abs() < 1e-5);
    }

    #[test]
    fn dense_policy_matches_the_module_and_samples_around_the_mean() {
        let device = tsl_models::DeviceKind::Ndarray.device().unwrap();
        device.seed(4);
        let policy = Policy::new(3, 2, &[8, 8], &[8, 8], -0.5, &device);
        let dense = policy.dense();
        let obs = vec![0.1, -0.2, 0.3, 1.0, 0.5, -1.5];
        let burn_mean = to_vec(policy.mean(matrix(obs.clone(), 2, 3, &device)));
        let burn_value = to_vec(policy.value(matrix(obs.clone(), 2, 3, &device)));
        for (a, b) in burn_mean.iter().zip(dense.mean(&obs)) {
            assert!((a - b).abs() < 1e-5);
        }
        for (a, b) in burn_value.iter().zip(dense.values(&obs)) {
            assert!((a - b).abs() < 1e-5);
        }
        let (mut raw, mut clipped, mut lp, mut v) = (vec![0.0; 4], vec![0.0; 4], vec![0.0; 2], vec![0.0; 2]);
        dense.sample(&obs, &mut Rng::seed_from(1), &mut raw, &mut clipped, &mut lp, &mut v);
        assert_eq!(v, dense.values(&obs));
        assert!(clipped.iter().all(|c| (-1.0..=1.0).contains(c)));
        let lp_burn = to_vec(policy.evaluate(matrix(obs, 2, 3, &device), matrix(raw, 2, 2, &device)).0);
        for (a, b) in lp.iter().zip(lp_burn) {
            assert!((a - b).abs() < 1e-4, "{a} vs {b}");
        }
    }
}
