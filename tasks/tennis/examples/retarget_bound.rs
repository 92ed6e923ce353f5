//! The retargeter's upper bound (issue 40): the frozen teacher plays whole games with each
//! player of `tsl eval`; `tsl_tennis::retarget` plans the student's own path to each game's
//! strikes; the plans are replayed open-loop in the student's environment on the same serves.
//! Prints, per player, the teacher's wall contacts, the replay's, their ratio, the strikes
//! planned, and how far the replayed ball drifts from the teacher's. If the replay cannot keep
//! the rally, no decoder distilled from it will.
//!
//! `cargo run --release -p tsl-tennis --example retarget_bound -- CONFIG RUN_DIR KIND STUDENT
//! [GAMES]`, after `tsl train-teacher`.

use std::path::Path;

use anyhow::{Context, Result};
use tsl_envs::{StepOutput, VecEnv};
use tsl_kinematics::PlanarChain;
use tsl_pipeline::Loaded;
use tsl_tennis::TennisRun;
use tsl_tennis::agents::run_teacher_agent;
use tsl_tennis::assistive::scripted_players::Player;
use tsl_tennis::assistive::seeded_games::{play_assisted, sweep_z};
use tsl_tennis::env::{Played, TennisEnv, TennisState};
use tsl_tennis::retarget::{RetargetArm, StrikeTarget};

const SERVES: u64 = 3;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let (config, run, kind, student) = match &args[1..] {
        [c, r, k, s] | [c, r, k, s, _] => (c, r, k, s),
        _ => anyhow::bail!("usage: retarget_bound CONFIG RUN_DIR KIND STUDENT [GAMES]"),
    };
    let games: usize = args.get(5).map(|g| g.parse()).transpose().context("GAMES: a number")?.unwrap_or(50);
    let loaded: Loaded<TennisRun> = Loaded::load(Path::new(config))?;
    let cfg = &loaded.config;
    let teacher = run_teacher_agent(&loaded, Path::new(run), kind)?;
    let robot = cfg.student_robot(student)?;
    let (arm, teacher_chain) = (RetargetArm::of(&robot), cfg.teacher_chain()?);
    let max_steps = cfg.tennis.max_steps;
    let mut sweep_env = cfg.teacher_env(cfg.eval.games_per_z, max_steps)?;
    let curve = sweep_z(&mut sweep_env, &teacher, &cfg.eval.z_grid(), 1);
    println!(
        "teacher {kind}, student {student} (links {:?}, {} rad/s), {games} games",
        arm.chain.links(),
        arm.max_joint_speed
    );
    for config in cfg.eval.players() {
        let mut env = cfg.teacher_env(games, max_steps)?;
        let mut player = Player::new(config.clone(), curve.clone(), &env, 2);
        let all: Vec<usize> = (0..games).collect();
        let played = play_assisted(&mut env, &teacher, &mut player, SERVES, &all);
        let (mut student_env, _) = cfg.student_env(student, games, max_steps)?;
        let bound = replay(&mut student_env, &arm, &played, &teacher_chain, cfg.tennis.max_joint_speed, cfg.tennis.dt);
        let teacher_contacts: usize = played.scores.iter().map(|s| s.bounces).sum();
        println!(
            "{:>10}: teacher {:.1} contacts a game, replay {:.1} ({:.3} of the teacher's; median game {:.2}); \
             strikes planned {} of {}; ball within 1 cm of the teacher's for {:.0} % of the teacher's steps",
            config.name(),
            teacher_contacts as f64 / games as f64,
            bound.contacts.iter().sum::<usize>() as f64 / games as f64,
            bound.contacts.iter().sum::<usize>() as f64 / teacher_contacts.max(1) as f64,
            tsl_report::median(&bound.kept_shares),
            bound.planned,
            bound.strikes,
            100.0 * bound.close_steps as f64 / bound.teacher_steps.max(1) as f64,
        );
        let (kept, alone, tally) = reattached(cfg, student, &arm, &teacher, &config, &curve, games)?;
        let (kept, alone) = (kept.iter().sum::<usize>() as f64, alone.iter().sum::<usize>() as f64);
        println!(
            "{:>10}  reattached: {:.1} contacts a game, the teacher alone with the same player seeds {:.1} ({:.3}); \
             of {} strikes planned, {} found no plan in time, {} touched the ball early, {} missed it",
            "",
            kept / games as f64,
            alone / games as f64,
            kept / alone.max(1.0),
            tally.segments,
            tally.unplanned,
            tally.early,
            tally.missed
        );
    }
    Ok(())
}

