//! The retargeter distilled into a student decoder (issue 40, step 3), measured: round 0 labels
//! the reattached games the retargeter plays itself; each further round lets the decoder play
//! and labels its own states (DAgger). Then the decoder plays `tsl eval`'s players on 50 games,
//! against the teacher on the same serves.
//!
//! `cargo run --release -p tsl-tennis --example retarget_distill -- CONFIG RUN_DIR KIND STUDENT
//! [GAMES] [ROUNDS] [STEPS] [SEED]`, after `tsl train-teacher`. Environment: `APPROACH` (unset:
//! constant speed; `ramp`; a number n: a lag of n steps), `WIDTH` (hidden width, 128),
//! `WALK_STD` (the codes' walk, the pool's by default), `REATTACH` (unset: the teacher's own arm
//! after each contact; `carried`: the student's posture carried onto it after each contact;
//! `every_step`: carried at every step), `ORACLE` (set: the decoder also sees the teacher's arm where
//! it was reattached, a diagnostic; the rounds' own games are then the only measure), `AMBIGUITY`
//! (set: each round prints its labels' nearest-neighbour gap beside the decoder's), `SERVES`
//! (set: the serves' rows of round 0 also as a round of their own, drawn as often), `FAMILY`
//! (`up`, `down`, `face`, `tip`, comma-separated: the placements the labels may aim at).

use std::path::Path;

use anyhow::{Context, Result};
use tsl_envs::VecEnv;
use tsl_models::{DeviceKind, OptimConfig, Silent};
use tsl_pipeline::Loaded;
use tsl_rng::Rng;
use tsl_tennis::TennisRun;
use tsl_tennis::agents::run_teacher_agent;
use tsl_tennis::assistive::agent::DecoderAgent;
use tsl_tennis::assistive::scripted_players::Player;
use tsl_tennis::assistive::seeded_games::{play_assisted, sweep_z};
use tsl_tennis::env::TennisState;
use tsl_tennis::retarget::ambiguity::{GameRows, neighbour_gap};
use tsl_tennis::retarget::distill::{InputScale, LabelledRows, fit_labels};
use tsl_tennis::retarget::labels::{LabelledGame, Reattach, Reattached};
use tsl_tennis::retarget::{Approach, Placement, RetargetArm};

