//! `tsl transfer --student NAME`: distil the frozen teacher decoder into a student arm's decoder
//! with the TSL, then, where the config has them, the steering phase and the rounds of pairs at
//! the student's own states (`[own_states]`).

use std::time::Instant;

use anyhow::Result;
use burn::module::Module;
use tsl_arm_task::transfer::train_phases;
use tsl_arm_task::vae::save_student;
use tsl_models::{Decoder, DenseMlp, StepRecord};
use tsl_transfer::{StartPool, TransferConfig, refine_student};

use super::seconds;
use crate::own_states::{OwnStateRound, own_state_pairs};
use crate::records::{Run, TransferExtras, TransferRecord};
use crate::transfer::{ORIENTATION_DEG, POSITION_MM, TabletopTransfer};

/// Loads the teacher's decoder, refusing a checkpoint of another arm or task.
pub fn load_teacher(run: &Run, device: &burn::tensor::Device) -> Result<Decoder> {
    tsl_arm_task::vae::load_teacher(&run.ctx, &run.arms.teacher, device)
}

/// The tabletop transfer from the config's teacher to its student `name`.
pub fn tabletop_transfer(run: &Run, name: &str) -> Result<TabletopTransfer> {
    let cfg = run.ctx.settings();
    Ok(TabletopTransfer {
        region: cfg.region.clone(),
        teacher: run.arms.teacher.clone(),
        student: run.arms.student(name)?.clone(),
        pool: cfg.pool.for_student(name),
        length_scale: cfg.pose_loss.length_scale,
        limit_weight: cfg.pose_loss.limit_weight,
        posture_weight: cfg.pose_loss.posture_weight,
        posture_gain: cfg.pose_loss.posture_gain,
    })
}

pub fn transfer(run: &Run, name: &str) -> Result<TransferRecord> {
    let (ctx, cfg) = (&run.ctx, run.ctx.settings());
    let task = tabletop_transfer(run, name)?;
    let start = Instant::now();
    let device = ctx.device()?.autodiff();
    let teacher = DenseMlp::from_mlp(load_teacher(run, &device)?.mlp());
    let steering = cfg.steering_training.as_ref();
    let trained = train_phases(ctx, &task, &teacher, &cfg.transfer, steering, &device)?;
    let mut pool = trained.pool;
    let (student, history, own_state_rounds, own_pool_seconds) =
        own_state_rounds(run, &task, &teacher, &mut pool, (trained.student, trained.history), &device)?;
    let seconds = seconds(start);
    save_student(ctx, &task.student, &student.valid())?;
    let arm = run.arms.student(name)?;
    let extras = TransferExtras {
        unreachable_pairs: trained.unreachable_pairs,
        own_state_rounds,
        ready: arm.ready.clone(),
        found_ready: arm.found_ready.clone(),
        position_mm: history.iter().map(|r| r.part(POSITION_MM)).collect(),
        orientation_deg: history.iter().map(|r| r.part(ORIENTATION_DEG)).collect(),
    };
    let phase = steering.map(|t| (t.steps, t.horizon));
    let times = (seconds, trained.pool_seconds + own_pool_seconds);
    let record = TransferRecord::new(name, times, &cfg.transfer, phase, &history, extras);
    ctx.save_record(&format!("transfer_{name}"), &record)?;
    Ok(record)
}

/// The rounds of `[own_states]` for student `name` (none where it names other students): each
/// adds pairs at the states the current student reaches when steered, and trains it on every
/// pair so far. Returns the student, its curves so far, each round's pairs and the seconds spent
/// making them.
fn own_state_rounds(
    run: &Run,
    task: &TabletopTransfer,
    teacher: &DenseMlp,
    pool: &mut StartPool,
    (mut student, mut history): (Decoder, Vec<StepRecord>),
    device: &burn::tensor::Device,
) -> Result<(Decoder, Vec<StepRecord>, Vec<OwnStateRound>, f64)> {
    let (ctx, cfg, name) = (&run.ctx, run.ctx.settings(), task.student.name.as_str());
    let (mut rounds, mut pool_seconds) = (Vec::new(), 0.0);
    let Some(own) = cfg.own_states.as_ref().filter(|own| own.applies_to(name)) else {
        return Ok((student, history, rounds, pool_seconds));
    };
    let training = TransferConfig { steps: own.steps, ..cfg.transfer.clone() };
    for round in 0..own.rounds {
        let pool_start = Instant::now();
        let mut rng = tsl_rng::Rng::seed_from(ctx.seed_for(&format!("own states {name} {round}")));
        let current = DenseMlp::from_mlp(student.mlp());
        let (pairs, stats) =
            own_state_pairs(task, teacher, &current, own, (training.horizon, pool.code_steps), &mut rng)?;
        pool.append(pairs)?;
        pool_seconds += seconds(pool_start);
        ctx.bars.note(&format!(
            "{name}: own-state round {}: {} pairs (gap p50 {:.2} mm), {} teacher IK missed",
            round + 1,
            stats.pairs,
            stats.gap_p50_mm,
            stats.missed
        ));
        rounds.push(stats);
        let seed = ctx.seed_for(&format!("own-state tsl {name} {round}"));
        let (refined, more) = refine_student(task, pool, &training, student, device, seed, &mut ctx.bars.clone())?;
        student = refined;
        history.extend(more);
    }
    Ok((student, history, rounds, pool_seconds))
}
