//! The ceiling of bat-pose copying in Tennis: an "oracle" student that needs no training.
//!
//! At every step it puts a copy of the 4R teacher at its own bat pose (IK on tip and bat angle,
//! or with the flags the config's `loss.bat_point` and bat angle,
//! warm-started from where the teacher's last action took the copy, so that the copy keeps the
//! teacher's own null-space motion),
//! asks the frozen teacher decoder for its action with the player's z, moves the copy, and drives
//! its own joints by IK to the copy's next bat pose (the environment clamps the speed). A student
//! that matched the teacher's bat perfectly could do no better than this; if the oracle drops the
//! ball, so will any TSL student that matches the bat pose.
//!
//! `cargo run --release -p tsl-tennis --example oracle -- CONFIG RUN_DIR KIND STUDENT
//! [--reattach | --shape | --lead]` (STUDENT a name of the config's `[students]`, or `teacher` for
//! the 4R itself), after `tsl train-teacher`: plays `eval.games` whole games with the `const`
//! player and prints the mean wall contacts per game. The flags rebuild the copy every step from
//! the student's joints alone, as a student without memory would have to:
//! - `--reattach`: IK from the copy's last rebuilt posture (the teacher's null-space motion is lost);
//! - `--shape`: the teacher laid along the student's arm (`tsl_tennis::transfer::pairs::lay_along`), the student
//!   laid along the copy's next posture;
//! - `--lead`: the two postures in one-to-one correspondence (`tsl_tennis::transfer::pairs::lead_posture`), the
//!   student's ready pose too when the config sets `pool.pairs.lead`.

use std::path::Path;

use anyhow::Result;
use tsl_envs::{Arm, StepOutput, VecEnv};
use tsl_kinematics::{IkOptions, IkTarget, PlanarChain};
use tsl_pipeline::Loaded;
use tsl_tennis::TennisRun;
use tsl_tennis::agents::run_teacher_agent;
use tsl_tennis::assistive::scripted_players::{Player, PlayerConfig};
use tsl_tennis::assistive::seeded_games::sweep_z;
use tsl_tennis::env::{TennisEnv, default_posture};
use tsl_tennis::transfer::BatPoint;
use tsl_tennis::transfer::pairs::{lay_along, lead_posture};

fn pose_target(chain: &PlanarChain, q: &[f64]) -> IkTarget {
    IkTarget::Pose {
        position: chain.effector(q),
        orientation: chain.orientation(q),
        orientation_weight: chain.total_length(),
    }
}

/// How the teacher's copy and the student follow each other's bat.
struct Copy {
    teacher: Arm,
    student: Arm,
    point: BatPoint,
    /// `--lead`: the postures in one-to-one correspondence; `--shape`: laid along each other.
    lead: bool,
    shape: bool,
}

impl Copy {
    const TOLERANCE: f64 = 1e-4;

    fn options() -> IkOptions {
        IkOptions { max_iterations: 100, tolerance: 1e-7, ..IkOptions::default() }
    }

    /// The teacher's copy at the student's bat pose (student joints `q`), from `previous`.
    fn teacher_at(&self, q: &[f64], previous: &[f64]) -> Result<Vec<f64>> {
        self.place(&self.student, q, &self.teacher, previous)
    }

    /// The student's joints at the copy's next bat pose (copy joints `next`), from its joints `q`.
    fn student_at(&self, next: &[f64], q: &[f64]) -> Result<Vec<f64>> {
        self.place(&self.teacher, next, &self.student, q)
    }

    /// Arm `to` holding its bat as `from` at `from_q` does (IK from `to_start`); with `--shape`
    /// only what `from`'s own posture shows: `to` laid along its arm.
    fn place(&self, from: &Arm, from_q: &[f64], to: &Arm, to_start: &[f64]) -> Result<Vec<f64>> {
        Ok(if self.lead {
            lead_posture(from, from_q, to, self.point).q
        } else if self.shape {
            lay_along(from, from_q, to, self.point, Self::TOLERANCE)?.q
        } else {
            to.chain.solve_ik_closest(pose_target(&from.chain, from_q), to_start, None, &Self::options())?.q
        })
    }
}

/// The command line: CONFIG RUN_DIR KIND STUDENT and at most one flag.
struct Args<'a> {
    config: &'a str,
    run: &'a str,
    kind: &'a str,
    student: &'a str,
    reattach: bool,
    shape: bool,
    lead: bool,
}

fn parse(args: &[String]) -> Result<Args<'_>> {
    let (config, run, kind, student, mode) = match args {
        [c, r, k, s] => (c, r, k, s, ""),
        [c, r, k, s, flag] if ["--reattach", "--shape", "--lead"].contains(&flag.as_str()) => {
            (c, r, k, s, flag.as_str())
        }
        _ => anyhow::bail!("usage: oracle CONFIG RUN_DIR KIND STUDENT [--reattach | --shape | --lead]"),
    };
    Ok(Args {
        config,
        run,
        kind,
        student,
        reattach: mode == "--reattach",
        shape: mode == "--shape",
        lead: mode == "--lead",
    })
}