const EVAL_GAMES: usize = 50;
/// Each game's first rows, the serve's approach, reported (and with `SERVES` drawn) apart.
const SERVE_ROWS: usize = 15;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let [_, config, run, kind, student, ..] = &args[..] else {
        anyhow::bail!("usage: retarget_distill CONFIG RUN_DIR KIND STUDENT [GAMES] [ROUNDS] [STEPS] [SEED]");
    };
    let number = |i: usize, default: usize| -> Result<usize> {
        args.get(i).map(|a| a.parse().context("a number")).transpose().map(|n| n.unwrap_or(default))
    };
    let (games, rounds, steps, seed) = (number(5, 100)?, number(6, 3)?, number(7, 2000)?, number(8, 0)? as u64);
    let loaded: Loaded<TennisRun> = Loaded::load(Path::new(config))?;
    let cfg = &loaded.config;
    let teacher = run_teacher_agent(&loaded, Path::new(run), kind)?;
    let robot = cfg.student_robot(student)?;
    let (arm, teacher_chain) = (RetargetArm::of(&robot), cfg.teacher_chain()?);
    let teacher_robot = cfg.teacher_robot()?;
    let (student_arm, teacher_arm) = (&robot.arm, &teacher_robot.arm);
    let labeller = Reattached {
        reattach: reattach_from_env(student_arm, teacher_arm)?,
        teacher: &teacher,
        teacher_chain: &teacher_chain,
        teacher_speed: cfg.tennis.max_joint_speed,
        arm: &arm,
        dt: cfg.tennis.dt,
        approach: approach_from_env()?,
        sees_teacher_arm: std::env::var("ORACLE").is_ok(),
        keep: &family_from_env()?,
    };
    let device = DeviceKind::Flex.device()?.autodiff();
    let optim = OptimConfig { lr: 5e-3, lr_final_ratio: 0.05, threads: 2, ..OptimConfig::default() };
    let oracle = if labeller.sees_teacher_arm { teacher_chain.dof() } else { 0 };
    let (input, output) = (teacher.latent_dim() + oracle + arm.chain.dof() + 4, arm.chain.dof());
    let mut rows = LabelledRows { input, output, ..Default::default() };
    let (mut model, mut decoder, mut scale) = (None, None, None);
    let width: usize = std::env::var("WIDTH").ok().map(|w| w.parse()).transpose()?.unwrap_or(128);
    let hidden = vec![width; 2];
    for round in 0..=rounds {
        let started = std::time::Instant::now();
        let student_agent = decoder
            .as_ref()
            .map(|d: &tsl_models::DenseMlp| DecoderAgent::new(d.clone(), arm.chain.dof()).expect("widths"));
        let labelled = label_games(cfg, student, &labeller, student_agent.as_ref(), games, seed * 1000 + round as u64)?;
        let (contacts, steps_played, gap) = add_round(&mut rows, &labelled, round == 0);
        let label_s = started.elapsed().as_secs_f64();
        let fit_steps = if round == 0 { steps } else { steps / 2 };
        let (m, d, fit_loss) = fit_labels(
            &rows,
            &hidden,
            model.as_ref(),
            scale.get_or_insert_with(|| InputScale::of(&rows)),
            fit_steps,
            4096,
            &optim,
            &device,
            seed,
            &mut Silent,
        )?;
        println!(
            "round {round}: {} playing, {:.1} contacts a game, {:.0} steps a game, squared gap to the labels {:.4} a row; {} rows, loss {fit_loss:.4}; labels {label_s:.1} s, fit {:.1} s",
            if round == 0 { "the retargeter" } else { "the decoder" },
            contacts,
            steps_played,
            gap,
            rows.len(),
            started.elapsed().as_secs_f64() - label_s,
        );
        print_fit(&labelled, &d, &rows, scale.as_ref().expect("set by the fit"));
        (model, decoder) = (Some(m), Some(d));
    }
    let student_agent = DecoderAgent::new(decoder.expect("trained"), arm.chain.dof()).map_err(anyhow::Error::msg)?;
    if labeller.sees_teacher_arm {
        println!("ORACLE: no player can give the decoder the teacher's arm, so no eval");
        return Ok(());
    }
    evaluate(cfg, student, &teacher, &student_agent)
}

/// Adds a round's games to `rows` (in the first round, with `SERVES`, the serves' rows again as a
/// round of their own); gives their contacts and steps a game, and the squared gap of the
/// student's actions to the labels a row.
fn add_round(rows: &mut LabelledRows, labelled: &[LabelledGame], first: bool) -> (f64, f64, f64) {
    let games = labelled.len().max(1) as f64;
    let contacts = labelled.iter().map(|g| g.contacts).sum::<usize>() as f64 / games;
    let steps = labelled.iter().map(|g| g.steps).sum::<usize>() as f64 / games;
    let new_rows = labelled.iter().map(|g| g.actions.len()).sum::<usize>() / rows.output;
    let gap = labelled.iter().map(|g| g.squared_gap).sum::<f64>() / new_rows.max(1) as f64;
    let inputs: Vec<f32> = labelled.iter().flat_map(|g| g.inputs.iter().copied()).collect();
    let actions: Vec<f32> = labelled.iter().flat_map(|g| g.actions.iter().copied()).collect();
    rows.push_round(&inputs, &actions);
    if first && std::env::var("SERVES").is_ok() {
        push_serves(rows, labelled);
    }
    (contacts, steps, gap)
}

/// The fit's error on the serves' rows and the rest, and with `AMBIGUITY` the labels' gap.
fn print_fit(labelled: &[LabelledGame], d: &tsl_models::DenseMlp, rows: &LabelledRows, scale: &InputScale) {
    let (first, rest) = fit_error(labelled, d, rows.input, rows.output);
    println!("  fit error a row: first 15 rows {first:.4}, the rest {rest:.4}");
    if std::env::var("AMBIGUITY").is_ok() {
        print_ambiguity(labelled, scale, d, rows.output);
    }
}