/// The closed-loop bound: in each game the teacher is reattached at every strike. From the
/// student's ball, the teacher (its arm where its own play left it) plays on to its next strike;
/// the student's plan makes that strike from where the student is; then the teacher takes the
/// student's ball again. Returns each game's wall contacts of the student, and of the teacher
/// alone on the same serve with the same player (a player of its own per game, as the
/// reattached games have).
fn reattached(
    cfg: &TennisRun,
    student: &str,
    arm: &RetargetArm,
    teacher: &tsl_tennis::assistive::agent::DecoderAgent,
    config: &tsl_tennis::assistive::scripted_players::PlayerConfig,
    curve: &tsl_tennis::assistive::z_curve::ZCurve,
    games: usize,
) -> Result<(Vec<usize>, Vec<usize>, Tally)> {
    let max_steps = cfg.tennis.max_steps;
    let (dt, teacher_speed) = (cfg.tennis.dt, cfg.tennis.max_joint_speed);
    let links = PlanarChain::new(cfg.teacher.links.clone())?;
    // The serves of the open-loop games, each then played alone in a one-game pair of envs.
    let mut serves_env = cfg.teacher_env(games, max_steps)?;
    serves_env.reset(SERVES, &mut vec![0.0; games * serves_env.obs_dim()]);
    let mut teacher_env = cfg.teacher_env(1, max_steps)?;
    let (mut student_env, _) = cfg.student_env(student, 1, max_steps)?;
    let ns = student_env.dof();
    let student_start = student_env.state(0).q;
    let (mut kept, mut alone) = (vec![0; games], vec![0; games]);
    let mut tally = Tally::default();
    for (g, contacts) in kept.iter_mut().enumerate() {
        let serve = serves_env.state(g);
        // The teacher alone, with the same player, serve and seed.
        teacher_env.set_state(0, &serve);
        let mut player = Player::new(config.clone(), curve.clone(), &teacher_env, 2 + g as u64);
        let mut out = StepOutput::new(1, teacher_env.obs_dim());
        loop {
            let obs = teacher_env.observation(0);
            teacher_env.step(&teacher.act(&player.codes(&obs, teacher), &obs), &mut out);
            alone[g] += usize::from(teacher_env.info()[0].wall_contact.is_some());
            if out.terminated[0] || out.truncated[0] {
                break;
            }
        }
        teacher_env.set_state(0, &serve);
        student_env.set_state(0, &TennisState { q: student_start.clone(), ..serve.clone() });
        let mut player = Player::new(config.clone(), curve.clone(), &teacher_env, 2 + g as u64);
        let (mut out_t, mut out_s) = (StepOutput::new(1, teacher_env.obs_dim()), StepOutput::new(1, ns + 5));
        let mut teacher_arm = serve.q.clone();
        'game: loop {
            // The teacher from the student's ball on to its next strike.
            let synced = TennisState { q: teacher_arm.clone(), ..student_env.state(0) };
            let at = synced.steps;
            teacher_env.set_state(0, &synced);
            let mut target = None;
            while target.is_none() {
                let obs = teacher_env.observation(0);
                let z = player.codes(&obs, teacher);
                let actions = teacher.act(&z, &obs);
                let before = teacher_env.state(0);
                teacher_env.step(&actions, &mut out_t);
                let speeds: Vec<f64> = actions.iter().map(|a| f64::from(a.clamp(-1.0, 1.0)) * teacher_speed).collect();
                if let Some(strike) = teacher_env.info()[0].bat_strike {
                    target = Some(StrikeTarget::of_teacher(before.steps - at, strike, &links, &before.q, &speeds));
                    teacher_arm = teacher_env.state(0).q;
                } else if out_t.terminated[0] || out_t.truncated[0] {
                    break;
                }
            }
            let plan = match target {
                Some(t) => arm.plan(&student_env.state(0).q, &[t], t.step + 1, dt),
                None => break 'game,
            };
            let planned = plan.strikes_planned == 1;
            tally.segments += 1;
            tally.unplanned += usize::from(!planned);
            let actions = if planned { plan.actions } else { vec![vec![0.0; ns]; max_steps] };
            let last = actions.len() - 1;
            for (k, action) in actions.into_iter().enumerate() {
                student_env.step(&action.iter().map(|a| *a as f32).collect::<Vec<_>>(), &mut out_s);
                let hit = student_env.info()[0].bat_contact;
                if planned && hit && k < last {
                    tally.early += 1;
                }
                if planned && !hit && k == last {
                    tally.missed += 1;
                }
                *contacts += usize::from(student_env.info()[0].wall_contact.is_some());
                if out_s.terminated[0] || out_s.truncated[0] {
                    break 'game;
                }
            }
        }
    }
    Ok((kept, alone, tally))
}

