//! The conditional VAEs of an arm task (Eq. 1-4): the teacher's on its IK expert's dataset
//! (Sect. 4.1), and for the comparison of Sect. 6.3 a student arm's own ("direct"); the
//! student's checkpoint, saved and loaded with the decoders its evaluation compares it to.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::module::Module;
use tsl_envs::Dataset;
use tsl_models::{
    Architecture, CheckpointMeta, ConditionalVae, CvaeShape, Decoder, DenseMlp, Expectation, MlpShape, PairData,
    VaeFit, load_decoder, save_checkpoint, to_vec, train_vae,
};
use tsl_pipeline::{Context, require, seconds};

use crate::records::VaeRecord;
use crate::settings::{ArmBody, ArmSettings};

/// Trains a VAE on `data` for `arm`, saves it at `path`, and returns its record.
fn fit_vae<C: ArmSettings>(
    ctx: &Context<C>,
    arm: &impl ArmBody,
    data: &Dataset,
    path: &Path,
    trained_by: &str,
) -> Result<VaeRecord> {
    let cfg = ctx.settings();
    let training = cfg.teacher_training().clone();
    let start = Instant::now();
    let device = ctx.device()?.autodiff();
    let n = arm.dof();
    let shape = CvaeShape::paper(n, n, training.latent_dim);
    let pairs = PairData { states: &data.states, actions: &data.actions, state_dim: n, action_dim: n };
    let label = format!("{trained_by} {}", arm.name());
    let seed = ctx.seed_for(&label);
    let (vae, epochs) = train_vae(
        &pairs,
        &shape,
        VaeFit { config: &training, device: &device, seed, label: &label },
        &mut ctx.bars.clone(),
    )?;
    let seconds = seconds(start);
    let meta = CheckpointMeta {
        task: cfg.task().to_string(),
        robot: arm.name().to_string(),
        links: arm.body(),
        latent_dim: training.latent_dim,
        architecture: Architecture::Cvae(shape),
        config_hash: ctx.config.hash.clone(),
        trained_by: trained_by.to_string(),
        weights_file: String::new(),
        weights_hash: String::new(),
    };
    let vae = vae.valid();
    save_checkpoint(&vae, path, meta)?;
    let latent_means = if cfg.records_latent_means() {
        latent_means(&vae, &pairs, training.batch, seed, &ctx.device()?)
    } else {
        Vec::new()
    };
    Ok(VaeRecord {
        robot: arm.name().to_string(),
        seconds,
        expert_seconds: 0.0,
        final_reconstruction_loss: *epochs.reconstruction.last().unwrap_or(&f64::NAN),
        final_kl: *epochs.kl.last().unwrap_or(&f64::NAN),
        epochs,
        latent_means,
    })
}

/// The encoder's means on a random batch of `data` (its rows drawn from `seed`).
fn latent_means(
    vae: &ConditionalVae,
    data: &PairData,
    batch: usize,
    seed: u64,
    device: &burn::tensor::Device,
) -> Vec<Vec<f32>> {
    let mut rng = tsl_rng::Rng::seed_from(seed ^ 1);
    let rows: Vec<usize> = (0..batch.min(data.len())).map(|_| rng.below(data.len())).collect();
    let (s, a) = data.gather(&rows, device);
    let (mean, _) = vae.encode(s, a);
    let latent = mean.dims()[1];
    to_vec(mean).chunks(latent).map(<[f32]>::to_vec).collect()
}

/// `tsl train-teacher`: the teacher VAE of `arm` on the expert dataset `tsl gen-expert` wrote;
/// the record is saved as `teacher`.
pub fn train_teacher<C: ArmSettings>(ctx: &Context<C>, arm: &impl ArmBody) -> Result<VaeRecord> {
    let data =
        Dataset::load(&ctx.dir.dataset(arm.name()), arm.name(), &arm.body()).context("run `tsl gen-expert` first")?;
    let record = fit_vae(ctx, arm, &data, &ctx.dir.teacher(), "teacher")?;
    ctx.save_record("teacher", &record)?;
    Ok(record)
}