/// The first 15 rows of each game (the serve's approach) as a round of their own, so that a
/// batch draws as many of them as of a whole round.
fn push_serves(rows: &mut LabelledRows, labelled: &[LabelledGame]) {
    let (w, o) = (rows.input, rows.output);
    let first = |x: &[f32], width: usize| x[..(SERVE_ROWS * width).min(x.len())].to_vec();
    let inputs: Vec<f32> = labelled.iter().flat_map(|g| first(&g.inputs, w)).collect();
    let actions: Vec<f32> = labelled.iter().flat_map(|g| first(&g.actions, o)).collect();
    rows.push_round(&inputs, &actions);
}

/// The mean squared error of `decoder` on each game's first 15 rows (the serve's approach) and on
/// the rest.
fn fit_error(labelled: &[LabelledGame], decoder: &tsl_models::DenseMlp, w: usize, o: usize) -> (f64, f64) {
    let (mut first, mut rest) = ((0.0, 0usize), (0.0, 0usize));
    for g in labelled {
        for r in 0..g.actions.len() / o {
            let out = decoder.forward(&g.inputs[r * w..(r + 1) * w]);
            let e: f64 = out.iter().zip(&g.actions[r * o..(r + 1) * o]).map(|(a, l)| f64::from(a - l).powi(2)).sum();
            let into = if r < SERVE_ROWS { &mut first } else { &mut rest };
            *into = (into.0 + e, into.1 + 1);
        }
    }
    (first.0 / first.1.max(1) as f64, rest.0 / rest.1.max(1) as f64)
}

/// The labels' nearest-neighbour gap against the decoder's on the serve's approach (rows 0-14)
/// and the rest, about 1200 rows of each, each row against the round's other games.
fn print_ambiguity(labelled: &[LabelledGame], scale: &InputScale, d: &tsl_models::DenseMlp, output: usize) {
    let games: Vec<GameRows> = labelled.iter().map(|g| GameRows { inputs: &g.inputs, labels: &g.actions }).collect();
    let function = |x: &[f32]| d.forward(x);
    let rows: usize = labelled.iter().map(|g| g.actions.len() / output).sum();
    let serves: usize = labelled.iter().map(|g| (g.actions.len() / output).min(SERVE_ROWS)).sum();
    let stride = |n: usize| (n / 1200).max(1);
    for (name, stride, select) in [
        ("first 15 rows", stride(serves), &(|r: usize| r < SERVE_ROWS) as &dyn Fn(usize) -> bool),
        ("the rest", stride(rows - serves), &|r: usize| r >= SERVE_ROWS),
    ] {
        let gap = neighbour_gap(&games, scale, output, &function, stride, select);
        println!(
            "  nearest other game's row, {name}: labels' gap {:.4}, the decoder's {:.4}, distance {:.3} ({} rows)",
            gap.labels, gap.function, gap.distance, gap.queries
        );
    }
}

/// `FAMILY`: a comma list of `up` / `down` (the elbow's sign at the placement), `face` / `tip`.
fn family_from_env() -> Result<impl Fn(&Placement) -> bool + Sync> {
    let wanted: Vec<String> =
        std::env::var("FAMILY").map(|f| f.split(',').map(String::from).collect()).unwrap_or_default();
    for w in &wanted {
        anyhow::ensure!(
            ["up", "down", "face", "tip"].contains(&w.as_str()),
            "FAMILY: up, down, face or tip, not `{w}`"
        );
    }
    Ok(move |p: &Placement| {
        let elbow = tsl_kinematics::wrap_angle(p.start[1]);
        wanted.iter().all(|w| match w.as_str() {
            "up" => elbow > 0.0,
            "down" => elbow < 0.0,
            "face" => p.on_face,
            _ => !p.on_face,
        })
    })
}

fn approach_from_env() -> Result<Approach> {
    Ok(match std::env::var("APPROACH").as_deref() {
        Ok("ramp") => Approach::Ramp,
        Ok(n) => Approach::Lag(n.parse().context("APPROACH: `ramp` or a number of steps")?),
        Err(_) => Approach::Constant,
    })
}

