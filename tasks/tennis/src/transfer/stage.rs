//! `tsl transfer --student NAME` for Tennis: every teacher kind's frozen decoder distilled into
//! the student with the TSL of Eq. 13 (bat point, bat orientation, action magnitude).
//!
//! Start pairs come from the teacher and the simulation only: the frozen teacher plays
//! `pool.games` whole games (z ~ N(0, 1) per game, with the `pool` walk and redraws, or a share
//! of them under the codes of the `pool` hand), and its visited states (with the next `horizon`
//! steps) become pairs whose student holds its bat as the teacher does, with the same ball. No expert data. With `[own_states] rounds` > 0 (beyond the
//! paper) the teacher's games are then replayed on the student, round after round, and the states
//! it reaches become pairs too (`transfer::own_states::own_state_pairs`); the ball stays the teacher's, so
//! the student still never plays.

use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::module::Module;
use serde::{Deserialize, Serialize};
use tsl_models::{Architecture, CheckpointMeta, Decoder, DenseMlp, StepRecord, save_checkpoint};
use tsl_pipeline::seconds;
use tsl_rng::Rng;
use tsl_transfer::{StartPool, TransferConfig, TransferTask, refine_student, train_student};

use crate::agents::load_teacher_agent;
use crate::assistive::agent::DecoderAgent;
use crate::config::students::OwnStateLabelKind;
use crate::env::play_games;
use crate::paths::TennisPaths;
use crate::records::Context;
use crate::transfer::TennisTransfer;
use crate::transfer::own_states::{OwnStateLabel, ShadowStats, TeacherGame, own_state_pairs, shadow_games};
use crate::transfer::pairs::TeacherVisits;
use crate::transfer::parts as tennis_parts;

/// What one Tennis transfer measured (`records/transfer_KIND_NAME.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisTransferRecord {
    pub teacher: String,
    pub student: String,
    /// Playing the teacher, building the pairs and training.
    pub seconds: f64,
    pub pool_seconds: f64,
    /// Of `seconds`: the optimiser steps (the first TSL and every round's).
    #[serde(default)]
    pub training_seconds: f64,
    /// Of `seconds`: the own-state replays and their pairs (`[own_states]`).
    #[serde(default)]
    pub replay_seconds: f64,
    pub pairs: usize,
    /// Pairs whose bat pose the student could not take (IK residual above the tolerance).
    pub unreachable_pairs: usize,
    pub max_joint_speed: f64,
    pub steps: usize,
    pub horizon: usize,
    pub final_loss: f64,
    /// Per step: the loss and the mean bat point distance after the horizon / L.
    pub loss: Vec<f64>,
    pub distance_ratio: Vec<f64>,
    /// The teacher's pool games replayed on the student before each round of pairs at its own
    /// states (`[own_states]`, beyond the paper) and after the last: one entry with no rounds.
    #[serde(default)]
    pub replays: Vec<OwnStateRound>,
    /// Set when the last replay says the student will likely lose the rally ([`held_warning`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
}

/// Steps (1 s at 50 Hz) a student must keep, in the median game of its last replay, its bat
/// point within `max_gap` of the teacher's. On the teachers it was set on, every student that
/// kept the rally held 75 steps or more, every one that lost it 32 or fewer (docs/method.md,
/// "Tennis: a transfer that will lose the rally says so").
pub const HELD_WARNING_STEPS: f64 = 50.0;

impl TennisTransferRecord {
    /// What `tsl transfer` says of this record of student `student`, and its warning if any.
    pub fn describe(&self, student: &str) -> String {
        format!(
            "transfer {}/{student}: final loss {:.3e}, bat point {:.4} L after the horizon, {} of {} pairs unreachable, {:.1} s ({:.1} s of training steps, {:.1} s of replays)",
            self.teacher,
            self.final_loss,
            self.distance_ratio.last().copied().unwrap_or(f64::NAN),
            self.unreachable_pairs,
            self.pairs,
            self.seconds,
            self.training_seconds,
            self.replay_seconds
        ) + &self.warning.as_ref().map(|w| format!("\nwarning: {}/{student}: {w}", self.teacher)).unwrap_or_default()
    }
}

