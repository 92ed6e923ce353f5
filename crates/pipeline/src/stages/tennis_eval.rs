//! `tsl eval` for Tennis: the assistive games that judge the teachers (Fig. 13 and beyond).
//!
//! For every agent (each teacher kind's decoder, and a randomly initialised decoder of the same
//! shape) the z sweep tells what z does (whole games at each z of the grid, z held); the scripted
//! players learn the agent from it and then play `eval.games` seeded whole games with it; the
//! `const` player also plays under actuator noise. The PPO expert plays the same serves, given
//! the target, as the reference row. Then summary.json, the figures and report.html.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::{Context as _, Result};
use burn::tensor::Device;
use serde::{Deserialize, Serialize};
use tsl_assist::{DecoderAgent, Player, PlayerConfig, ZCurve, ZPoint, play_assisted, replay_codes, sweep_z};
use tsl_envs::tennis::TennisEnv;
use tsl_envs::tennis::play_games;
use tsl_models::{Decoder, DenseMlp, Expectation, MlpShape, load_decoder};
use tsl_report::{mean, median, spearman};

use super::coachgan::CoachGanStudentRecord;
use super::expert_training::load_expert;
use super::tennis_dataset::TennisDatasetsRecord;
use super::tennis_teacher::TennisTeacherRecord;
use super::tennis_transfer::{TennisTransferRecord, load_student_agent};
use super::transfer::require;
use super::{Context, seconds};
use crate::layout::RunDir;
use crate::people::{self, PersonRow};
use crate::settings::Loaded;
use crate::tennis_config::TennisRun;
use crate::tennis_summary::{
    CoachGanRow, ExpertRow, NoisePoint, StudentRow, TeacherRow, TennisSummary, TennisTimings, TipDistanceRow,
    ZCurvePoint,
};

/// Every game of one agent, kept for the figures (`records/eval_tennis.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AgentGames {
    /// Wall contacts of each game, per player.
    pub bounces: BTreeMap<String, Vec<usize>>,
    /// The z sweep: per z, the impact heights and the contacts of each game.
    pub z_sweep: Vec<ZPoint>,
    pub noise: Vec<NoisePoint>,
}

/// What the games measured: per agent (`teacher KIND`, `random init`) and the expert's row.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisEvalRecord {
    pub agents: BTreeMap<String, AgentGames>,
    /// Per `KIND/NAME`: the student replaying the `tremor` player's codes given to its teacher.
    pub tip_distance: BTreeMap<String, TipDistance>,
    pub expert_bounces: Vec<usize>,
    pub players: Vec<String>,
}

/// The median distance / L between teacher and student bat points (`[loss] bat_point`: the tips
/// by default) after 10 and 25 steps of the same codes from the same serves, over the games still
/// in play for both (`None`: none was).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TipDistance {
    pub after_10: Option<f64>,
    pub after_25: Option<f64>,
    /// Games still in play for both at step 10 and at step 25.
    pub games: [usize; 2],
    /// The median distance / L after each of the 25 steps: how the gap grows.
    pub per_step: Vec<Option<f64>>,
}

/// The student replays the codes the `tremor` player gave its teacher, from the same serves.
fn shadow(
    ctx: &Context<TennisRun>,
    teacher: &DecoderAgent,
    teacher_games: &AgentGames,
    student: &DecoderAgent,
    name: &str,
) -> Result<TipDistance> {
    let cfg = &ctx.config.config;
    let e = &cfg.eval;
    let mut lead_env = cfg.teacher_env(e.games, cfg.tennis.max_steps)?;
    let (mut follow_env, _) = cfg.student_env(name, e.games, cfg.tennis.max_steps)?;
    let curve = ZCurve { points: teacher_games.z_sweep.clone() };
    let tremor = PlayerConfig::Tremor(e.tremor);
    let mut player = Player::new(tremor, curve, &lead_env, ctx.seed_for("shadow tremor"));
    let seed = ctx.seed_for("assist games");
    // The bat points the transfer matched (`[loss] bat_point`, or the student's own).
    let point = cfg.student_loss(name).bat_point;
    let back = [point.back(&cfg.teacher_robot()?.arm), point.back(&cfg.student_robot(name)?.arm)];
    let path = replay_codes(&mut lead_env, teacher, &mut player, &mut follow_env, student, seed, 25, back);
    let length: f64 = cfg.teacher.links.iter().sum();
    let at = |step: usize| {
        let mut d: Vec<f64> = path[step - 1].iter().flatten().map(|d| d / length).collect();
        d.sort_by(f64::total_cmp);
        (finite(median(&d)), d.len())
    };
    let ((after_10, n10), (after_25, n25)) = (at(10), at(25));
    let per_step = (1..=path.len()).map(|step| at(step).0).collect();
    Ok(TipDistance { after_10, after_25, games: [n10, n25], per_step })
}

