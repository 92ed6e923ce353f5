//! CoachGAN (the paper's Sect. 3, Fig. 1-3), the closest prior method, as a baseline beside the
//! TSL: a teacher GAN judges an intermediate state variable (ISV), and its frozen discriminator
//! trains a student generator of a different body through the student's own differentiable map
//! to the ISV.
//!
//! Here, as in Sect. 3.2's example, the ISV is the bat-tip position at a bat contact and the
//! condition is the ball configuration c (position and velocity) when the incoming ball crossed
//! the line x = `line_x` in front of the arm (see [`isv_samples`](crate::coachgan::isv::isv_samples)).
//!
//! - Teacher pair (Fig. 1): generator G(noise, c) -> joint angles of the teacher -> FK -> tip;
//!   critic D(tip, c) -> a logit of "this tip is the expert's". Non-saturating GAN losses,
//!   `softplus(-D(real)) + softplus(D(fake))` for D and `softplus(-D(fake))` for G, one Adam step
//!   of each in turn.
//! - Student (Fig. 3): a fresh generator of the student's joints, through the student's FK, against
//!   the frozen D alone: `softplus(-D(tip, c))`. Its conditions are drawn c ~ N(0, I) in the
//!   teacher's normalised ball space: it sees neither the expert's tips nor its balls.
//! - [`Proposer`]: best of K proposals by the critic, in plain Rust, for evaluation and play.

pub mod isv;
pub mod stage;
#[cfg(test)]
mod tests;

use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use tsl_kinematics::{PlanarChain, TensorChain};
use tsl_models::{
    BatchPart, Decoder, DenseMlp, MlpShape, Parts, Progress, StepLoss, StepRecord, Trainer, fit, gather_rows, matrix,
    to_vec,
};
use tsl_rng::Rng;
use tsl_transfer::TransferError;

pub use crate::config::coachgan::{CoachGanConfig, GanTraining};

/// The normalisation of the critic's inputs, fitted on the teacher's data and kept with it: the
/// ball configuration (also the generators' condition) and the tip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IsvScale {
    pub ball_mean: [f64; 4],
    pub ball_std: [f64; 4],
    pub tip_mean: [f64; 2],
    pub tip_std: [f64; 2],
}

/// Mean and standard deviation (at least 1e-6) of each entry.
fn moments<const N: usize>(rows: &[[f64; N]]) -> ([f64; N], [f64; N]) {
    let n = rows.len().max(1) as f64;
    let mean: [f64; N] = std::array::from_fn(|i| rows.iter().map(|r| r[i]).sum::<f64>() / n);
    let std =
        std::array::from_fn(|i| (rows.iter().map(|r| (r[i] - mean[i]).powi(2)).sum::<f64>() / n).sqrt().max(1e-6));
    (mean, std)
}

impl IsvScale {
    /// Each input by its mean and spread over the expert's contacts.
    pub fn fit(samples: &[crate::coachgan::isv::IsvSample]) -> Self {
        let (ball_mean, ball_std) = moments(&samples.iter().map(|s| s.ball).collect::<Vec<_>>());
        let (tip_mean, tip_std) = moments(&samples.iter().map(|s| s.tip).collect::<Vec<_>>());
        Self { ball_mean, ball_std, tip_mean, tip_std }
    }

    pub fn ball(&self, ball: &[f64; 4]) -> [f32; 4] {
        std::array::from_fn(|i| ((ball[i] - self.ball_mean[i]) / self.ball_std[i]) as f32)
    }

    pub fn tip(&self, tip: [f64; 2]) -> [f32; 2] {
        std::array::from_fn(|i| ((tip[i] - self.tip_mean[i]) / self.tip_std[i]) as f32)
    }

    /// Tips `[batch, 2]` in metres, normalised on the device.
    fn tips(&self, tips: Tensor<2>, device: &Device) -> Tensor<2> {
        let row = |v: [f64; 2]| matrix(v.iter().map(|&x| x as f32).collect(), 1, 2, device);
        (tips - row(self.tip_mean)) / row(self.tip_std)
    }
}

/// The teacher's data: normalised ball configurations `[n, 4]`, expert tips `[n, 2]` in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct IsvData {
    pub balls: Vec<f32>,
    pub tips: Vec<f32>,
    pub scale: IsvScale,
}

impl IsvData {
    pub fn new(samples: &[crate::coachgan::isv::IsvSample]) -> Self {
        let scale = IsvScale::fit(samples);
        Self {
            balls: samples.iter().flat_map(|s| scale.ball(&s.ball)).collect(),
            tips: samples.iter().flat_map(|s| s.tip.map(|v| v as f32)).collect(),
            scale,
        }
    }

    pub fn len(&self) -> usize {
        self.tips.len() / 2
    }

