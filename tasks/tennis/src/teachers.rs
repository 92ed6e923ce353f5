//! `tsl train-teacher` for Tennis: every `[teachers.KIND]` conditional VAE on the expert's
//! balanced shots (Sect. 5.2, 6.2, Fig. 12). The decoder state is the arm's joints and the ball
//! (position, velocity): the wall target P_wall is left out of the condition, z takes its place.
//! - `encoder` (the paper's teacher): z from the encoder, the KL weight halved from Circle's.
//! - `aim` (beyond the paper): z is the impact height of the shot a row belongs to, standardised
//!   over the dataset, plus smoothing noise, so a player sets z as the aim.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::module::Module;
use tsl_envs::Dataset;
use tsl_models::{
    Architecture, CheckpointMeta, CvaeShape, PairData, VaeFit, save_checkpoint, to_vec, train_labelled_decoder,
    train_vae,
};
use tsl_rng::Rng;

use crate::assistive::agent::DecoderAgent;
use crate::config::{LatentSource, TeacherKind};
use crate::paths::TennisPaths;
use crate::records::Context;
use crate::records::{AimScale, TennisTeacherRecord};
use tsl_pipeline::seconds;

/// Rows of Fig. 12's code distribution (the paper's batch of 2048).
const LATENT_BATCH: usize = 2048;

/// The teacher's training rows: decoder states (observation less the target), actions, and the
/// impact height of each row's shot.
struct TeacherData {
    states: Vec<f32>,
    actions: Vec<f32>,
    impacts: Vec<f32>,
    state_dim: usize,
    action_dim: usize,
}

impl TeacherData {
    fn pairs(&self) -> PairData<'_> {
        PairData {
            states: &self.states,
            actions: &self.actions,
            state_dim: self.state_dim,
            action_dim: self.action_dim,
        }
    }
}

fn load_data(ctx: &Context, kind: &TeacherKind) -> Result<TeacherData> {
    let cfg = ctx.settings();
    let dof = cfg.teacher.links.len();
    let state_dim = DecoderAgent::state_dim(dof);
    let mut data = TeacherData { states: vec![], actions: vec![], impacts: vec![], state_dim, action_dim: dof };
    for &which in &kind.data {
        let path = ctx.dir.tennis_dataset(&cfg.teacher.robot, which);
        let hint = format!("run `tsl gen-expert --config {}` first", ctx.config.path.display());
        let set = Dataset::load(&path, &cfg.teacher.robot, &cfg.teacher.links).context(hint)?;
        tsl_artifacts::check_field(&path, "meta.state_dim", &set.meta.state_dim, &(dof + 5))?;
        // The observation is joints, ball (4), target: the condition keeps all but the target.
        for row in set.states.chunks_exact(set.meta.state_dim) {
            data.states.extend_from_slice(&row[..state_dim]);
        }
        data.actions.extend_from_slice(&set.actions);
        for (&len, &impact) in set.meta.segments.iter().zip(&set.meta.segment_labels) {
            data.impacts.extend(std::iter::repeat_n(impact as f32, len));
        }
        tsl_artifacts::check_field(
            &path,
            "meta.segment_labels (rows)",
            &data.impacts.len(),
            &(data.states.len() / state_dim),
        )?;
    }
    Ok(data)
}

/// Trains every teacher kind of the config; returns their records in name order.
pub fn train_tennis_teachers(ctx: &Context) -> Result<Vec<(String, TennisTeacherRecord)>> {
    let kinds: Vec<(String, TeacherKind)> =
        ctx.settings().teachers.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    kinds.into_iter().map(|(name, kind)| Ok((name.clone(), train_tennis_teacher(ctx, &name, &kind)?))).collect()
}

fn train_tennis_teacher(ctx: &Context, name: &str, kind: &TeacherKind) -> Result<TennisTeacherRecord> {
    let cfg = ctx.settings();
    let data = load_data(ctx, kind)?;
    let start = Instant::now();
    let training = kind.training(&cfg.teacher_training);
    let device = ctx.device()?.autodiff();
    let shape = CvaeShape::paper(data.state_dim, data.action_dim, training.latent_dim);
    let label = format!("teacher {name}");
    let seed = ctx.seed_for(&format!("tennis teacher {name}"));
    let pairs = data.pairs();
    let mut rng = Rng::seed_from(seed ^ 1);
    let batch: Vec<usize> = (0..LATENT_BATCH.min(pairs.len())).map(|_| rng.below(pairs.len())).collect();
    let mut meta = CheckpointMeta {
        task: "tennis".into(),
        robot: cfg.teacher.robot.clone(),
        links: cfg.teacher.links.clone(),
        latent_dim: training.latent_dim,
        architecture: Architecture::Cvae(shape.clone()),
        config_hash: ctx.config.hash.clone(),
        trained_by: format!("teacher {name}"),
        weights_file: String::new(),
        weights_hash: String::new(),
    };
    let path = ctx.dir.tennis_teacher(name);
    let mut bars = ctx.bars.clone();
    let fit = VaeFit { config: &training, device: &device, seed, label: &label };
    let (epochs, latent_batch, aim_scale, seconds) = match kind.latent {
        LatentSource::Encoder => {
            let (vae, epochs) = train_vae(&pairs, &shape, fit, &mut bars)?;
            let seconds = seconds(start);
            let vae = vae.valid();
            let (s, a) = pairs.gather(&batch, &ctx.device()?);
            let latent_batch = to_vec(vae.encode(s, a).0);
            save_checkpoint(&vae, &path, meta)?;
            (epochs, latent_batch, None, seconds)
        }
        LatentSource::Aim => {
            let scale = standardisation(&data.impacts);
            let codes: Vec<f32> =
                data.impacts.iter().map(|&h| ((f64::from(h) - scale.mean) / scale.std) as f32).collect();
            let code_std = kind.code_std.expect("validated: an aim teacher has code_std");
            let (decoder, epochs) = train_labelled_decoder(&pairs, (&codes, code_std), &shape, fit, &mut bars)?;
            let seconds = seconds(start);
            meta.architecture = Architecture::Decoder(decoder.shape());
            save_checkpoint(&decoder.valid(), &path, meta)?;
            (epochs, batch.iter().map(|&i| codes[i]).collect(), Some(scale), seconds)
        }
    };
    let record = TennisTeacherRecord {
        kind: name.to_string(),
        latent: kind.latent,
        seconds,
        samples: pairs.len(),
        final_reconstruction_loss: *epochs.reconstruction.last().unwrap_or(&f64::NAN),
        final_kl: *epochs.kl.last().unwrap_or(&f64::NAN),
        epochs,
        latent_batch,
        aim_scale,
    };
    ctx.save_record(&format!("teacher_{name}"), &record)?;
    Ok(record)
}

fn standardisation(values: &[f32]) -> AimScale {
    let n = values.len().max(1) as f64;
    let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = values.iter().map(|&v| (f64::from(v) - mean).powi(2)).sum::<f64>() / n;
    AimScale { mean, std: var.sqrt().max(1e-9) }
}

/// Every teacher's training record, in name order.
pub(crate) fn teacher_records(ctx: &Context) -> Result<BTreeMap<String, TennisTeacherRecord>> {
    let hint = format!("train-teacher --config {}", ctx.config.path.display());
    ctx.config
        .config
        .teachers
        .keys()
        .map(|k| Ok((k.clone(), ctx.load_record(&format!("teacher_{k}"), &hint)?)))
        .collect()
}
