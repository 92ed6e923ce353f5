//! The one training loop of the project: teacher VAE, direct VAE and TSL student all run here.
//!
//! The caller supplies the batch of step `i` and the loss of (a part of) it for the current
//! model; the loop does backward (on one thread, or on one per part of the batch),
//! the Adam step (with L2 weight decay, as the paper's Adam), the learning-rate schedule, NaN
//! detection and progress reporting. Plain on purpose: forward, loss, `backward()`,
//! `GradientsParams::from_grads`, `optimizer.step`.
//!
//! The step itself lives in [`Trainer`], which owns the Adam state so that callers with their
//! own loop (PPO, many updates over changing data) keep the moments across updates; [`fit`]
//! runs on a `Trainer` too, so there is one step implementation. [`Trainer::state_bytes`] and
//! [`Trainer::load_state`] carry that state through a checkpoint (with the model's parameter ids,
//! see [`param_ids`](crate::param_ids)).

use burn::module::Module;
use burn::optim::decay::WeightDecayConfig;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Bytes, Tensor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize, Serializer};

use crate::ModelError;
use crate::batch_parts::{BatchPart, batch_gradients};
use crate::grad_clip::clip_global_norm;
use crate::step_loss::{StepLoss, StepValues};

/// Optimiser settings shared by every trainer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimConfig {
    /// Adam learning rate (5e-3 in the paper).
    pub lr: f64,
    /// L2 weight decay added to the gradient (1e-3 in the paper).
    #[serde(default)]
    pub weight_decay: f64,
    /// Cosine decay of the learning rate down to `lr * lr_final_ratio` over the run;
    /// 1.0 keeps it constant.
    #[serde(default = "one")]
    pub lr_final_ratio: f64,
    /// Clip the gradient to this L2 norm taken globally over all parameters together, like
    /// PyTorch's `clip_grad_norm_`: when the norm exceeds it, every gradient is scaled by
    /// `max / (norm + 1e-6)` (see [`clip_global_norm`](crate::clip_global_norm)); `None` does not clip.
    #[serde(default)]
    pub grad_clip_norm: Option<f64>,
    /// Threads one step of [`fit`] runs on: the batch in that many parts, each on its own
    /// autodiff graph (see `batch_parts.rs`). 1 (the default) is one pass over the whole batch,
    /// bit for bit as before the option existed.
    #[serde(default = "one_thread")]
    pub threads: usize,
}

fn one() -> f64 {
    1.0
}

fn one_thread() -> usize {
    1
}

impl Default for OptimConfig {
    /// Adam at 1e-3, no weight decay, a constant learning rate, no clipping, one thread.
    fn default() -> Self {
        Self { lr: 1e-3, weight_decay: 0.0, lr_final_ratio: 1.0, grad_clip_norm: None, threads: 1 }
    }
}

impl OptimConfig {
    pub fn lr_at(&self, step: usize, steps: usize) -> f64 {
        let t = if steps > 1 { step as f64 / (steps - 1) as f64 } else { 1.0 };
        let cosine = 0.5 * (1.0 + (std::f64::consts::PI * t).cos());
        self.lr * (self.lr_final_ratio + (1.0 - self.lr_final_ratio) * cosine)
    }
}

/// Receives the loop's progress; the CLI shows it as a progress bar.
pub trait Progress {
    fn begin(&mut self, label: &str, total: usize);
    /// Called after every step with the step's loss.
    fn step(&mut self, step: usize, loss: f64);
    fn end(&mut self);
    /// A line of status (e.g. PPO's mean return), shown next to the bar; ignored by default.
    fn message(&mut self, _message: &str) {}
}

/// A [`Progress`] that shows nothing (tests, benchmarks).
pub struct Silent;

impl Progress for Silent {
    fn begin(&mut self, _: &str, _: usize) {}
    fn step(&mut self, _: usize, _: f64) {}
    fn end(&mut self) {}
}

/// A [`Progress`] that prints each label and message on stdout (tests whose numbers are read with
/// `--nocapture`).
pub struct Printed;

impl Progress for Printed {
    fn begin(&mut self, label: &str, total: usize) {
        println!("{label}: {total} updates");
    }
    fn step(&mut self, _: usize, _: f64) {}
    fn message(&mut self, message: &str) {
        println!("{message}");
    }
    fn end(&mut self) {}
}