/// The reattached games' segments (one per teacher strike), those with no plan in time, those whose
/// bat touched the ball before the planned step, and those whose planned step missed it.
#[derive(Debug, Default)]
struct Tally {
    segments: usize,
    unplanned: usize,
    early: usize,
    missed: usize,
}

/// What one player's open-loop replays kept.
struct Bound {
    contacts: Vec<usize>,
    kept_shares: Vec<f64>,
    planned: usize,
    strikes: usize,
    close_steps: usize,
    teacher_steps: usize,
}

fn replay(
    env: &mut TennisEnv,
    arm: &RetargetArm,
    played: &Played,
    teacher_chain: &PlanarChain,
    teacher_speed: f64,
    dt: f64,
) -> Bound {
    let games = env.num_envs();
    let mut obs = vec![0.0; games * env.obs_dim()];
    env.reset(SERVES, &mut obs);
    let mut bound = Bound {
        contacts: vec![0; games],
        kept_shares: vec![],
        planned: 0,
        strikes: 0,
        close_steps: 0,
        teacher_steps: 0,
    };
    let plans: Vec<Vec<Vec<f64>>> = (0..games)
        .map(|g| {
            let record = &played.records[g];
            let targets: Vec<StrikeTarget> = record
                .iter()
                .enumerate()
                .filter_map(|(step, r)| {
                    let speeds: Vec<f64> =
                        r.action.iter().map(|a| f64::from(a.clamp(-1.0, 1.0)) * teacher_speed).collect();
                    let q: Vec<f64> = r.obs[..teacher_chain.dof()].iter().map(|&v| f64::from(v)).collect();
                    r.bat_strike.map(|strike| StrikeTarget::of_teacher(step, strike, teacher_chain, &q, &speeds))
                })
                .collect();
            let plan = arm.plan(&env.state(g).q, &targets, record.len(), dt);
            bound.planned += plan.strikes_planned;
            bound.strikes += targets.len();
            plan.actions
        })
        .collect();
    let mut out = StepOutput::new(games, env.obs_dim());
    let mut done = vec![false; games];
    let dof = env.dof();
    for step in 0.. {
        if done.iter().all(|d| *d) {
            break;
        }
        let actions: Vec<f32> = (0..games)
            .flat_map(|g| plans[g].get(step).cloned().unwrap_or_else(|| vec![0.0; dof]).into_iter().map(|a| a as f32))
            .collect();
        env.step(&actions, &mut out);
        for g in 0..games {
            if done[g] {
                continue;
            }
            bound.contacts[g] += usize::from(env.info()[g].wall_contact.is_some());
            if let Some(teacher) = played.records[g].get(step) {
                let ball = env.state(g).ball;
                bound.teacher_steps += 1;
                let close = (ball[0] - teacher.after.ball[0]).hypot(ball[1] - teacher.after.ball[1]) < 0.01;
                bound.close_steps += usize::from(close && !(out.terminated[g] || out.truncated[g]));
            }
            done[g] = out.terminated[g] || out.truncated[g];
        }
    }
    for (g, score) in played.scores.iter().enumerate() {
        if score.bounces > 0 {
            bound.kept_shares.push(bound.contacts[g] as f64 / score.bounces as f64);
        }
    }
    bound
}