    pub fn is_empty(&self) -> bool {
        self.tips.is_empty()
    }
}

/// The generator's and critic's widths for an arm of `dof` joints.
pub fn generator_shape(config: &CoachGanConfig, dof: usize) -> MlpShape {
    MlpShape::new(config.noise_dim + 4, &config.hidden, dof)
}

pub fn critic_shape(config: &CoachGanConfig) -> MlpShape {
    MlpShape::new(2 + 4, &config.hidden, 1)
}

/// The teacher's generator and critic (Fig. 1). Both are [`Decoder`]s, MLPs of a code and a
/// condition: the generator's code is its noise, the critic's the (normalised) tip it rates; the
/// condition is the ball. So they save and load as decoders do.
#[derive(Debug, Clone)]
pub struct AdversarialPair {
    pub generator: Decoder,
    pub critic: Decoder,
}

/// Names of the recorded loss parts.
pub const CRITIC_LOSS: &str = "critic";
pub const GENERATOR_LOSS: &str = "generator";

/// Tips `[batch, 2]` that `generator` proposes through `fk` for conditions `balls` `[batch, 4]`.
fn proposed_tips(generator: &Decoder, fk: &TensorChain, noise: Tensor<2>, balls: Tensor<2>) -> Tensor<2> {
    fk.effector(generator.forward(noise, balls))
}

/// The critic's logit `[batch, 1]` of tips in metres.
fn critic_logit(critic: &Decoder, scale: &IsvScale, tips: Tensor<2>, balls: Tensor<2>) -> Tensor<2> {
    let device = tips.device();
    critic.forward(scale.tips(tips, &device), balls)
}

/// The mean of softplus(x) = log(1 + e^x) = -log(sigmoid(-x)) over a `[batch, 1]` logit, written
/// max(x, 0) + log(1 + e^-|x|) so that a confident critic (|x| beyond 88) does not overflow f32.
fn mean_softplus(x: Tensor<2>) -> Tensor<1> {
    (x.clone().clamp_min(0.0) + (x.abs().neg().exp() + 1.0).log()).mean()
}

fn finite(label: &str, step: usize, what: &str, value: f64) -> Result<f64, TransferError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(tsl_models::ModelError::NonFinite { label: label.into(), step, what: what.into() }.into())
    }
}

/// Trains the teacher pair on the expert's tips: at each step the critic takes one Adam step on
/// its loss (the generator's tips detached), then the generator one on its own through the
/// critic (only the generator's gradients are applied). Two optimisers alternating is a loop of
/// its own, on [`Trainer`]: `fit` steps one model on one loss. `device` must have autodiff.
pub fn train_teacher_pair(
    chain: &PlanarChain,
    data: &IsvData,
    config: &CoachGanConfig,
    device: &Device,
    seed: u64,
    progress: &mut dyn Progress,
) -> Result<(AdversarialPair, Vec<StepRecord>), TransferError> {
    if data.is_empty() {
        return Err(TransferError::Config("the ISV data is empty: the expert made no bat contact".into()));
    }
    device.seed(seed);
    let mut generator = Decoder::new(&generator_shape(config, chain.dof()), device);
    let mut critic = Decoder::new(&critic_shape(config), device);
    let fk = TensorChain::new(chain, device);
    let (t, nd, label) = (&config.teacher, config.noise_dim, "coachgan teacher");
    let (mut critic_opt, mut generator_opt) = (Trainer::new(&t.optim), Trainer::new(&t.optim));
    let mut rng = Rng::seed_from(seed);
    let mut history = Vec::with_capacity(t.steps);
    let reach = chain.total_length();
    progress.begin(label, t.steps);
    for step in 0..t.steps {
        let idx: Vec<usize> = (0..t.batch).map(|_| rng.below(data.len())).collect();
        let balls = matrix(gather_rows(&data.balls, 4, &idx), t.batch, 4, device);
        let real = matrix(gather_rows(&data.tips, 2, &idx), t.batch, 2, device);
        let lr = t.optim.lr_at(step, t.steps);

        let noise = matrix(rng.normals_f32(t.batch * nd), t.batch, nd, device);
        let fake = proposed_tips(&generator, &fk, noise, balls.clone()).detach();
        let anywhere: Vec<f32> = (0..t.batch * 2).map(|_| rng.uniform(-reach, reach) as f32).collect();
        let anywhere = matrix(anywhere, t.batch, 2, device);
        let critic_loss = mean_softplus(-critic_logit(&critic, &data.scale, real, balls.clone()))
            + mean_softplus(critic_logit(&critic, &data.scale, fake, balls.clone()))
            + mean_softplus(critic_logit(&critic, &data.scale, anywhere, balls.clone()));
        let critic_value = finite(label, step, "loss part `critic`", scalar(&critic_loss))?;
        critic = critic_opt.step(critic, critic_loss, lr);

        let noise = matrix(rng.normals_f32(t.batch * nd), t.batch, nd, device);
        let fake = proposed_tips(&generator, &fk, noise, balls.clone());
        let generator_loss = mean_softplus(-critic_logit(&critic, &data.scale, fake, balls));
        let generator_value = finite(label, step, "loss part `generator`", scalar(&generator_loss))?;
        generator = generator_opt.step(generator, generator_loss, lr);

        let total = critic_value + generator_value;
        let mut parts = Parts::default();
        parts.push(CRITIC_LOSS, critic_value);
        parts.push(GENERATOR_LOSS, generator_value);
        history.push(StepRecord { step, loss: total, parts });
        progress.step(step, total);
    }
    progress.end();
    Ok((AdversarialPair { generator, critic }, history))
}