/// A [`Progress`] that records when each step ends (benchmarks: `tsl bench`).
#[derive(Debug, Default)]
pub struct StepClock {
    ends: Vec<std::time::Instant>,
}

impl StepClock {
    /// The durations (ms) of the steps after the first `warmup`.
    pub fn step_ms(&self, warmup: usize) -> Vec<f64> {
        self.ends.windows(2).skip(warmup).map(|w| (w[1] - w[0]).as_secs_f64() * 1e3).collect()
    }
}

impl Progress for StepClock {
    fn begin(&mut self, _: &str, _: usize) {
        self.ends.push(std::time::Instant::now());
    }
    fn step(&mut self, _: usize, _: f64) {
        self.ends.push(std::time::Instant::now());
    }
    fn end(&mut self) {}
}

/// Values of one step, read back from the device.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepRecord {
    pub step: usize,
    pub loss: f64,
    pub parts: Parts,
}

impl StepRecord {
    /// The value of the part `name`.
    ///
    /// # Panics
    /// When the loss gave no part of that name: the names are constants of the loss that made
    /// the record, so asking for another is a programming error.
    pub fn part(&self, name: &str) -> f64 {
        self.parts.get(name).unwrap_or_else(|| {
            panic!("no loss part `{name}` in this record (it has {:?})", self.parts.names().collect::<Vec<_>>())
        })
    }
}

/// Named values in the order the loss gave them; serialised as a map in that order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Parts(Vec<(&'static str, f64)>);

impl Parts {
    /// Appends the part `name` (loops of their own, e.g. two alternating optimisers, record here).
    pub fn push(&mut self, name: &'static str, value: f64) {
        self.0.push((name, value));
    }

