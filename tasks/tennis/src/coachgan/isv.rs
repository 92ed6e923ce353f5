//! CoachGAN's data and its test in the game: the ISV samples of recorded expert games, and the
//! interception test of a generator's proposals.

use tsl_envs::{StepOutput, VecEnv};
use tsl_kinematics::{PlanarChain, wrap_angle};
use tsl_rng::Rng;

use crate::coachgan::Proposer;
use crate::env::{RecordedStep, TennisEnv};

/// One bat contact of the expert: the incoming ball's configuration `[x, y, vx, vy]` when it
/// crossed the line, and the ISV, the bat tip's position at the contact.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IsvSample {
    pub ball: [f64; 4],
    pub tip: [f64; 2],
}

/// Whether the ball crossed x = `line_x` towards the arm between positions `before` and `after`.
pub fn crossed(before_x: f64, after: &[f64; 4], line_x: f64) -> bool {
    before_x > line_x && after[0] <= line_x && after[2] < 0.0
}

/// The ISV samples of recorded games of an arm `chain`: each bat contact that follows a crossing
/// of the line (and no wall contact in between) gives one; a ball hit twice counts once.
pub fn isv_samples(games: &[Vec<RecordedStep>], chain: &PlanarChain, line_x: f64) -> Vec<IsvSample> {
    let dof = chain.dof();
    let mut samples = Vec::new();
    for game in games {
        let mut incoming: Option<[f64; 4]> = None;
        for step in game {
            let before_x = f64::from(step.obs[dof]);
            let a = &step.after;
            let ball = [a.ball[0], a.ball[1], a.ball_velocity[0], a.ball_velocity[1]];
            if crossed(before_x, &ball, line_x) {
                incoming = Some(ball);
            }
            if step.wall_contact.is_some() {
                incoming = None;
            }
            if step.bat_contact
                && let Some(ball) = incoming.take()
            {
                samples.push(IsvSample { ball, tip: chain.effector(&a.q) });
            }
        }
    }
    samples
}

/// What the interception test found in each game.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Interception {
    /// The ball crossed the line and the arm got a proposal.
    pub proposed: bool,
    /// The ball then reached the wall.
    pub returned: bool,
}

/// The interception test (one serve per slot of `env`, reset with `seed`): the arm holds still
/// until the served ball crosses the line, then moves at its joint-speed limit to the best of
/// `k` proposals for that ball and stays there. Success: the ball reaches the wall before the
/// game ends.
pub fn intercept(env: &mut TennisEnv, proposer: &Proposer, line_x: f64, k: usize, seed: u64) -> Vec<Interception> {
    let (n, od, dof) = (env.num_envs(), env.obs_dim(), env.dof());
    assert_eq!(proposer.chain.dof(), dof, "the proposer moves the env's arm");
    let (dt, speed) = (env.config().dt, env.config().max_joint_speed);
    let mut obs = vec![0.0; n * od];
    env.reset(seed, &mut obs);
    let mut out = StepOutput::new(n, od);
    let mut rng = Rng::seed_from(seed);
    let mut goal: Vec<Option<Vec<f64>>> = vec![None; n];
    let mut result = vec![Interception::default(); n];
    let mut done = vec![false; n];
    let mut before_x: Vec<f64> = (0..n).map(|g| env.state(g).ball[0]).collect();
    while done.iter().any(|d| !d) {
        let mut actions = vec![0.0f32; n * dof];
        for g in 0..n {
            let s = env.state(g);
            let ball = [s.ball[0], s.ball[1], s.ball_velocity[0], s.ball_velocity[1]];
            if !done[g] && goal[g].is_none() && crossed(before_x[g], &ball, line_x) {
                goal[g] = Some(proposer.propose(&ball, k, &mut rng).q);
                result[g].proposed = true;
            }
            before_x[g] = s.ball[0];
            if let Some(q) = &goal[g] {
                for j in 0..dof {
                    let gap = wrap_angle(q[j] - s.q[j]);
                    actions[g * dof + j] = (gap / (speed * dt)).clamp(-1.0, 1.0) as f32;
                }
            }
        }
        env.step(&actions, &mut out);
        for g in 0..n {
            if done[g] {
                continue;
            }
            if env.info()[g].wall_contact.is_some() {
                result[g].returned = true;
            }
            if result[g].returned || out.terminated[g] || out.truncated[g] {
                done[g] = true;
            }
        }
    }
    result
}
