//! `tsl eval`'s measurements of an arm task: each student's decoder and its baselines (its random
//! initialisation, the direct VAE) on the same cases, fixed z (Fig. 10) and steered where the
//! config has `[steering]`. A task gives its two measurements as [`Measures`].

use anyhow::Result;
use tsl_models::DenseMlp;
use tsl_pipeline::Context;
use tsl_transfer::{HandConfig, TransferError};

use crate::cases::Trial;
use crate::settings::ArmSettings;
use crate::transfer::ArmTransfer;
use crate::vae::load_student_decoders;

/// The two measurements of an arm task, each on one trial of its transfer pair `T`: Fig. 10's
/// (`samples` cases of `steps` actions with one z each, the first `keep` of them kept in full)
/// and steering's (z moved every step by `hand`).
pub struct Measures<T, D, S> {
    pub drift: fn(&Trial<'_, T>, (usize, usize), usize) -> Result<D, TransferError>,
    pub steering: fn(&Trial<'_, T>, &HandConfig, (usize, usize)) -> Result<S, TransferError>,
}

/// One decoder's reports: fixed z, and steered when the config has `[steering]`.
#[derive(Debug, Clone)]
pub struct DecoderEval<D, S> {
    pub drift: D,
    pub steering: Option<S>,
}

/// A student and its baselines, on identical starts and codes.
#[derive(Debug, Clone)]
pub struct StudentEval<D, S> {
    pub name: String,
    pub tsl: DecoderEval<D, S>,
    pub random_init: DecoderEval<D, S>,
    pub direct: Option<DecoderEval<D, S>>,
}

impl<D, S> StudentEval<D, S> {
    /// The steering reports of the student and its baselines, when the config has `[steering]`.
    pub fn steering(&self) -> Option<(&S, &S, Option<&S>)> {
        let direct = self.direct.as_ref().and_then(|d| d.steering.as_ref());
        Some((self.tsl.steering.as_ref()?, self.random_init.steering.as_ref()?, direct))
    }
}

/// Measures `student` against `teacher` on `pair`: fixed z from the `eval` seed, steered from
/// the `steering` seed, so every decoder meets the same cases.
fn evaluate<C: ArmSettings, T, D, S>(
    ctx: &Context<C>,
    (pair, measures): (&T, &Measures<T, D, S>),
    (teacher, student): (&DenseMlp, &DenseMlp),
    keep: usize,
) -> Result<DecoderEval<D, S>> {
    let cfg = ctx.settings();
    let trial = |seed| Trial { pair, teacher, student, seed };
    let drift = (measures.drift)(&trial(ctx.seed_for("eval")), (cfg.eval().samples, cfg.eval().steps), keep)?;
    let steering = cfg
        .steering()
        .map(|s| (measures.steering)(&trial(ctx.seed_for("steering")), &s.hand, (s.samples, s.steps)))
        .transpose()?;
    Ok(DecoderEval { drift, steering })
}

/// Evaluates each of `students` (its transfer pair from `pair`) and its baselines against
/// `teacher` with the task's `measures`, with a progress bar.
pub fn evaluate_students<C: ArmSettings, T: ArmTransfer, D, S>(
    ctx: &Context<C>,
    (teacher, students): (&DenseMlp, &[String]),
    pair: impl Fn(&str) -> Result<T>,
    measures: Measures<T, D, S>,
) -> Result<Vec<StudentEval<D, S>>> {
    let device = ctx.device()?;
    let examples = ctx.settings().eval().examples;
    let bar = ctx.bars.task("eval", students.len() as u64);
    let mut out = Vec::new();
    for name in students {
        let task = pair(name)?;
        let decoders = load_student_decoders(ctx, task.student_arm(), &device)?;
        let on = (&task, &measures);
        let tsl = evaluate(ctx, on, (teacher, &decoders.tsl), examples)?;
        let random_init = evaluate(ctx, on, (teacher, &decoders.random_init), examples)?;
        let direct = decoders.direct.map(|d| evaluate(ctx, on, (teacher, &d), 0)).transpose()?;
        out.push(StudentEval { name: name.clone(), tsl, random_init, direct });
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(out)
}