/// The name an agent has in the records and figures.
pub fn agent_name(kind: &str) -> String {
    format!("teacher {kind}")
}
pub const RANDOM_INIT: &str = "random init";

pub fn student_name(kind: &str, name: &str) -> String {
    format!("student {kind}/{name}")
}

pub fn random_student_name(name: &str) -> String {
    format!("random init {name}")
}

pub(crate) fn load_teacher_agent(
    ctx: &Context<TennisRun>,
    kind: &str,
    device: &Device,
) -> Result<(Decoder, DecoderAgent)> {
    teacher_in(&ctx.config, &ctx.dir, kind, device)
}

/// The frozen teacher `kind` of the run in `run` as an agent (for the analysis examples; its
/// checkpoint is checked against the config's teacher robot), on the CPU.
pub fn run_teacher_agent(loaded: &Loaded<TennisRun>, run: &std::path::Path, kind: &str) -> Result<DecoderAgent> {
    let device = tsl_models::DeviceKind::Ndarray.device()?;
    Ok(teacher_in(loaded, &RunDir::new(run), kind, &device)?.1)
}

/// Teacher `kind` of the run folder `dir`, checked against `loaded`'s teacher robot.
fn teacher_in(
    loaded: &Loaded<TennisRun>,
    dir: &RunDir,
    kind: &str,
    device: &Device,
) -> Result<(Decoder, DecoderAgent)> {
    let cfg = &loaded.config;
    let command = format!("train-teacher --config {}", loaded.path.display());
    load_agent(&dir.tennis_teacher(kind), &command, &cfg.teacher.robot, &cfg.teacher.links, device)
}

/// A Tennis decoder checkpoint of robot `robot` with `links` as an agent: a missing file names
/// `command`, a checkpoint of another task or robot or of the wrong widths is refused.
pub(crate) fn load_agent(
    path: &std::path::Path,
    command: &str,
    robot: &str,
    links: &[f64],
    device: &Device,
) -> Result<(Decoder, DecoderAgent)> {
    require(path, command)?;
    let expect = Expectation { task: Some("tennis"), robot: Some(robot), links: Some(links) };
    let (decoder, _) = load_decoder(path, &expect, device)?;
    let agent = DecoderAgent::new(DenseMlp::from_mlp(decoder.mlp()), links.len())
        .map_err(|e| anyhow::anyhow!("{}: field `architecture`: {e}", path.display()))?;
    Ok((decoder, agent))
}

/// A randomly initialised decoder of student `name`'s shape: the baseline of its rows.
pub(crate) fn random_student_agent(ctx: &Context<TennisRun>, name: &str, device: &Device) -> Result<DecoderAgent> {
    let cfg = &ctx.config.config;
    let ns = cfg.student_robot(name)?.arm.dof();
    device.seed(ctx.seed_for(&format!("random init tennis {name}")));
    let random = Decoder::new(&MlpShape::new(1 + DecoderAgent::state_dim(ns), &cfg.transfer.hidden, ns), device);
    DecoderAgent::new(DenseMlp::from_mlp(random.mlp()), ns).map_err(anyhow::Error::msg)
}