/// A warning when the trained student's last replay (`replays`' last) held the teacher for fewer
/// than [`HELD_WARNING_STEPS`] steps in its median game: the stage's own measure of a failed
/// transfer, without playing.
pub fn held_warning(replays: &[OwnStateRound]) -> Option<String> {
    let held = replays.last()?.stats.median_steps_held;
    (held < HELD_WARNING_STEPS).then(|| {
        format!(
            "the student kept the teacher's bat only {held} steps in its median replayed game \
             (under {HELD_WARNING_STEPS}): expect it to lose the rally"
        )
    })
}

/// One replay of the teacher's games on the student (`transfer::own_states::shadow_games`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct OwnStateRound {
    /// Pairs its states gave.
    pub pairs: usize,
    #[serde(flatten)]
    pub stats: ShadowStats,
}

/// The teacher's games: `count` whole games, each under a code z ~ N(0, 1), redrawn every
/// `pool.hold_steps` steps (0: held for the game), plus the AR(1) offset of `pool.walk`; the
/// last `pool.hand_games(count)` games take their codes from the hand of `pool.hand` instead.
fn teacher_games(ctx: &Context, agent: &DecoderAgent, seed: u64, count: usize) -> Result<Vec<TeacherGame>> {
    let cfg = ctx.settings();
    let p = &cfg.pool;
    let dof = agent.dof();
    let mut env = cfg.teacher_env(count, cfg.tennis.max_steps)?;
    let mut base_rng = Rng::seed_from(seed);
    let mut base: Vec<f32> = base_rng.normals_f32(count);
    let mut walk_rng = Rng::seed_from(seed ^ 0x5741_4c4b);
    let mut offset = vec![0.0f64; count];
    if let Some(w) = &p.walk {
        offset.iter_mut().for_each(|o| *o = w.std * walk_rng.normal());
    }
    let handed = p.hand_games(count);
    let hand_codes = match &p.hand {
        Some(hand) if handed > 0 => {
            hand.codes(handed, cfg.tennis.max_steps, 1, cfg.tennis.dt, &mut Rng::seed_from(seed ^ 0x4841_4e44))
        }
        _ => Vec::new(),
    };
    let mut step = 0usize;
    let mut codes: Vec<Vec<f32>> = vec![Vec::new(); count];
    let all: Vec<usize> = (0..count).collect();
    let played = play_games(&mut env, seed, &all, |obs| {
        let games = obs.len() / (dof + 5);
        if p.hold_steps > 0 && step > 0 && step.is_multiple_of(p.hold_steps) {
            base = base_rng.normals_f32(count);
        }
        if let (Some(w), true) = (&p.walk, step > 0) {
            let innovation = w.std * (1.0 - w.rho * w.rho).sqrt();
            offset.iter_mut().for_each(|o| *o = w.rho * *o + innovation * walk_rng.normal());
        }
        let mut z: Vec<f32> = (0..games).map(|g| base[g] + offset[g] as f32).collect();
        if let Some(block) = hand_codes.get(step) {
            z[count - handed..].copy_from_slice(block);
        }
        z.iter().zip(&mut codes).for_each(|(&v, c)| c.push(v));
        step += 1;
        agent.act(&z, obs)
    });
    // The observation before step t is the state after step t - 1: a game of n recorded steps
    // shows n states, the last one before the game ended.
    Ok(played
        .records
        .iter()
        .zip(codes)
        .map(|(steps, codes)| TeacherGame {
            codes: codes[..steps.len()].to_vec(),
            joints: steps.iter().flat_map(|s| s.obs[..dof].iter().map(|&v| f64::from(v))).collect(),
            balls: steps.iter().flat_map(|s| s.obs[dof..dof + 4].iter().map(|&v| f64::from(v))).collect(),
            // Only the ball terms read the strikes.
            strikes: if cfg.loss.on_ball() { steps.iter().map(|s| s.bat_strike).collect() } else { vec![] },
        })
        .collect())
}

