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
use tsl_models::{Decoder, DenseMlp};
use tsl_report::{mean, median, spearman};

use super::{Context, seconds};
use crate::agents::{
    RANDOM_INIT, agent_name, load_student_agent, load_teacher_agent, random_student_agent, random_student_name,
    student_name,
};
use crate::assistive::agent::DecoderAgent;
use crate::assistive::scripted_players::{Player, PlayerConfig};
use crate::assistive::seeded_games::{play_assisted, replay_codes, sweep_z};
use crate::assistive::z_curve::{ZCurve, ZPoint};
use crate::coachgan::stage::CoachGanStudentRecord;
use crate::env::TennisEnv;
use crate::env::play_games;
use crate::expert::datasets::TennisDatasetsRecord;
use crate::expert::training::load_expert;
use crate::people::{self, PersonRow};
use crate::records::{AgentGames, TennisEvalRecord, TennisTeacherRecord, TipDistance};
use crate::report::summary::{
    CoachGanRow, ExpertRow, NoisePoint, StudentRow, TeacherRow, TennisSummary, TennisTimings, TipDistanceRow,
    ZCurvePoint,
};
use crate::teachers::teacher_records;
use crate::transfer::stage::TennisTransferRecord;

/// The student replays the codes the `tremor` player gave its teacher, from the same serves.
fn shadow(
    ctx: &Context,
    teacher: &DecoderAgent,
    teacher_games: &AgentGames,
    student: &DecoderAgent,
    name: &str,
) -> Result<TipDistance> {
    let cfg = ctx.settings();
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

/// Makes `n` games of the agent's own arm.
type EnvMaker<'a> = &'a dyn Fn(usize) -> Result<TennisEnv>;

/// Plays every game of one agent: the z sweep, each player, and the noise levels if `noise`.
fn play_agent(ctx: &Context, name: &str, agent: &DecoderAgent, envs: EnvMaker, noise: bool) -> Result<AgentGames> {
    let cfg = ctx.settings();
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
fn noise_tolerance(ctx: &Context, name: &str, agent: &DecoderAgent, curve: &ZCurve) -> Result<Vec<NoisePoint>> {
    let cfg = ctx.settings();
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

/// `tsl eval` for Tennis: the games, then the summary, figures and report.
pub fn eval_tennis(ctx: &Context) -> Result<TennisSummary> {
    let played = play_all(ctx)?;
    write_summary(ctx, &played)
}

/// What the assistive games measured, and what the summary needs of how they were played.
pub struct GamesPlayed {
    pub record: TennisEvalRecord,
    pub people: BTreeMap<String, PersonRow>,
    pub expert_train_seconds: f64,
    pub eval_seconds: f64,
}

/// Every agent against every player, the expert's games and the people's: the record
/// `records/eval_tennis.json`.
pub fn play_all(ctx: &Context) -> Result<GamesPlayed> {
    let cfg = ctx.settings();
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
    Ok(GamesPlayed { record, people, expert_train_seconds: expert_meta.train_seconds, eval_seconds })
}

/// summary.json, the figures and report.html from the games and every stage's records.
pub fn write_summary(ctx: &Context, played: &GamesPlayed) -> Result<TennisSummary> {
    let record = &played.record;
    let teachers = teacher_records(ctx)?;
    let transfers = transfer_records(ctx)?;
    let mut summary = summarise(ctx, record, &teachers, &transfers, played.expert_train_seconds, played.eval_seconds)?;
    summary.people = played.people.clone();
    summary.coachgan = coachgan_rows(ctx, &summary.timings_s.transfer)?;
    summary.boost = crate::report::boost::records(ctx)?
        .iter()
        .map(|(name, r)| (name.clone(), crate::report::boost::row(r)))
        .collect();
    tsl_artifacts::write_json_atomic(&ctx.dir.summary(), &summary)?;
    crate::report::write(ctx, &summary, record, &teachers)?;
    Ok(summary)
}

/// The `tsl coachgan` records of the config's students, where they exist.
fn coachgan_rows(ctx: &Context, tsl_seconds: &BTreeMap<String, f64>) -> Result<BTreeMap<String, CoachGanRow>> {
    let mut rows = BTreeMap::new();
    for name in ctx.settings().students.keys() {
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
    ctx: &Context,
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

/// `expert_training` is PPO's training time from the expert's checkpoint.
fn summarise(
    ctx: &Context,
    record: &TennisEvalRecord,
    teachers: &BTreeMap<String, TennisTeacherRecord>,
    transfers: &BTreeMap<String, TennisTransferRecord>,
    expert_training: f64,
    eval_seconds: f64,
) -> Result<TennisSummary> {
    let cfg = ctx.settings();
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
fn transfer_records(ctx: &Context) -> Result<BTreeMap<String, TennisTransferRecord>> {
    let cfg = ctx.settings();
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
    ctx: &Context,
    kind: &str,
    record: &TennisEvalRecord,
    transfers: &BTreeMap<String, TennisTransferRecord>,
) -> BTreeMap<String, StudentRow> {
    let cfg = ctx.settings();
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