/// Makes `n` games of the agent's own arm.
type EnvMaker<'a> = &'a dyn Fn(usize) -> Result<TennisEnv>;

/// Plays every game of one agent: the z sweep, each player, and the noise levels if `noise`.
fn play_agent(
    ctx: &Context<TennisRun>,
    name: &str,
    agent: &DecoderAgent,
    envs: EnvMaker,
    noise: bool,
) -> Result<AgentGames> {
    let cfg = &ctx.config.config;
    let e = &cfg.eval;
    let mut sweep_env = envs(e.games_per_z)?;
    let curve = sweep_z(&mut sweep_env, agent, &e.z_grid(), ctx.seed_for("assist z sweep"));
    let games_seed = ctx.seed_for("assist games");
    let mut bounces = BTreeMap::new();
    for player in e.players() {
        let mut env = envs(e.games)?;
        let seed = ctx.seed_for(&format!("player {} {name}", player.name()));
        let mut p = Player::new(player.clone(), curve.clone(), &env, seed);
        let played = play_assisted(&mut env, agent, &mut p, games_seed, &[]);
        bounces.insert(player.name().to_string(), played.scores.iter().map(|s| s.bounces).collect());
    }
    let noise = if noise { noise_tolerance(ctx, name, agent, &curve)? } else { Vec::new() };
    Ok(AgentGames { bounces, z_sweep: curve.points, noise })
}

/// The `const` player's games under each actuator noise level.
fn noise_tolerance(
    ctx: &Context<TennisRun>,
    name: &str,
    agent: &DecoderAgent,
    curve: &ZCurve,
) -> Result<Vec<NoisePoint>> {
    let cfg = &ctx.config.config;
    let e = &cfg.eval;
    e.noise_std
        .iter()
        .map(|&std| {
            let mut env = cfg.teacher_env(e.games, cfg.tennis.max_steps)?;
            env.set_action_noise(std);
            let mut p = Player::new(PlayerConfig::Const, curve.clone(), &env, ctx.seed_for(&format!("noise {name}")));
            let played = play_assisted(&mut env, agent, &mut p, ctx.seed_for("assist games"), &[]);
            Ok(NoisePoint {
                noise_std: std,
                tip_noise_cm: 100.0 * env.action_noise().mean_tip_displacement(),
                mean_bounces: mean_bounces(&played.scores.iter().map(|s| s.bounces).collect::<Vec<_>>()),
            })
        })
        .collect()
}