/// The "no transfer" route for a student `arm`: its own expert data (`make_data`) and its own VAE,
/// timed together (the expert generation is cheap for IK, but it is part of the route); the
/// record is saved as `direct_NAME`.
pub fn direct_vae<C: ArmSettings>(
    ctx: &Context<C>,
    arm: &impl ArmBody,
    make_data: impl FnOnce() -> Result<Dataset>,
) -> Result<VaeRecord> {
    let name = arm.name();
    let start = Instant::now();
    let data = make_data()?;
    let expert_seconds = seconds(start);
    let mut record = fit_vae(ctx, arm, &data, &ctx.dir.direct(name), "direct")?;
    record.expert_seconds = expert_seconds;
    record.seconds += expert_seconds;
    ctx.save_record(&format!("direct_{name}"), &record)?;
    Ok(record)
}

/// Saves a trained `student` decoder for `arm` (trained by the TSL) as the run's
/// `students/NAME`, with the metadata it is checked against when loaded.
pub fn save_student<C: ArmSettings>(ctx: &Context<C>, arm: &impl ArmBody, student: &Decoder) -> Result<()> {
    let cfg = ctx.settings();
    let meta = CheckpointMeta {
        task: cfg.task().to_string(),
        robot: arm.name().to_string(),
        links: arm.body(),
        latent_dim: cfg.teacher_training().latent_dim,
        architecture: Architecture::Decoder(student.shape()),
        config_hash: ctx.config.hash.clone(),
        trained_by: "tsl".into(),
        weights_file: String::new(),
        weights_hash: String::new(),
    };
    save_checkpoint(student, &ctx.dir.student(arm.name()), meta)?;
    Ok(())
}

/// Loads the decoder at `path`, refusing a checkpoint of another arm or task than `arm` of run
/// `ctx`.
pub fn load_arm_decoder<C: ArmSettings>(
    ctx: &Context<C>,
    path: &Path,
    arm: &impl ArmBody,
    device: &burn::tensor::Device,
) -> Result<Decoder> {
    let body = arm.body();
    let expect = Expectation { task: Some(ctx.settings().task()), robot: Some(arm.name()), links: Some(&body) };
    Ok(load_decoder(path, &expect, device)?.0)
}

/// Loads the teacher's decoder of run `ctx`, checked against the teacher `arm` and the task.
pub fn load_teacher<C: ArmSettings>(
    ctx: &Context<C>,
    arm: &impl ArmBody,
    device: &burn::tensor::Device,
) -> Result<Decoder> {
    let path = ctx.dir.teacher();
    require(&path, &format!("train-teacher --config {}", ctx.config.path.display()))?;
    load_arm_decoder(ctx, &path, arm, device)
}

/// The random initialisation `arm`'s student is compared with: a decoder of `shape` drawn from
/// the run's seed for it, the same on every device.
pub fn random_init<C: ArmSettings>(
    ctx: &Context<C>,
    arm: &impl ArmBody,
    shape: &MlpShape,
    device: &burn::tensor::Device,
) -> Decoder {
    let seed = ctx.seed_for(&format!("random init {}", arm.name()));
    tsl_models::seeded(device, seed, |device| Decoder::new(shape, device))
}

/// The decoders an evaluation measures for a student arm: the TSL student's, the same widths at
/// their random initialisation, and the direct VAE's decoder where the run trained one.
pub struct StudentDecoders {
    pub tsl: DenseMlp,
    pub random_init: DenseMlp,
    pub direct: Option<DenseMlp>,
}

/// Loads the decoders of student `arm`, each checked against the arm and the task.
pub fn load_student_decoders<C: ArmSettings>(
    ctx: &Context<C>,
    arm: &impl ArmBody,
    device: &burn::tensor::Device,
) -> Result<StudentDecoders> {
    let name = arm.name();
    let path = ctx.dir.student(name);
    require(&path, &format!("transfer --student {name}"))?;
    let decoder = load_arm_decoder(ctx, &path, arm, device)?;
    let random = random_init(ctx, arm, &decoder.shape(), device);
    let direct_path = ctx.dir.direct(name);
    let direct = if direct_path.exists() {
        Some(DenseMlp::from_mlp(load_arm_decoder(ctx, &direct_path, arm, device)?.mlp()))
    } else {
        None
    };
    Ok(StudentDecoders {
        tsl: DenseMlp::from_mlp(decoder.mlp()),
        random_init: DenseMlp::from_mlp(random.mlp()),
        direct,
    })
}
