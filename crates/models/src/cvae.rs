//! The conditional VAE of the assistive controller (Sect. 4.1 and 5.2, Eq. 1-4, Fig. 5).
//!
//! The encoder reads (state, action) and gives the mean and standard deviation of the code z; the
//! decoder rebuilds the action from (z, state). At use time only the decoder is kept: a person
//! steers the arm with a low-dimensional z (Fig. 6), and the transfer trains a new decoder for a
//! different robot (Fig. 7).

use burn::module::Module;
use burn::nn::{Initializer, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::activation::tanh;
use crate::mlp::{Mlp, MlpShape};

/// Sizes of a conditional VAE: state, action and code widths and the hidden widths.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CvaeShape {
    pub state_dim: usize,
    pub action_dim: usize,
    pub latent_dim: usize,
    /// The encoder's one hidden layer (64 in the paper).
    pub encoder_hidden: usize,
    /// Hidden width of the mean and standard-deviation heads (64 each in the paper).
    pub head_hidden: usize,
    /// Hidden widths of the decoder (64, 64 in the paper).
    pub decoder_hidden: Vec<usize>,
}

impl CvaeShape {
    /// The paper's widths for a given robot and code size.
    pub fn paper(state_dim: usize, action_dim: usize, latent_dim: usize) -> Self {
        Self { state_dim, action_dim, latent_dim, encoder_hidden: 64, head_hidden: 64, decoder_hidden: vec![64, 64] }
    }

    pub fn decoder_shape(&self) -> MlpShape {
        MlpShape::new(self.latent_dim + self.state_dim, &self.decoder_hidden, self.action_dim)
    }
}

/// D(z, s) -> a: the assistive controller. Teacher and student decoders are both this type.
#[derive(Module, Debug)]
pub struct Decoder {
    net: Mlp,
}

impl Decoder {
    pub fn new(shape: &MlpShape, device: &Device) -> Self {
        Self { net: Mlp::new(shape, device) }
    }

    /// `z` is `[batch, latent]`, `state` is `[batch, state_dim]`.
    pub fn forward(&self, z: Tensor<2>, state: Tensor<2>) -> Tensor<2> {
        self.net.forward(Tensor::cat(vec![z, state], 1))
    }

    pub fn shape(&self) -> MlpShape {
        self.net.shape()
    }

    pub fn mlp(&self) -> &Mlp {
        &self.net
    }
}

/// What one forward pass of the VAE gives.
pub struct CvaeOutput {
    pub action: Tensor<2>,
    pub mean: Tensor<2>,
    pub log_std: Tensor<2>,
}

#[derive(Module, Debug)]
pub struct ConditionalVae {
    encoder: Linear,
    mean_head: Mlp,
    log_std_head: Mlp,
    decoder: Decoder,
}

impl ConditionalVae {
    pub fn new(shape: &CvaeShape, device: &Device) -> Self {
        let encoder = LinearConfig::new(shape.state_dim + shape.action_dim, shape.encoder_hidden)
            .with_initializer(Initializer::XavierUniform { gain: 1.0 })
            .init(device);
        let head = MlpShape::new(shape.encoder_hidden, &[shape.head_hidden], shape.latent_dim);
        Self {
            encoder,
            mean_head: Mlp::new(&head, device),
            log_std_head: Mlp::new(&head, device),
            decoder: Decoder::new(&shape.decoder_shape(), device),
        }
    }

    /// Encodes, samples z = mu + sigma * eps with the given `noise` (the reparametrisation trick;
    /// `noise` is `[batch, latent]` of N(0, 1)), and decodes.
    pub fn forward(&self, state: Tensor<2>, action: Tensor<2>, noise: Tensor<2>) -> CvaeOutput {
        let (mean, log_std) = self.encode(state.clone(), action);
        let z = mean.clone() + log_std.clone().exp() * noise;
        CvaeOutput { action: self.decoder.forward(z, state), mean, log_std }
    }

    /// The code's mean and log standard deviation for (state, action).
    pub fn encode(&self, state: Tensor<2>, action: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let h = tanh(self.encoder.forward(Tensor::cat(vec![state, action], 1)));
        (self.mean_head.forward(h.clone()), self.log_std_head.forward(h))
    }

    pub fn decoder(&self) -> &Decoder {
        &self.decoder
    }

    pub fn into_decoder(self) -> Decoder {
        self.decoder
    }
}

/// Eq. 1: L_VAE = L_r + alpha * L_KL, with its two parts kept for the loss curves.
pub struct VaeLoss {
    pub total: Tensor<1>,
    pub reconstruction: Tensor<1>,
    pub kl: Tensor<1>,
}

/// Eq. 4, L_r = E ||a - D(z, s)||: the mean Euclidean distance between expert and rebuilt action.
/// Eq. 3, the KL divergence of N(mu, sigma) from N(0, I), in its exact form
/// 0.5 * sum(sigma^2 + mu^2 - 1 - ln sigma^2) per sample (the paper's Eq. 3 writes sigma for the
/// variance and drops the factor 0.5), averaged over the batch.
pub fn vae_loss(out: &CvaeOutput, target_action: Tensor<2>, kl_weight: f64) -> VaeLoss {
    // The small constant keeps the gradient of the norm finite at a perfect reconstruction.
    let reconstruction = (out.action.clone() - target_action).square().sum_dim(1).add_scalar(1e-12).sqrt().mean();
    let log_var = out.log_std.clone().mul_scalar(2.0);
    let kl =
        (log_var.clone().exp() + out.mean.clone().square() - log_var).sub_scalar(1.0).sum_dim(1).mean().mul_scalar(0.5);
    let total = reconstruction.clone() + kl.clone().mul_scalar(kl_weight);
    VaeLoss { total, reconstruction, kl }
}