fn scalar(loss: &Tensor<1>) -> f64 {
    f64::from(to_vec(loss.clone().detach())[0])
}

/// Trains a fresh generator for the student `chain` against the frozen `critic` (Fig. 3).
pub fn train_student_generator(
    chain: &PlanarChain,
    critic: &Decoder,
    scale: &IsvScale,
    config: &CoachGanConfig,
    device: &Device,
    seed: u64,
    progress: &mut dyn Progress,
) -> Result<(Decoder, Vec<StepRecord>), TransferError> {
    device.seed(seed);
    let generator = Decoder::new(&generator_shape(config, chain.dof()), device);
    // The critic's gradients are computed but never applied: `fit` steps the generator alone.
    let judge = critic.clone();
    let fk = TensorChain::new(chain, device);
    let (s, nd) = (&config.student, config.noise_dim);
    let mut rng = Rng::seed_from(seed);
    let prepare = |_step: usize| rng.normals_f32(s.batch * (nd + 4));
    let loss = |generator: &Decoder, draws: &Vec<f32>, part: BatchPart| {
        let rows = part.rows(s.batch);
        let w = nd + 4;
        let draws = matrix(draws[rows.start * w..rows.end * w].to_vec(), rows.len(), w, device);
        let (noise, balls) = (draws.clone().slice([0..rows.len(), 0..nd]), draws.slice([0..rows.len(), nd..w]));
        let tips = proposed_tips(generator, &fk, noise, balls.clone());
        let total = mean_softplus(-critic_logit(&judge, scale, tips, balls));
        StepLoss { total: total.clone(), parts: vec![(GENERATOR_LOSS, total)] }
    };
    let label = format!("coachgan student {}R", chain.dof());
    Ok(fit(generator, s.steps, &s.optim, &label, prepare, loss, progress)?)
}

/// One ball's best proposal.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposal {
    pub q: Vec<f64>,
    pub tip: [f64; 2],
    /// The critic's probability that the tip is the expert's.
    pub score: f64,
    /// Every proposed tip, the best among them.
    pub tips: Vec<[f64; 2]>,
}

/// A generator and the critic that rates its proposals, in plain Rust.
#[derive(Debug, Clone)]
pub struct Proposer {
    pub generator: DenseMlp,
    pub critic: DenseMlp,
    pub chain: PlanarChain,
    pub scale: IsvScale,
    pub noise_dim: usize,
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

impl Proposer {
    /// The critic's probability that `tip` is the expert's for `ball`.
    pub fn score(&self, tip: [f64; 2], ball: &[f64; 4]) -> f64 {
        let (t, c) = (self.scale.tip(tip), self.scale.ball(ball));
        let input = [t[0], t[1], c[0], c[1], c[2], c[3]];
        sigmoid(f64::from(self.critic.forward(&input)[0]))
    }

    /// `k` proposals for `ball` (noise from `rng`), the best by the critic.
    pub fn propose(&self, ball: &[f64; 4], k: usize, rng: &mut Rng) -> Proposal {
        let c = self.scale.ball(ball);
        let nd = self.noise_dim;
        let mut input = Vec::with_capacity(k * (nd + 4));
        for _ in 0..k {
            input.extend(rng.normals_f32(nd));
            input.extend(c);
        }
        let joints = self.generator.forward(&input);
        let n = self.chain.dof();
        let qs: Vec<Vec<f64>> = joints.chunks_exact(n).map(|q| q.iter().map(|&v| f64::from(v)).collect()).collect();
        let tips: Vec<[f64; 2]> = qs.iter().map(|q| self.chain.effector(q)).collect();
        let scores: Vec<f64> = tips.iter().map(|t| self.score(*t, ball)).collect();
        let best = (0..k).max_by(|&a, &b| scores[a].total_cmp(&scores[b])).expect("k >= 1");
        Proposal { q: qs[best].clone(), tip: tips[best], score: scores[best], tips }
    }
}