    pub fn get(&self, name: &str) -> Option<f64> {
        self.0.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
    }

    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.0.iter().map(|(n, _)| *n)
    }

    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.0.iter().copied()
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl Serialize for Parts {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, value) in &self.0 {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

/// Adam with its moments kept across steps: one optimiser step `(model, loss) -> model`.
pub struct Trainer {
    optimizer: ModuleOptimizer,
    grad_clip_norm: Option<f64>,
    last_grad_norm: Option<f64>,
}

impl Trainer {
    /// Adam with `optim`'s weight decay and global gradient clipping (its `lr` is passed per step).
    pub fn new(optim: &OptimConfig) -> Self {
        let optimizer = AdamConfig::new()
            .with_weight_decay((optim.weight_decay > 0.0).then(|| WeightDecayConfig::new(optim.weight_decay as f32)))
            .init();
        Self { optimizer, grad_clip_norm: optim.grad_clip_norm, last_grad_norm: None }
    }

    /// Back-propagates `loss` (a scalar of `model`'s graph), clips the gradient by its global
    /// norm if configured, and takes one Adam step with `lr` (weight decay is added after clipping).
    pub fn step<M: Module>(&mut self, model: M, loss: Tensor<1>, lr: f64) -> M {
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        self.step_gradients(model, grads, lr)
    }

    /// [`step`](Self::step) from gradients already taken.
    pub fn step_gradients<M: Module>(&mut self, model: M, mut grads: GradientsParams, lr: f64) -> M {
        if let Some(max_norm) = self.grad_clip_norm {
            let (clipped, norm) = clip_global_norm(&model, grads, max_norm);
            grads = clipped;
            self.last_grad_norm = Some(norm);
        }
        self.optimizer.step(lr, model, grads)
    }

    /// The global gradient norm before clipping at the last step; `None` before the first step or
    /// without `grad_clip_norm` (the norm is only computed when clipping, as it costs a read-back).
    pub fn last_grad_norm(&self) -> Option<f64> {
        self.last_grad_norm
    }

    /// Adam's state (both moments and the step count of every parameter that has stepped) as
    /// burnpack bytes. It is keyed by parameter id: save the model's
    /// [`param_ids`](crate::param_ids) with it.
    pub fn state_bytes(&self) -> Result<Vec<u8>, ModelError> {
        let bytes = self
            .optimizer
            .into_bytes()
            .map_err(|e| ModelError::Tensor(format!("cannot encode the optimiser state: {e}")))?;
        Ok(bytes.to_vec())
    }

    /// [`state_bytes`](Self::state_bytes) with the parameters named by their place among `ids`
    /// (the model's [`param_ids`](crate::param_ids), in visit order) and the entries in name
    /// order: the same state gives the same bytes in every process.
    pub fn state_bytes_by_place(&self, ids: &[u64]) -> Result<Vec<u8>, ModelError> {
        crate::optimizer_state::by_place(self.state_bytes()?, ids)
    }

    /// Loads a state from [`state_bytes_by_place`](Self::state_bytes_by_place) for a model whose
    /// parameter ids are `ids` (in visit order; a freshly built model's will do).
    pub fn load_state_by_place(&mut self, bytes: Vec<u8>, ids: &[u64]) -> Result<(), ModelError> {
        self.load_state(crate::optimizer_state::by_id(bytes, ids)?)
    }

    /// Replaces Adam's state by one from [`state_bytes`](Self::state_bytes). It applies to the
    /// parameters with the saved ids, so give the model its saved ids first
    /// ([`with_param_ids`](crate::with_param_ids)); the settings (weight decay, clipping) stay this
    /// trainer's. On error the state is unchanged.
    pub fn load_state(&mut self, bytes: Vec<u8>) -> Result<(), ModelError> {
        self.optimizer = self
            .optimizer
            .clone()
            .from_bytes(Bytes::from_bytes_vec(bytes))
            .map_err(|e| ModelError::Tensor(format!("cannot decode the optimiser state: {e}")))?;
        Ok(())
    }
}

/// Trains `model` for `steps` steps. At each step `prepare(step)` makes the step's batch (its
/// random draws happen here, once per step, in order), and `loss(model, batch, part)` gives the
/// loss of the rows `part` covers: the whole batch with `optim.threads = 1`, else one of
/// `threads` parts, each on its own thread and autodiff graph (`batch_parts.rs`). `label` names
/// the run in progress output and in the error when a loss goes NaN or infinite, which stops
/// training at once.
pub fn fit<M, B, P, L>(
    model: M,
    steps: usize,
    optim: &OptimConfig,
    label: &str,
    prepare: P,
    loss: L,
    progress: &mut dyn Progress,
) -> Result<(M, Vec<StepRecord>), ModelError>
where
    M: Module + Sync,
    B: Sync,
    P: FnMut(usize) -> B,
    L: Fn(&M, &B, BatchPart) -> StepLoss + Sync,
{
    let gradients = |model: &M, batch: &B| batch_gradients(model, batch, &loss, optim.threads);
    fit_with_gradients(model, steps, optim, label, prepare, gradients, progress)
}

/// [`fit`] with the step's loss values and gradients from `gradients(model, batch)` instead of
/// Burn's autodiff of a loss: for losses whose gradient is written by hand (see
/// [`DenseMlp::backward`](crate::DenseMlp::backward)). The rest of the loop (Adam, schedule, NaN
/// stop, progress) is the same.
pub fn fit_with_gradients<M, B, P, G>(
    mut model: M,
    steps: usize,
    optim: &OptimConfig,
    label: &str,
    mut prepare: P,
    gradients: G,
    progress: &mut dyn Progress,
) -> Result<(M, Vec<StepRecord>), ModelError>
where
    M: Module,
    P: FnMut(usize) -> B,
    G: Fn(&M, &B) -> Result<(StepValues, GradientsParams), ModelError>,
{
    let mut trainer = Trainer::new(optim);
    let mut history = Vec::with_capacity(steps);
    progress.begin(label, steps);
    for step in 0..steps {
        let batch = prepare(step);
        let (values, grads) = gradients(&model, &batch)?;
        let parts = Parts(values.parts);
        let bad_part = parts.iter().find(|(_, v)| !v.is_finite());
        if !values.total.is_finite() || bad_part.is_some() {
            progress.end();
            let what = match bad_part {
                Some((name, _)) if values.total.is_finite() => format!("loss part `{name}`"),
                _ => "loss".to_string(),
            };
            return Err(ModelError::NonFinite { label: label.to_string(), step, what });
        }
        model = trainer.step_gradients(model, grads, optim.lr_at(step, steps));
        history.push(StepRecord { step, loss: values.total, parts });
        progress.step(step, values.total);
    }
    progress.end();
    Ok((model, history))
}
