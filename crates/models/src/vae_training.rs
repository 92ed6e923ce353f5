//! Training a conditional VAE on (state, action) pairs (Eq. 1-4): the teacher, and a robot's own
//! "direct" VAE that the paper's Sect. 6.3 compares the transfer with. Runs in [`fit`].

use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use tsl_rng::Rng;

use crate::ModelError;
use crate::batch_parts::BatchPart;
use crate::cvae::{ConditionalVae, CvaeOutput, CvaeShape, Decoder, VaeLoss, vae_loss};
use crate::step_loss::StepLoss;
use crate::tensors::{gather_rows, matrix};
use crate::train::{OptimConfig, Progress, StepRecord, fit};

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

/// How a VAE is fitted: its settings, the device (with autodiff), the seed of its weights and
/// batches, and the label of its progress bar and errors.
#[derive(Debug, Clone, Copy)]
pub struct VaeFit<'a> {
    pub config: &'a VaeTrainingConfig,
    pub device: &'a Device,
    pub seed: u64,
    pub label: &'a str,
}

/// Trains a fresh VAE of `shape` on `data`. The batch is capped at the dataset size; each epoch
/// visits every full batch of a fresh shuffle once.
pub fn train_vae(
    data: &PairData,
    shape: &CvaeShape,
    fit: VaeFit<'_>,
    progress: &mut dyn Progress,
) -> Result<(ConditionalVae, EpochLosses), ModelError> {
    let model = crate::seeded(fit.device, fit.seed, |device| ConditionalVae::new(shape, device));
    let step = |vae: &ConditionalVae, s: Tensor<2>, a: Tensor<2>, _rows: &[usize], noise: Tensor<2>| {
        let out = vae.forward(s, a.clone(), noise);
        vae_loss(&out, a, fit.config.kl_weight)
    };
    fit_pairs(model, data, shape.latent_dim, fit, step, progress)
}

/// A decoder whose code is given rather than inferred (a supervised latent): row `i` of `data`
/// comes with its code `codes[i]` (`[len, latent]`, e.g. a shot's standardised impact height)
///, and the decoder learns D(z, s) -> a with z = code + `code_std` * eps, eps ~ N(0, I)
/// (the smoothing noise makes nearby codes mean nearby behaviour). The loss is Eq. 1 with the
/// fixed posterior N(code, code_std^2): its KL term does not depend on the weights and is kept for
/// the loss curves only. `shape` gives the decoder's widths (its encoder widths are unused).
pub fn train_labelled_decoder(
    data: &PairData,
    (codes, code_std): (&[f32], f64),
    shape: &CvaeShape,
    fit: VaeFit<'_>,
    progress: &mut dyn Progress,
) -> Result<(Decoder, EpochLosses), ModelError> {
    let (latent, label, device) = (shape.latent_dim, fit.label, fit.device);
    if codes.len() != data.len() * latent {
        return Err(ModelError::Tensor(format!(
            "{label}: {} codes for {} rows of a {latent}-D code",
            codes.len(),
            data.len()
        )));
    }
    if !(code_std > 0.0 && code_std.is_finite()) {
        return Err(ModelError::Tensor(format!("{label}: the code noise must be > 0, got {code_std}")));
    }
    let model = crate::seeded(device, fit.seed, |device| Decoder::new(&shape.decoder_shape(), device));
    let log_std = code_std.ln();
    let step = |decoder: &Decoder, s: Tensor<2>, a: Tensor<2>, rows: &[usize], noise: Tensor<2>| {
        let mean = matrix(gather_rows(codes, latent, rows), rows.len(), latent, device);
        let z = mean.clone() + noise.mul_scalar(code_std);
        let out = CvaeOutput { action: decoder.forward(z, s), log_std: mean.zeros_like().add_scalar(log_std), mean };
        vae_loss(&out, a, fit.config.kl_weight)
    };
    fit_pairs(model, data, latent, fit, step, progress)
}

/// The one loop over (state, action) batches both VAE trainings run in [`fit`]: `step` gives the
/// loss of a batch (its states, actions, row indices and N(0, I) noise for the code).
fn fit_pairs<M: burn::module::Module + Sync>(
    model: M,
    data: &PairData,
    latent: usize,
    run: VaeFit<'_>,
    step: impl Fn(&M, Tensor<2>, Tensor<2>, &[usize], Tensor<2>) -> VaeLoss + Sync,
    progress: &mut dyn Progress,
) -> Result<(M, EpochLosses), ModelError> {
    let VaeFit { config, device, seed, label } = run;
    let n = data.len();
    let batch = config.batch.min(n).max(1);
    let per_epoch = (n / batch).max(1);
    let steps = config.epochs * per_epoch;
    let mut rng = Rng::seed_from(seed);
    let mut order: Vec<usize> = (0..n).collect();
    // The step's rows and code noise are drawn here, in order; a part of the batch takes its rows.
    let prepare = |i: usize| {
        let k = i % per_epoch;
        if k == 0 {
            rng.shuffle(&mut order);
        }
        (order[k * batch..(k + 1) * batch].to_vec(), rng.normals_f32(batch * latent))
    };
    let loss = |model: &M, (rows, noise): &(Vec<usize>, Vec<f32>), part: BatchPart| {
        let range = part.rows(rows.len());
        let (rows, size) = (&rows[range.clone()], range.len());
        let (s, a) = data.gather(rows, device);
        let noise = matrix(noise[range.start * latent..range.end * latent].to_vec(), size, latent, device);
        let loss = step(model, s, a, rows, noise);
        StepLoss { total: loss.total, parts: vec![("reconstruction", loss.reconstruction), ("kl", loss.kl)] }
    };
    let (model, history) = fit(model, steps, &config.optim, label, prepare, loss, progress)?;
    Ok((model, epoch_means(&history, per_epoch)))
}

fn epoch_means(history: &[StepRecord], per_epoch: usize) -> EpochLosses {
    let mean_of = |part: &str| {
        history.chunks(per_epoch).map(|c| c.iter().map(|r| r.part(part)).sum::<f64>() / c.len() as f64).collect()
    };
    EpochLosses { reconstruction: mean_of("reconstruction"), kl: mean_of("kl") }
}