fn reattach_from_env<'a>(student: &'a tsl_envs::Arm, teacher: &'a tsl_envs::Arm) -> Result<Reattach<'a>> {
    Ok(match std::env::var("REATTACH").as_deref() {
        Ok("carried") => Reattach::CarriedAtContacts { student, teacher },
        Ok("every_step") => Reattach::CarriedEveryStep { student, teacher },
        Ok(other) => anyhow::bail!("REATTACH: `carried` or `every_step`, not `{other}`"),
        Err(_) => Reattach::OwnArm,
    })
}

/// `games` games, each on a serve of `seed`'s and under its own codes (a game's N(0, 1) level
/// with the pool's walk around it), labelled on two threads.
fn label_games(
    cfg: &TennisRun,
    student: &str,
    labeller: &Reattached,
    agent: Option<&DecoderAgent>,
    games: usize,
    seed: u64,
) -> Result<Vec<LabelledGame>> {
    let max_steps = cfg.tennis.max_steps;
    let mut serves_env = cfg.teacher_env(games, max_steps)?;
    serves_env.reset(seed, &mut vec![0.0; games * serves_env.obs_dim()]);
    let serves: Vec<TennisState> = (0..games).map(|g| serves_env.state(g)).collect();
    let mut walk = cfg.pool.walk.clone().context("the pool's walk")?;
    if let Ok(std) = std::env::var("WALK_STD") {
        walk.std = std.parse()?;
    }
    let mut rng = Rng::seed_from(seed ^ 0x5a5a);
    let codes: Vec<Vec<f32>> = (0..games)
        .map(|_| {
            let level = rng.normal();
            let mut offset = walk.std * rng.normal();
            let innovation = walk.std * (1.0 - walk.rho * walk.rho).sqrt();
            (0..=max_steps)
                .map(|_| {
                    offset = walk.rho * offset + innovation * rng.normal();
                    (level + offset) as f32
                })
                .collect()
        })
        .collect();
    let half = games.div_ceil(2);
    let chunks: Vec<Result<Vec<LabelledGame>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..games)
            .step_by(half)
            .map(|from| {
                let (serves, codes) = (&serves[from..(from + half).min(games)], &codes[from..(from + half).min(games)]);
                scope.spawn(move || -> Result<Vec<LabelledGame>> {
                    let mut teacher_env = cfg.teacher_env(1, max_steps)?;
                    let (mut student_env, _) = cfg.student_env(student, 1, max_steps)?;
                    let start = student_env.state(0).q;
                    Ok(serves
                        .iter()
                        .zip(codes)
                        .map(|(serve, codes)| {
                            labeller.label_game((&mut teacher_env, &mut student_env), serve, &start, codes, agent)
                        })
                        .collect())
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("a labelling thread")).collect()
    });
    Ok(chunks.into_iter().collect::<Result<Vec<_>>>()?.into_iter().flatten().collect())
}

/// Each player of `tsl eval` plays the teacher and the student on the same 50 serves.
fn evaluate(cfg: &TennisRun, student: &str, teacher: &DecoderAgent, agent: &DecoderAgent) -> Result<()> {
    let max_steps = cfg.tennis.max_steps;
    let mut sweep_env = cfg.teacher_env(cfg.eval.games_per_z, max_steps)?;
    let curve = sweep_z(&mut sweep_env, teacher, &cfg.eval.z_grid(), 1);
    let all: Vec<usize> = (0..EVAL_GAMES).collect();
    for config in cfg.eval.players() {
        let mut env = cfg.teacher_env(EVAL_GAMES, max_steps)?;
        let mut player = Player::new(config.clone(), curve.clone(), &env, 2);
        let kept = play_assisted(&mut env, teacher, &mut player, 3, &all);
        let (mut student_env, _) = cfg.student_env(student, EVAL_GAMES, max_steps)?;
        let mut player = Player::new(config.clone(), curve.clone(), &student_env, 2);
        let played = play_assisted(&mut student_env, agent, &mut player, 3, &all);
        let (t, s): (usize, usize) =
            (kept.scores.iter().map(|s| s.bounces).sum(), played.scores.iter().map(|s| s.bounces).sum());
        println!(
            "{:>10}: teacher {:.1} contacts a game, student {:.1} ({:.3})",
            config.name(),
            t as f64 / EVAL_GAMES as f64,
            s as f64 / EVAL_GAMES as f64,
            s as f64 / t.max(1) as f64
        );
    }
    Ok(())
}
