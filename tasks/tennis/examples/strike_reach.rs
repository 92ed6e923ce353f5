//! Which of the teacher's strikes another arm could make at all: a bound on every student that
//! returns the ball as its teacher does, whatever its training.
//!
//! A ball leaves a strike with the teacher's velocity exactly when the student's bat touches it
//! at the teacher's contact point with the teacher's normal, that point moving along the normal
//! at the teacher's speed (no friction: `tsl_tennis::env::strike_reach` says which postures and
//! joint speeds do it). The frozen teacher plays `eval.games` whole games with the `const` player
//! (the serves of the `oracle` example). For each student of the config, and the 4R
//! teacher itself as a check of the search, this prints the share of those strikes it could make
//! (the first strike of each game, the serve's return, apart) and how many of the teacher's
//! strikes in a row from the serve it could make per game: the most a student that copies the
//! teacher's rally could keep, were it free to be anywhere between strikes.
//!
//! `cargo run --release -p tsl-tennis --example strike_reach -- CONFIG RUN_DIR KIND`,
//! after `tsl train-teacher`.

use std::path::Path;

use anyhow::Result;
use tsl_envs::{StepOutput, VecEnv};
use tsl_pipeline::Loaded;
use tsl_tennis::TennisRun;
use tsl_tennis::agents::run_teacher_agent;
use tsl_tennis::assistive::agent::DecoderAgent;
use tsl_tennis::assistive::scripted_players::{Player, PlayerConfig};
use tsl_tennis::assistive::seeded_games::sweep_z;
use tsl_tennis::env::{BatStrike, StrikeReach, strike_reach};

/// An arm as the search needs it: its links and joint-speed limit.
struct ArmSpec {
    name: String,
    links: Vec<f64>,
    max_joint_speed: f64,
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let [_, config, run, kind] = &args[..] else {
        anyhow::bail!("usage: strike_reach CONFIG RUN_DIR KIND");
    };
    let loaded: Loaded<TennisRun> = Loaded::load(Path::new(config))?;
    let cfg = &loaded.config;
    let teacher = run_teacher_agent(&loaded, Path::new(run), kind)?;
    let (games, max_steps) = (cfg.eval.games, cfg.tennis.max_steps);
    let mut arms = vec![ArmSpec {
        name: "teacher".into(),
        links: cfg.teacher.links.clone(),
        max_joint_speed: cfg.tennis.max_joint_speed,
    }];
    for name in cfg.students.keys() {
        let robot = cfg.student_robot(name)?;
        arms.push(ArmSpec {
            name: name.clone(),
            links: robot.arm.chain.links().to_vec(),
            max_joint_speed: robot.max_joint_speed,
        });
    }
    if let Some(arm) = arms.iter().find(|a| a.links.len() < 3) {
        anyhow::bail!("arm `{}`: the search needs at least two links before the bat", arm.name);
    }
    let strikes = teacher_strikes(cfg, &teacher, games, max_steps)?;
    let total: usize = strikes.iter().map(Vec::len).sum();
    println!("teacher {kind}: {total} strikes in {games} games ({:.1} per game)", total as f64 / games as f64);
    for arm in &arms {
        let made: Vec<Vec<StrikeReach>> = strikes
            .iter()
            .map(|game| game.iter().map(|s| strike_reach(&arm.links, arm.max_joint_speed, s)).collect())
            .collect();
        let all: Vec<StrikeReach> = made.iter().flatten().copied().collect();
        let firsts: Vec<StrikeReach> = made.iter().filter_map(|g| g.first().copied()).collect();
        let later: Vec<StrikeReach> = made.iter().flat_map(|g| g.iter().skip(1).copied()).collect();
        let share = |of: &[StrikeReach], pick: fn(&StrikeReach) -> bool| {
            100.0 * of.iter().filter(|r| pick(r)).count() as f64 / of.len().max(1) as f64
        };
        let in_a_row: usize = made.iter().map(|g| g.iter().take_while(|r| r.speed).count()).sum();
        println!(
            "{:>8} (links {:?}, {} rad/s): pose {:.1} %, pose and speed {:.1} % (serve returns {:.1} %, later {:.1} %); \
             strikes in a row from the serve {:.2} per game",
            arm.name,
            arm.links,
            arm.max_joint_speed,
            share(&all, |r| r.pose),
            share(&all, |r| r.speed),
            share(&firsts, |r| r.speed),
            share(&later, |r| r.speed),
            in_a_row as f64 / games as f64
        );
    }
    Ok(())
}

/// Every strike of the frozen teacher's games with the `const` player, per game in order.
fn teacher_strikes(
    cfg: &TennisRun,
    teacher: &DecoderAgent,
    games: usize,
    max_steps: usize,
) -> Result<Vec<Vec<BatStrike>>> {
    let mut env = cfg.teacher_env(games, max_steps)?;
    let mut sweep_env = cfg.teacher_env(cfg.eval.games_per_z, max_steps)?;
    let curve = sweep_z(&mut sweep_env, teacher, &cfg.eval.z_grid(), 1);
    let mut player = Player::new(PlayerConfig::Const, curve, &env, 2);
    let od = env.obs_dim();
    let mut obs = vec![0.0; games * od];
    env.reset(3, &mut obs);
    let mut out = StepOutput::new(games, od);
    let (mut strikes, mut done) = (vec![vec![]; games], vec![false; games]);
    while done.iter().any(|d| !d) {
        let z = player.codes(&obs, teacher);
        env.step(&teacher.act(&z, &obs), &mut out);
        for g in 0..games {
            if !done[g] {
                strikes[g].extend(env.info()[g].bat_strike);
                done[g] = out.terminated[g] || out.truncated[g];
            }
        }
        obs.copy_from_slice(&out.obs);
    }
    Ok(strikes)
}
