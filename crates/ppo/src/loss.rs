//! The PPO objective on one minibatch: clipped surrogate, (clipped) value loss, entropy bonus.

use burn::tensor::Tensor;

/// Advantages shifted to mean 0 and scaled to std 1 (unbiased std, + 1e-8), in place.
pub fn normalize_advantages(adv: &mut [f32]) {
    let n = adv.len() as f64;
    if adv.len() < 2 {
        return;
    }
    let mean = adv.iter().map(|&a| f64::from(a)).sum::<f64>() / n;
    let var = adv.iter().map(|&a| (f64::from(a) - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let scale = 1.0 / (var.sqrt() + 1e-8);
    adv.iter_mut().for_each(|a| *a = ((f64::from(*a) - mean) * scale) as f32);
}

/// mean(max(-A r, -A clip(r, 1 - eps, 1 + eps))): the negated clipped surrogate, `[1]`.
pub fn clipped_surrogate(ratio: Tensor<1>, advantages: Tensor<1>, clip: f64) -> Tensor<1> {
    let unclipped = -advantages.clone() * ratio.clone();
    let clipped = -advantages * ratio.clamp(1.0 - clip, 1.0 + clip);
    unclipped.max_pair(clipped).mean()
}

/// 0.5 mean((v - R)^2), or with `clip` 0.5 mean(max((v - R)^2, (v_old + clip(v - v_old) - R)^2)).
pub fn value_loss(values: Tensor<1>, old_values: Tensor<1>, returns: Tensor<1>, clip: Option<f64>) -> Tensor<1> {
    let unclipped = (values.clone() - returns.clone()).square();
    let worst = match clip {
        Some(c) => {
            let clipped = old_values.clone() + (values - old_values).clamp(-c, c);
            unclipped.max_pair((clipped - returns).square())
        }
        None => unclipped,
    };
    worst.mean().mul_scalar(0.5)
}

/// The parts of one minibatch's loss (all `[1]`), for the step and for logging.
pub struct PpoLoss {
    pub total: Tensor<1>,
    pub policy: Tensor<1>,
    pub value: Tensor<1>,
    pub entropy: Tensor<1>,
    /// The "k3" estimator mean((r - 1) - ln r) of KL(old || new), detached.
    pub approx_kl: Tensor<1>,
    /// Fraction of samples whose ratio left [1 - eps, 1 + eps], detached.
    pub clip_fraction: Tensor<1>,
}

/// Inputs of [`ppo_loss`] besides the new log-probs, values and entropy.
pub struct LossTargets {
    pub old_log_probs: Tensor<1>,
    pub advantages: Tensor<1>,
    pub returns: Tensor<1>,
    pub old_values: Tensor<1>,
}

pub struct LossWeights {
    pub clip: f64,
    pub clip_value: bool,
    pub value_coef: f64,
    pub entropy_coef: f64,
}

pub fn ppo_loss(
    new_log_probs: Tensor<1>,
    values: Tensor<1>,
    entropy: Tensor<1>,
    targets: LossTargets,
    weights: &LossWeights,
) -> PpoLoss {
    let actor = actor_terms(new_log_probs, targets.old_log_probs, targets.advantages, weights);
    let value = value_loss(values, targets.old_values, targets.returns, weights.clip_value.then_some(weights.clip));
    let total = objective(actor.policy.clone(), value.clone(), entropy.clone(), weights);
    PpoLoss {
        total,
        policy: actor.policy,
        value,
        entropy,
        approx_kl: actor.approx_kl,
        clip_fraction: actor.clip_fraction,
    }
}

/// The minimised objective from its terms: policy + value_coef value - entropy_coef entropy.
pub fn objective(policy: Tensor<1>, value: Tensor<1>, entropy: Tensor<1>, weights: &LossWeights) -> Tensor<1> {
    policy + value.mul_scalar(weights.value_coef) - entropy.mul_scalar(weights.entropy_coef)
}

/// The terms of the objective that only the actor's parameters enter: the negated clipped
/// surrogate and the statistics of the ratio.
pub struct ActorTerms {
    pub policy: Tensor<1>,
    pub approx_kl: Tensor<1>,
    pub clip_fraction: Tensor<1>,
}

/// The actor's terms of [`ppo_loss`] from the new and old log-probabilities.
pub fn actor_terms(
    new_log_probs: Tensor<1>,
    old_log_probs: Tensor<1>,
    advantages: Tensor<1>,
    weights: &LossWeights,
) -> ActorTerms {
    let log_ratio = new_log_probs - old_log_probs;
    let ratio = log_ratio.clone().exp();
    let approx_kl = ((ratio.clone() - 1.0) - log_ratio).mean().detach();
    let clip_fraction = (ratio.clone() - 1.0).abs().greater_elem(weights.clip).float().mean().detach();
    ActorTerms { policy: clipped_surrogate(ratio, advantages, weights.clip), approx_kl, clip_fraction }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tsl_models::{DeviceKind, to_vec};

    fn t(v: &[f32]) -> Tensor<1> {
        Tensor::from_floats(v, &DeviceKind::Ndarray.device().unwrap())
    }

    #[test]
    fn clipped_surrogate_on_known_numbers() {
        // eps = 0.2. Per sample the term is max(-A r, -A clip(r)):
        // r=1.1, A=2:  inside,          -2.2
        // r=1.5, A=2:  clipped at 1.2,  max(-3, -2.4) = -2.4
        // r=0.5, A=2:  unclipped worse, max(-1, -1.6) = -1.0
        // r=0.5, A=-1: clipped at 0.8,  max(0.5, 0.8) = 0.8
        // r=1.5, A=-1: unclipped worse, max(1.5, 1.2) = 1.5
        let loss = to_vec(clipped_surrogate(t(&[1.1, 1.5, 0.5, 0.5, 1.5]), t(&[2.0, 2.0, 2.0, -1.0, -1.0]), 0.2))[0];
        let want = (-2.2 - 2.4 - 1.0 + 0.8 + 1.5) / 5.0;
        assert!((f64::from(loss) - want).abs() < 1e-6, "{loss} vs {want}");
    }

    #[test]
    fn value_loss_and_the_whole_objective_on_known_numbers() {
        // v=[1, 3], v_old=[0, 0], R=[2, 2], clip 0.5: clipped v=[0.5, 0.5];
        // max((1-2)^2, (0.5-2)^2) = 2.25, max((3-2)^2, (0.5-2)^2) = 2.25 -> 0.5 * 2.25.
        let v = to_vec(value_loss(t(&[1.0, 3.0]), t(&[0.0, 0.0]), t(&[2.0, 2.0]), Some(0.5)))[0];
        assert!((v - 1.125).abs() < 1e-6);
        let v = to_vec(value_loss(t(&[1.0, 3.0]), t(&[0.0, 0.0]), t(&[2.0, 2.0]), None))[0];
        assert!((v - 0.5).abs() < 1e-6);

        let targets = LossTargets {
            old_log_probs: t(&[0.0, 0.0]),
            advantages: t(&[1.0, -1.0]),
            returns: t(&[2.0, 2.0]),
            old_values: t(&[0.0, 0.0]),
        };
        let weights = LossWeights { clip: 0.2, clip_value: false, value_coef: 0.5, entropy_coef: 0.01 };
        let r = [1.1f32, 1.5f32];
        let loss = ppo_loss(t(&[r[0].ln(), r[1].ln()]), t(&[1.0, 3.0]), t(&[1.5]), targets, &weights);
        // Surrogate: (-1.1 + 1.5) / 2 = 0.2; value 0.5; total 0.2 + 0.25 - 0.015.
        assert!((to_vec(loss.policy)[0] - 0.2).abs() < 1e-6);
        assert!((to_vec(loss.total)[0] - 0.435).abs() < 1e-6);
        assert!((to_vec(loss.clip_fraction)[0] - 0.5).abs() < 1e-6);
        let kl = ((0.1 - 1.1f64.ln()) + (0.5 - 1.5f64.ln())) / 2.0;
        assert!((f64::from(to_vec(loss.approx_kl)[0]) - kl).abs() < 1e-6);
    }

    #[test]
    fn advantages_are_normalised() {
        let mut a = [1.0, 2.0, 3.0, 6.0];
        normalize_advantages(&mut a);
        let mean: f32 = a.iter().sum::<f32>() / 4.0;
        let var: f32 = a.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / 3.0;
        assert!(mean.abs() < 1e-6 && (var - 1.0).abs() < 1e-5);
        // (1 - 3) / std([1,2,3,6]) with std = sqrt(14/3).
        assert!((f64::from(a[0]) + 2.0 / (14.0f64 / 3.0).sqrt()).abs() < 1e-5);
    }
}
