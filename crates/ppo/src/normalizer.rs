//! Running statistics: observation normalisation (saved with the policy: the policy only works
//! on normalised inputs) and reward scaling by the spread of the discounted return.

use serde::{Deserialize, Serialize};

/// Running mean and (population) variance per feature, merged batch by batch (Chan et al.), as
/// gym's `RunningMeanStd`: the count starts at 1e-4 with mean 0 and variance 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningNorm {
    pub mean: Vec<f64>,
    pub var: Vec<f64>,
    pub count: f64,
}

const EPS: f64 = 1e-8;

impl RunningNorm {
    pub fn new(dim: usize) -> Self {
        Self { mean: vec![0.0; dim], var: vec![1.0; dim], count: 1e-4 }
    }

    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Folds in the rows of a row-major `[_, dim]` batch.
    pub fn update(&mut self, rows: &[f32]) {
        let dim = self.dim();
        let n = rows.len() / dim;
        if n == 0 {
            return;
        }
        let nf = n as f64;
        let total = self.count + nf;
        for j in 0..dim {
            let column = rows.iter().skip(j).step_by(dim).map(|&x| f64::from(x));
            let mean = column.clone().sum::<f64>() / nf;
            let var = column.map(|x| (x - mean).powi(2)).sum::<f64>() / nf;
            let delta = mean - self.mean[j];
            let m2 = self.var[j] * self.count + var * nf + delta * delta * self.count * nf / total;
            self.mean[j] += delta * nf / total;
            self.var[j] = m2 / total;
        }
        self.count = total;
    }

    /// The divisor of each feature, `sqrt(var + 1e-8)`.
    pub fn scales(&self) -> Vec<f64> {
        self.var.iter().map(|v| (v + EPS).sqrt()).collect()
    }

    /// `(x - mean) / sqrt(var + 1e-8)`, clipped to +-`clip`, written over `rows`.
    pub fn normalize(&self, rows: &mut [f32], clip: f64) {
        let scales = self.scales();
        for row in rows.chunks_exact_mut(self.dim()) {
            for (j, x) in row.iter_mut().enumerate() {
                *x = ((f64::from(*x) - self.mean[j]) / scales[j]).clamp(-clip, clip) as f32;
            }
        }
    }
}

/// gym's `NormalizeReward`: rewards divided by the running std of each game's discounted return.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RewardScaler {
    pub returns: Vec<f64>,
    pub stats: RunningNorm,
}

impl RewardScaler {
    pub fn new(num_envs: usize) -> Self {
        Self { returns: vec![0.0; num_envs], stats: RunningNorm::new(1) }
    }

    /// Scales `rewards` in place; `done[i]` ends game i's return after this reward.
    pub fn scale(&mut self, rewards: &mut [f32], done: impl Fn(usize) -> bool, gamma: f64, clip: f64) {
        let returns: Vec<f32> = rewards
            .iter()
            .zip(&mut self.returns)
            .map(|(&r, ret)| {
                *ret = *ret * gamma + f64::from(r);
                *ret as f32
            })
            .collect();
        self.stats.update(&returns);
        let std = (self.stats.var[0] + EPS).sqrt();
        for (i, r) in rewards.iter_mut().enumerate() {
            *r = (f64::from(*r) / std).clamp(-clip, clip) as f32;
            if done(i) {
                self.returns[i] = 0.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_statistics_match_a_direct_computation() {
        let data: Vec<f32> = (0..60).map(|i| ((i * 37 % 23) as f32) * 0.3 - 2.0 + (i % 3) as f32).collect();
        let mut norm = RunningNorm::new(3);
        // Batches of uneven size.
        norm.update(&data[..9]);
        norm.update(&data[9..36]);
        norm.update(&data[36..]);
        // The prior (mean 0, var 1, count 1e-4) weighs nearly nothing.
        for j in 0..3 {
            let col: Vec<f64> = data.iter().skip(j).step_by(3).map(|&x| f64::from(x)).collect();
            let mean = col.iter().sum::<f64>() / 20.0;
            let var = col.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 20.0;
            assert!((norm.mean[j] - mean).abs() < 1e-4, "mean {j}: {} vs {mean}", norm.mean[j]);
            assert!((norm.var[j] - var).abs() < 1e-3, "var {j}: {} vs {var}", norm.var[j]);
        }
        assert!((norm.count - 20.0).abs() < 1e-3);
        let mut row = data[..3].to_vec();
        norm.normalize(&mut row, 10.0);
        let expect = (f64::from(data[0]) - norm.mean[0]) / (norm.var[0] + 1e-8).sqrt();
        assert!((f64::from(row[0]) - expect).abs() < 1e-5);
        let mut far = vec![1e6, 0.0, 0.0];
        norm.normalize(&mut far, 5.0);
        assert_eq!(far[0], 5.0);
    }

    #[test]
    fn reward_scaler_divides_by_the_return_spread_and_resets_at_ends() {
        let mut s = RewardScaler::new(2);
        let mut r = vec![1.0, -1.0];
        s.scale(&mut r, |i| i == 1, 0.5, 10.0);
        assert_eq!(s.returns, vec![1.0, 0.0]);
        let std = (s.stats.var[0] + 1e-8).sqrt();
        assert!((f64::from(r[0]) - 1.0 / std).abs() < 1e-5);
    }
}
