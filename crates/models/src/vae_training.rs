//! Training a conditional VAE on (state, action) pairs (Eq. 1-4): the teacher, and a robot's own
//! "direct" VAE that the paper's Sect. 6.3 compares the transfer with. Runs in [`fit`].

use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use tsl_rng::Rng;

use crate::ModelError;
use crate::cvae::{ConditionalVae, CvaeShape, vae_loss};
use crate::tensors::{gather_rows, matrix};
use crate::train::{OptimConfig, Progress, StepLoss, StepRecord, fit};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VaeTrainingConfig {
    pub epochs: usize,
    /// Mini-batch size (4096 in the paper).
    pub batch: usize,
    /// alpha of Eq. 1.
    pub kl_weight: f64,
    pub latent_dim: usize,
    pub optim: OptimConfig,
}

/// Mean reconstruction and KL loss of each epoch (Fig. 9, left).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochLosses {
    pub reconstruction: Vec<f64>,
    pub kl: Vec<f64>,
}

/// Row-major (state, action) pairs to learn from.
pub struct PairData<'a> {
    pub states: &'a [f32],
    pub actions: &'a [f32],
    pub state_dim: usize,
    pub action_dim: usize,
}

impl PairData<'_> {
    pub fn len(&self) -> usize {
        self.states.len() / self.state_dim
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The (state, action) rows `rows` as tensors.
    pub fn gather(&self, rows: &[usize], device: &Device) -> (Tensor<2>, Tensor<2>) {
        (
            matrix(gather_rows(self.states, self.state_dim, rows), rows.len(), self.state_dim, device),
            matrix(gather_rows(self.actions, self.action_dim, rows), rows.len(), self.action_dim, device),
        )
    }
}

/// Trains a fresh VAE of `shape` on `data`; `device` must have autodiff. The batch is capped at
/// the dataset size; each epoch visits every full batch of a fresh shuffle once.
pub fn train_vae(
    data: &PairData,
    shape: &CvaeShape,
    config: &VaeTrainingConfig,
    device: &Device,
    seed: u64,
    label: &str,
    progress: &mut dyn Progress,
) -> Result<(ConditionalVae, EpochLosses), ModelError> {
    let n = data.len();
    let batch = config.batch.min(n).max(1);
    let per_epoch = (n / batch).max(1);
    let steps = config.epochs * per_epoch;
    let mut rng = Rng::seed_from(seed);
    device.seed(seed);
    let model = ConditionalVae::new(shape, device);
    let mut order: Vec<usize> = (0..n).collect();
    let loss_at = |vae: &ConditionalVae, step: usize| {
        let k = step % per_epoch;
        if k == 0 {
            rng.shuffle(&mut order);
        }
        let (s, a) = data.gather(&order[k * batch..(k + 1) * batch], device);
        let noise = matrix(rng.normals_f32(batch * shape.latent_dim), batch, shape.latent_dim, device);
        let out = vae.forward(s, a.clone(), noise);
        let loss = vae_loss(&out, a, config.kl_weight);
        StepLoss { total: loss.total, parts: vec![("reconstruction", loss.reconstruction), ("kl", loss.kl)] }
    };
    let (model, history) = fit(model, steps, &config.optim, label, loss_at, progress)?;
    Ok((model, epoch_means(&history, per_epoch)))
}

fn epoch_means(history: &[StepRecord], per_epoch: usize) -> EpochLosses {
    let mean_of = |part: &str| {
        history.chunks(per_epoch).map(|c| c.iter().map(|r| r.part(part)).sum::<f64>() / c.len() as f64).collect()
    };
    EpochLosses { reconstruction: mean_of("reconstruction"), kl: mean_of("kl") }
}