/// The visits of the pairs: every `pool.every`-th step of each game with `horizon` more steps.
fn teacher_visits(games: &[TeacherGame], dof: usize, horizon: usize, every: usize) -> TeacherVisits {
    let mut visits = TeacherVisits {
        dof,
        latent_dim: 1,
        horizon,
        joints: vec![],
        balls: vec![],
        codes: vec![],
        follows: vec![],
        strikes: vec![],
    };
    for game in games {
        for t in (0..game.steps().saturating_sub(horizon)).step_by(every) {
            visits.joints.extend(&game.joints[t * dof..(t + horizon + 1) * dof]);
            visits.balls.extend(&game.balls[t * 4..(t + horizon + 1) * 4]);
            visits.codes.push(game.codes[t]);
            visits.follows.push(t > 0 && every == 1);
            if !game.strikes.is_empty() {
                visits.strikes.extend(&game.strikes[t..t + horizon]);
            }
        }
    }
    visits
}

/// Transfers every teacher kind to student `name`; returns the records in teacher order.
pub fn transfer_tennis(ctx: &Context, name: &str) -> Result<Vec<TennisTransferRecord>> {
    let kinds: Vec<String> = ctx.settings().teachers.keys().cloned().collect();
    kinds.iter().map(|kind| transfer_one(ctx, kind, name)).collect()
}

fn transfer_one(ctx: &Context, kind: &str, name: &str) -> Result<TennisTransferRecord> {
    let cfg = ctx.settings();
    let task = cfg.transfer_task(name)?;
    let start = Instant::now();
    let device = ctx.device()?.autodiff();
    let (_, teacher) = load_teacher_agent(ctx, kind, &ctx.device()?)?;
    let horizon = cfg.transfer.horizon;
    let mut games = teacher_games(ctx, &teacher, ctx.seed_for(&format!("tennis visits {kind}")), cfg.pool.games)?;
    let visits = teacher_visits(&games, teacher.dof(), horizon, cfg.pool.every);
    let own = &cfg.own_states;
    let replayed = if own.games == 0 { cfg.pool.games } else { own.games };
    games.truncate(replayed);
    let mut rng = Rng::seed_from(ctx.seed_for(&format!("tennis pool {kind} {name}")));
    let mut pool = task.start_pairs(&visits, horizon, &mut rng)?;
    let pool_seconds = seconds(start);
    let seed = ctx.seed_for(&format!("tennis tsl {kind} {name}"));
    let context = || format!("transferring teacher `{kind}` to student `{name}`");
    let training = Instant::now();
    let (student, history) =
        train_student(&task, &pool, &cfg.transfer, &device, seed, &mut ctx.bars.clone()).with_context(context)?;
    let training_seconds = seconds(training);
    let trained = Trained { student, history, training_seconds };
    let (Trained { student, history, training_seconds }, rounds, replay_seconds) =
        own_state_rounds(ctx, &task, &teacher, &mut games, &mut pool, trained, &device, [kind, name])?;
    let seconds = seconds(start);
    let robot = cfg.student_robot(name)?;
    save_student(ctx, kind, name, &student)?;
    let record = TennisTransferRecord {
        teacher: kind.to_string(),
        student: name.to_string(),
        seconds,
        pool_seconds,
        training_seconds,
        replay_seconds,
        pairs: pool.len(),
        unreachable_pairs: pool.unreachable,
        max_joint_speed: robot.max_joint_speed,
        steps: cfg.transfer.steps,
        horizon,
        final_loss: history.last().map_or(f64::NAN, |r| r.loss),
        loss: history.iter().map(|r| r.loss).collect(),
        distance_ratio: history.iter().map(|r| r.part(tennis_parts::DISTANCE_RATIO)).collect(),
        warning: held_warning(&rounds),
        replays: rounds,
    };
    ctx.save_record(&format!("transfer_{kind}_{name}"), &record)?;
    Ok(record)
}

/// The student trained so far: its weights, loss history and training time.
struct Trained {
    student: Decoder,
    history: Vec<StepRecord>,
    training_seconds: f64,
}