fn mean_bounces(bounces: &[usize]) -> f64 {
    mean(&bounces.iter().map(|&b| b as f64).collect::<Vec<_>>())
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Spearman(z, mean impact) and the range of the mean impacts over the z that reached the wall.
fn z_statistics(sweep: &[ZPoint]) -> (Option<f64>, Option<f64>, Vec<ZCurvePoint>) {
    let curve: Vec<ZCurvePoint> = sweep
        .iter()
        .map(|p| ZCurvePoint { z: p.z, mean_impact: finite(p.mean_impact()), mean_bounces: mean_bounces(&p.bounces) })
        .collect();
    let known: Vec<(f64, f64)> = curve.iter().filter_map(|p| Some((p.z, p.mean_impact?))).collect();
    let (zs, hs): (Vec<f64>, Vec<f64>) = known.iter().copied().unzip();
    let range = (hs.len() >= 2).then(|| {
        hs.iter().copied().fold(f64::NEG_INFINITY, f64::max) - hs.iter().copied().fold(f64::INFINITY, f64::min)
    });
    (spearman(&zs, &hs), range, curve)
}

/// `tsl eval` for Tennis.
pub fn eval_tennis(ctx: &Context<TennisRun>) -> Result<TennisSummary> {
    let cfg = &ctx.config.config;
    let device = ctx.device()?;
    let start = Instant::now();
    let kinds: Vec<String> = cfg.teachers.keys().cloned().collect();
    let students: Vec<String> = cfg.students.keys().cloned().collect();
    let bar = ctx.bars.task("assistive games", ((kinds.len() + 1) * (students.len() + 1) + 1) as u64);
    let mut agents = BTreeMap::new();
    let mut shape = None;
    let max_steps = cfg.tennis.max_steps;
    let teacher_envs = |n: usize| cfg.teacher_env(n, max_steps);
    let mut teacher_agents = BTreeMap::new();
    for kind in &kinds {
        let (decoder, agent) = load_teacher_agent(ctx, kind, &device)?;
        shape = Some(decoder.shape());
        agents.insert(agent_name(kind), play_agent(ctx, kind, &agent, &teacher_envs, true)?);
        teacher_agents.insert(kind.clone(), agent);
        bar.inc(1);
    }
    device.seed(ctx.seed_for("random init tennis"));
    let random = Decoder::new(&shape.context("[teachers]: no teacher to evaluate")?, &device);
    let random_agent =
        DecoderAgent::new(DenseMlp::from_mlp(random.mlp()), cfg.teacher.links.len()).map_err(anyhow::Error::msg)?;
    agents.insert(RANDOM_INIT.to_string(), play_agent(ctx, RANDOM_INIT, &random_agent, &teacher_envs, true)?);
    bar.inc(1);
    let mut tip_distance = BTreeMap::new();
    for name in &students {
        let student_envs = |n: usize| Ok(cfg.student_env(name, n, max_steps)?.0);
        let random_agent = random_student_agent(ctx, name, &device)?;
        let random_name = random_student_name(name);
        agents.insert(random_name.clone(), play_agent(ctx, &random_name, &random_agent, &student_envs, false)?);
        bar.inc(1);
        for kind in &kinds {
            let agent = load_student_agent(ctx, kind, name)?;
            let label = student_name(kind, name);
            agents.insert(label.clone(), play_agent(ctx, &label, &agent, &student_envs, false)?);
            let teacher_games = &agents[&agent_name(kind)];
            let distance = shadow(ctx, &teacher_agents[kind], teacher_games, &agent, name)?;
            tip_distance.insert(format!("{kind}/{name}"), distance);
            bar.inc(1);
        }
    }
    let (expert, expert_meta) = load_expert(ctx)?;
    let mut env = cfg.teacher_env(cfg.eval.games, cfg.tennis.max_steps)?;
    let expert_bounces: Vec<usize> = play_games(&mut env, ctx.seed_for("assist games"), &[], |obs| expert.act(obs))
        .scores
        .iter()
        .map(|s| s.bounces)
        .collect();
    bar.finish_and_clear();
    let eval_seconds = seconds(start);

    let mut players: Vec<String> = cfg.eval.players().iter().map(|p| p.name().to_string()).collect();
    let people = add_people(ctx, &mut agents, &mut players)?;
    let record = TennisEvalRecord { agents, expert_bounces, players, tip_distance };
    ctx.save_record("eval_tennis", &record)?;
    let teachers = teacher_records(ctx)?;
    let mut summary =
        summarise(ctx, &record, &teachers, &transfer_records(ctx)?, expert_meta.train_seconds, eval_seconds)?;
    summary.people = people;
    summary.coachgan = coachgan_rows(ctx, &summary.timings_s.transfer)?;
    summary.boost = crate::boost_summary::records(ctx)?
        .iter()
        .map(|(name, r)| (name.clone(), crate::boost_summary::row(r)))
        .collect();
    tsl_artifacts::write_json_atomic(&ctx.dir.summary(), &summary)?;
    crate::tennis_report::write(ctx, &summary, &record, &teachers)?;
    Ok(summary)
}

/// The `tsl coachgan` records of the config's students, where they exist.
fn coachgan_rows(
    ctx: &Context<TennisRun>,
    tsl_seconds: &BTreeMap<String, f64>,
) -> Result<BTreeMap<String, CoachGanRow>> {
    let mut rows = BTreeMap::new();
    for name in ctx.config.config.students.keys() {
        if !ctx.dir.record(&format!("coachgan_{name}")).exists() {
            continue;
        }
        let r: CoachGanStudentRecord = ctx.load_record(&format!("coachgan_{name}"), "coachgan")?;
        let tsl_transfer_s = r
            .tsl_first_return
            .keys()
            .filter_map(|kind| Some((kind.clone(), *tsl_seconds.get(&format!("{kind}/{name}"))?)))
            .collect();
        rows.insert(
            name.clone(),
            CoachGanRow {
                transfer_s: r.seconds,
                proposal_error_p50: r.proposal_error.p50,
                proposal_error_p90: r.proposal_error.p90,
                random_init_proposal_error_p50: r.random_init_proposal_error.p50,
                teacher_proposal_error_p50: r.teacher_proposal_error.p50,
                heldout_contacts: r.heldout_contacts,
                proposals: r.proposals,
                interception: r.interception,
                random_init_interception: r.random_init_interception,
                teacher_interception: r.teacher_interception,
                serves: r.serves,
                tsl_transfer_s,
                tsl_first_return: r.tsl_first_return,
                expert_first_return: r.expert_first_return,
            },
        );
    }
    Ok(rows)
}

/// Every person's counted games become a player (`person NAME`) of the agents they played.
fn add_people(
    ctx: &Context<TennisRun>,
    agents: &mut BTreeMap<String, AgentGames>,
    players: &mut Vec<String>,
) -> Result<BTreeMap<String, PersonRow>> {
    let names: Vec<String> = agents.keys().cloned().collect();
    let mut rows = BTreeMap::new();
    for (name, file) in people::load_all(ctx)? {
        let (bounces, row) = people::counted(ctx, &file, &names);
        let key = people::player_key(&name);
        if !bounces.is_empty() {
            players.push(key.clone());
        }
        for (agent, b) in bounces {
            agents.get_mut(&agent).expect("counted games are of known agents").bounces.insert(key.clone(), b);
        }
        rows.insert(name, row);
    }
    Ok(rows)
}

/// Every teacher's training record, in name order.
pub(crate) fn teacher_records(ctx: &Context<TennisRun>) -> Result<BTreeMap<String, TennisTeacherRecord>> {
    let hint = format!("train-teacher --config {}", ctx.config.path.display());
    ctx.config
        .config
        .teachers
        .keys()
        .map(|k| Ok((k.clone(), ctx.load_record(&format!("teacher_{k}"), &hint)?)))
        .collect()
}

/// `expert_training` is PPO's training time from the expert's checkpoint.
fn summarise(
    ctx: &Context<TennisRun>,
    record: &TennisEvalRecord,
    teachers: &BTreeMap<String, TennisTeacherRecord>,
    transfers: &BTreeMap<String, TennisTransferRecord>,
    expert_training: f64,
    eval_seconds: f64,
) -> Result<TennisSummary> {
    let cfg = &ctx.config.config;
    let path = ctx.config.path.display();
    let datasets: TennisDatasetsRecord = ctx.load_record("expert", &format!("gen-expert --config {path}"))?;
    let random = &record.agents[RANDOM_INIT];
    let mut rows = BTreeMap::new();
    for (kind, t) in teachers {
        let games = &record.agents[&agent_name(kind)];
        let (z_impact_spearman, z_impact_range_m, z_curve) = z_statistics(&games.z_sweep);
        rows.insert(
            kind.clone(),
            TeacherRow {
                final_reconstruction_loss: t.final_reconstruction_loss,
                final_kl: t.final_kl,
                mean_bounces: per_player(games),
                random_init_mean_bounces: per_player(random),
                z_impact_spearman,
                z_impact_range_m,
                noise_tolerance: games.noise.clone(),
                z_curve,
                students: student_rows(ctx, kind, record, transfers),
            },
        );
    }
    Ok(TennisSummary {
        task: "tennis".into(),
        device: ctx.device_kind.to_string(),
        seed: ctx.seed,
        timings_s: TennisTimings {
            expert_training,
            dataset: datasets.seconds,
            teacher: teachers.iter().map(|(k, t)| (k.clone(), t.seconds)).collect(),
            transfer: transfers.iter().map(|(k, r)| (k.clone(), r.seconds)).collect(),
            eval: eval_seconds,
        },
        expert: ExpertRow { mean_bounces: mean_bounces(&record.expert_bounces) },
        teachers: rows,
        games: cfg.eval.games,
        people: BTreeMap::new(),
        coachgan: BTreeMap::new(),
        boost: BTreeMap::new(),
    })
}

/// Every transfer's record by `KIND/NAME`.
fn transfer_records(ctx: &Context<TennisRun>) -> Result<BTreeMap<String, TennisTransferRecord>> {
    let cfg = &ctx.config.config;
    let mut out = BTreeMap::new();
    for kind in cfg.teachers.keys() {
        for name in cfg.students.keys() {
            let hint = format!("transfer --config {} --student {name}", ctx.config.path.display());
            out.insert(format!("{kind}/{name}"), ctx.load_record(&format!("transfer_{kind}_{name}"), &hint)?);
        }
    }
    Ok(out)
}

fn per_player(games: &AgentGames) -> BTreeMap<String, f64> {
    games.bounces.iter().map(|(p, b)| (p.clone(), mean_bounces(b))).collect()
}

/// The rows of teacher `kind`'s students.
fn student_rows(
    ctx: &Context<TennisRun>,
    kind: &str,
    record: &TennisEvalRecord,
    transfers: &BTreeMap<String, TennisTransferRecord>,
) -> BTreeMap<String, StudentRow> {
    let cfg = &ctx.config.config;
    let length: f64 = cfg.teacher.links.iter().sum();
    let teacher = &record.agents[&agent_name(kind)];
    let teacher_means = per_player(teacher);
    let (_, _, teacher_curve) = z_statistics(&teacher.z_sweep);
    let mut rows = BTreeMap::new();
    for name in cfg.students.keys() {
        let key = format!("{kind}/{name}");
        let games = &record.agents[&student_name(kind, name)];
        let mean_bounces = per_player(games);
        let retention = mean_bounces
            .iter()
            .map(|(p, m)| (p.clone(), teacher_means.get(p).filter(|t| **t > 0.0).map(|t| m / t)))
            .collect();
        let (z_impact_spearman, _, z_curve) = z_statistics(&games.z_sweep);
        let gaps: Vec<f64> = z_curve
            .iter()
            .zip(&teacher_curve)
            .filter_map(|(s, t)| Some((s.mean_impact? - t.mean_impact?).abs() / length))
            .collect();
        let tip = &record.tip_distance[&key];
        let transfer = &transfers[&key];
        rows.insert(
            name.clone(),
            StudentRow {
                mean_bounces,
                random_init_mean_bounces: per_player(&record.agents[&random_student_name(name)]),
                retention,
                z_impact_spearman,
                z_impact_gap: finite(mean(&gaps)),
                z_points_compared: gaps.len(),
                tip_distance: TipDistanceRow { after_10: tip.after_10, after_25: tip.after_25 },
                unreachable_pairs: transfer.unreachable_pairs,
                max_joint_speed: transfer.max_joint_speed,
                own_state_rounds: transfer.replays.len().saturating_sub(1),
                replay_gap: transfer.replays.last().map(|r| r.stats.median_gap),
                z_curve,
            },
        );
    }
    rows
}

/// `tsl run` for Tennis: train (or resume) the expert, evaluate it, make its datasets, train the
/// teachers, transfer the students, boost them if `[boost]` is enabled, play the assistive games.
pub fn run_tennis(ctx: &Context<TennisRun>) -> Result<TennisSummary> {
    super::train_expert(ctx, false)?;
    super::eval_expert(ctx)?;
    super::gen_tennis_datasets(ctx)?;
    super::train_tennis_teachers(ctx)?;
    for name in ctx.config.config.students.keys() {
        super::transfer_tennis(ctx, name)?;
    }
    if let Some(b) = ctx.config.config.boost.as_ref().filter(|b| b.enabled) {
        for name in &b.students {
            super::boost(ctx, name)?;
        }
    }
    eval_tennis(ctx)
}