/// Adds the step's wall contacts of the games still in play, and marks those that ended.
fn count_contacts(env: &TennisEnv, out: &StepOutput, bounces: &mut [usize], done: &mut [bool]) {
    for g in 0..bounces.len() {
        if done[g] {
            continue;
        }
        if env.info()[g].wall_contact.is_some() {
            bounces[g] += 1;
        }
        if out.terminated[g] || out.truncated[g] {
            done[g] = true;
        }
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let Args { config, run, kind, student, reattach, shape, lead } = parse(&args[1..])?;
    let loaded: Loaded<TennisRun> = Loaded::load(Path::new(config))?;
    let cfg = &loaded.config;
    let teacher = run_teacher_agent(&loaded, Path::new(run), kind)?;
    let games = cfg.eval.games;
    let max_steps = cfg.tennis.max_steps;
    let (mut env, student_speed): (TennisEnv, f64) = if student == "teacher" {
        (cfg.teacher_env(games, max_steps)?, cfg.tennis.max_joint_speed)
    } else {
        (cfg.student_env(student, games, max_steps)?.0, cfg.student_robot(student)?.max_joint_speed)
    };
    let mut sweep_env = cfg.teacher_env(cfg.eval.games_per_z, max_steps)?;
    let curve = sweep_z(&mut sweep_env, &teacher, &cfg.eval.z_grid(), 1);
    let mut player = Player::new(PlayerConfig::Const, curve, &cfg.teacher_env(games, max_steps)?, 2);
    let teacher_arm = cfg.teacher_robot()?.arm;
    let student_arm = if student == "teacher" { teacher_arm.clone() } else { cfg.student_robot(student)?.arm };
    let copy =
        Copy { teacher: teacher_arm, student: student_arm, point: cfg.student_loss(student).bat_point, lead, shape };
    let (nt, ns, dt) = (copy.teacher.dof(), copy.student.dof(), cfg.tennis.dt);
    let teacher_start = cfg.teacher.start_posture.clone().unwrap_or_else(|| default_posture(nt));
    let mut copies: Vec<Vec<f64>> = vec![teacher_start.clone(); games];
    let (od, tod) = (env.obs_dim(), nt + 5);
    let mut obs = vec![0.0; games * od];
    env.reset(3, &mut obs);
    let mut out = StepOutput::new(games, od);
    let (mut bounces, mut done) = (vec![0usize; games], vec![false; games]);
    while done.iter().any(|d| !d) {
        let mut copy_obs = vec![0.0f32; games * tod];
        for g in 0..games {
            let row = &obs[g * od..(g + 1) * od];
            let q: Vec<f64> = row[..ns].iter().map(|&v| f64::from(v)).collect();
            copies[g] = copy.teacher_at(&q, &copies[g])?;
            let c = &mut copy_obs[g * tod..(g + 1) * tod];
            c[..nt].iter_mut().zip(&copies[g]).for_each(|(o, v)| *o = *v as f32);
            c[nt..].copy_from_slice(&row[ns..]);
        }
        let z = player.codes(&copy_obs, &teacher);
        let teacher_actions = teacher.act(&z, &copy_obs);
        let mut actions = vec![0.0f32; games * ns];
        for g in 0..games {
            let speed = cfg.tennis.max_joint_speed;
            let next: Vec<f64> = copies[g]
                .iter()
                .zip(&teacher_actions[g * nt..(g + 1) * nt])
                .map(|(q, a)| q + dt * speed * f64::from(a.clamp(-1.0, 1.0)))
                .collect();
            let q: Vec<f64> = obs[g * od..g * od + ns].iter().map(|&v| f64::from(v)).collect();
            let target = copy.student_at(&next, &q)?;
            // The copy moves as the teacher moves, null space included; the next step's IK only
            // corrects it by what the student's bat missed. With --reattach the copy is put back at
            // the student's bat pose from where it was, losing the teacher's null-space motion.
            if !reattach {
                copies[g] = next;
            }
            for j in 0..ns {
                actions[g * ns + j] = ((target[j] - q[j]) / (dt * student_speed)) as f32;
            }
        }
        env.step(&actions, &mut out);
        count_contacts(&env, &out, &mut bounces, &mut done);
        for (g, copy) in copies.iter_mut().enumerate() {
            if out.terminated[g] || out.truncated[g] {
                *copy = teacher_start.clone();
            }
        }
        obs.copy_from_slice(&out.obs);
    }
    let mean = bounces.iter().sum::<usize>() as f64 / games as f64;
    println!("oracle {kind} -> {student}: {mean:.2} wall contacts per game over {games} games");
    Ok(())
}