/// The own-state rounds of `[own_states]`: each replays the teacher's games on the current
/// student, adds the pairs of the states it reached to `pool` and refines it; the last replay only
/// measures the trained student. Returns it, each round's replay and the replays' time.
#[allow(clippy::too_many_arguments)] // the stage's own pieces, passed through once
fn own_state_rounds(
    ctx: &Context,
    task: &TennisTransfer,
    teacher: &DecoderAgent,
    games: &mut Vec<TeacherGame>,
    pool: &mut StartPool,
    trained: Trained,
    device: &burn::tensor::Device,
    [kind, name]: [&str; 2],
) -> Result<(Trained, Vec<OwnStateRound>, f64)> {
    let cfg = ctx.settings();
    let own = &cfg.own_states;
    let horizon = cfg.transfer.horizon;
    let replayed = games.len();
    let context = || format!("transferring teacher `{kind}` to student `{name}`");
    let Trained { mut student, mut history, mut training_seconds } = trained;
    let mut rounds = Vec::with_capacity(own.rounds);
    let (ready, _) = task.student_posture(&cfg.teacher_ready())?;
    let round_config = TransferConfig { steps: own.steps, ..cfg.transfer.clone() };
    let mut replay_seconds = 0.0;
    for round in 0..=own.rounds {
        let replay = Instant::now();
        if own.fresh_games && round > 0 {
            // New serves and codes for every round, as DAgger collects new trajectories.
            let seed = ctx.seed_for(&format!("tennis own games {kind} {round}"));
            *games = teacher_games(ctx, teacher, seed, replayed)?;
        }
        let agent = DenseMlp::from_mlp(student.valid().mlp());
        let shadows = shadow_games(task, &agent, games, &ready, own.max_gap)?;
        let label = match own.label {
            OwnStateLabelKind::Recorded => OwnStateLabel::Recorded,
            OwnStateLabelKind::Reattached => OwnStateLabel::Reattached { decoder: teacher.decoder() },
        };
        let (pairs, stats) = own_state_pairs(task, games, &shadows, horizon, own.every, label)?;
        rounds.push(OwnStateRound { pairs: pairs.len(), stats });
        if round == own.rounds {
            replay_seconds += seconds(replay);
            break; // the last replay only measures the trained student
        }
        pool.append(pairs)?;
        replay_seconds += seconds(replay);
        let seed = ctx.seed_for(&format!("tennis own states {kind} {name} {round}"));
        let training = Instant::now();
        let refined = refine_student(task, pool, &round_config, student, device, seed, &mut ctx.bars.clone())
            .with_context(context)?;
        student = refined.0;
        history.extend(refined.1);
        training_seconds += seconds(training);
    }
    Ok((Trained { student, history, training_seconds }, rounds, replay_seconds))
}

/// Saves the student's checkpoint, with the metadata that says whose it is.
fn save_student(ctx: &Context, kind: &str, name: &str, student: &Decoder) -> Result<()> {
    let robot = ctx.settings().student_robot(name)?;
    let meta = CheckpointMeta {
        task: "tennis".into(),
        robot: name.to_string(),
        links: robot.arm.chain.links().to_vec(),
        latent_dim: 1,
        architecture: Architecture::Decoder(student.shape()),
        config_hash: ctx.config.hash.clone(),
        trained_by: format!("tsl from teacher {kind}"),
        weights_file: String::new(),
        weights_hash: String::new(),
    };
    save_checkpoint(&student.valid(), &ctx.dir.tennis_student(kind, name), meta)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round(held: f64) -> OwnStateRound {
        OwnStateRound {
            pairs: 10,
            stats: ShadowStats { median_gap: 0.01, median_steps_held: held, resyncs_per_game: 1.0 },
        }
    }

    /// Only the last replay counts, and only a short hold warns.
    #[test]
    fn a_student_that_loses_the_teacher_in_its_last_replay_is_flagged() {
        assert_eq!(held_warning(&[]), None);
        assert_eq!(held_warning(&[round(7.0), round(294.0)]), None);
        let warning = held_warning(&[round(294.0), round(22.0)]).expect("22 steps held warns");
        assert!(warning.contains("only 22 steps") && !warning.contains('\n'), "{warning}");
        assert_eq!(held_warning(&[round(HELD_WARNING_STEPS)]), None);
    }
}
