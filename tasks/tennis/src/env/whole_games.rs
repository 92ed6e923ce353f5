//! Playing whole games with any policy: the scores evaluation reports (paper reward only) and
//! the step-by-step record that the expert's dataset and the game drawing are made of.

use tsl_envs::{StepOutput, VecEnv};

use super::{TennisEnv, TennisState};

/// One finished game.
#[derive(Debug, Clone, PartialEq)]
pub struct GameScore {
    pub target: f64,
    /// Wall contacts.
    pub bounces: usize,
    /// Heights of the wall contacts, in order.
    pub impacts: Vec<f64>,
    /// Sum of the paper's reward (no training shaping).
    pub paper_return: f64,
    /// Control steps played.
    pub steps: usize,
    /// The game reached the time limit (the ball was still in play).
    pub truncated: bool,
}

/// One control step of a recorded game: the observation the policy saw, the action it took and
/// the state it led to.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedStep {
    pub obs: Vec<f32>,
    pub action: Vec<f32>,
    /// The state after the step (before any reset).
    pub after: TennisState,
    /// Height of a wall contact during the step.
    pub wall_contact: Option<f64>,
    /// The bat struck the ball during the step.
    pub bat_contact: bool,
    /// The step's first bat strike, when `bat_contact`.
    pub bat_strike: Option<super::BatStrike>,
}

/// Everything of one [`play_games`] call.
#[derive(Debug, Clone, PartialEq)]
pub struct Played {
    /// One per game, in game order.
    pub scores: Vec<GameScore>,
    /// Every step of each game whose index was asked for in `record` (same order).
    pub records: Vec<Vec<RecordedStep>>,
}

/// Plays exactly one game in each of `env`'s slots (reset with `seed`) to its end, with the
/// paper's reward. `policy` maps observations `[num_envs, obs_dim]` to actions
/// `[num_envs, action_dim]`. A slot whose game has ended keeps being stepped (the env resets it)
/// but no longer counts, so short games are not over-represented.
///
/// The env's training-reward mode is restored afterwards.
pub fn play_games(
    env: &mut TennisEnv,
    seed: u64,
    record: &[usize],
    mut policy: impl FnMut(&[f32]) -> Vec<f32>,
) -> Played {
    let (n, od, ad) = (env.num_envs(), env.obs_dim(), env.action_dim());
    let training = env.training_reward;
    env.set_training_reward(false);
    let mut obs = vec![0.0; n * od];
    env.reset(seed, &mut obs);
    let mut out = StepOutput::new(n, od);
    let mut scores: Vec<GameScore> = (0..n)
        .map(|g| GameScore {
            target: env.state(g).target,
            bounces: 0,
            impacts: Vec::new(),
            paper_return: 0.0,
            steps: 0,
            truncated: false,
        })
        .collect();
    let mut done = vec![false; n];
    let mut records: Vec<Vec<RecordedStep>> = record.iter().map(|_| Vec::new()).collect();
    // Which slot of `records` each game fills, looked up once rather than on every step.
    let mut slot_of = vec![None; n];
    for (slot, &g) in record.iter().enumerate() {
        slot_of[g] = Some(slot);
    }
    let mut left = n;
    while left > 0 {
        let actions = policy(&obs);
        assert_eq!(actions.len(), n * ad, "play_games: the policy returned a wrong number of actions");
        env.step(&actions, &mut out);
        for (g, score) in scores.iter_mut().enumerate() {
            if done[g] {
                continue;
            }
            let info = env.info()[g];
            score.steps += 1;
            score.paper_return += info.paper_reward;
            if let Some(y) = info.wall_contact {
                score.bounces += 1;
                score.impacts.push(y);
            }
            if let Some(slot) = slot_of[g] {
                records[slot].push(RecordedStep {
                    obs: obs[g * od..(g + 1) * od].to_vec(),
                    action: actions[g * ad..(g + 1) * ad].to_vec(),
                    after: TennisState::from_obs(&out.final_obs[g * od..(g + 1) * od], ad, score.steps, score.bounces),
                    wall_contact: info.wall_contact,
                    bat_contact: info.bat_contact,
                    bat_strike: info.bat_strike,
                });
            }
            if out.terminated[g] || out.truncated[g] {
                score.truncated = out.truncated[g] && !out.terminated[g];
                done[g] = true;
                left -= 1;
            }
        }
        obs.copy_from_slice(&out.obs);
    }
    env.set_training_reward(training);
    Played { scores, records }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::TennisConfig;
    use tsl_kinematics::PlanarChain;

    fn env(games: usize) -> TennisEnv {
        TennisEnv::new(PlanarChain::new(vec![0.25; 4]).unwrap(), TennisConfig::default(), games).unwrap()
    }

    #[test]
    fn a_still_arm_plays_each_slot_once_and_scores_the_paper_reward() {
        let mut env = env(8);
        let all: Vec<usize> = (0..8).collect();
        // A still arm: the served ball meets the bat or falls past it.
        let played = play_games(&mut env, 3, &all, |obs| vec![0.0; obs.len() / 9 * 4]);
        assert_eq!(played.scores.len(), 8);
        let cfg = TennisConfig::default();
        let rw = &cfg.reward;
        for (g, s) in played.scores.iter().enumerate() {
            let rec = &played.records[g];
            assert!(s.steps >= 1 && s.steps <= cfg.max_steps, "game {g}: {} steps", s.steps);
            assert_eq!(rec.len(), s.steps);
            assert_eq!(s.bounces, s.impacts.len());
            assert_eq!(rec.iter().filter(|r| r.wall_contact.is_some()).count(), s.bounces);
            // alpha for each step that ends with the ball up, plus each wall contact's term.
            let air = rec.iter().filter(|r| r.after.ball[1] >= cfg.fail_height).count();
            let wall: f64 =
                s.impacts.iter().map(|y| rw.beta + rw.gamma * (-(y - s.target).abs() / rw.sigma).exp()).sum();
            let expected = rw.alpha * air as f64 + wall;
            assert!((s.paper_return - expected).abs() < 1e-9, "game {g}: {} vs {expected}", s.paper_return);
            // The last step ends the game: the ball is down or out unless time ran out.
            let last = &rec.last().unwrap().after;
            assert_eq!(last.steps, s.steps);
            let out = last.ball[1] < cfg.fail_height || last.ball[0] < cfg.court_x[0] || last.ball[0] > cfg.court_x[1];
            assert_eq!(out, !s.truncated, "game {g}");
        }
        assert!(played.scores.iter().any(|s| !s.truncated), "a still arm should drop some balls");
        // The same seed replays the same games.
        assert_eq!(play_games(&mut env, 3, &all, |obs| vec![0.0; obs.len() / 9 * 4]), played);
    }
}
