//! Seeded whole games of an agent steered by a player, and the z sweep that tells what z does.

use tsl_envs::{StepOutput, VecEnv};
use tsl_kinematics::PlanarChain;

use crate::assistive::agent::DecoderAgent;
use crate::assistive::scripted_players::Player;
use crate::assistive::z_curve::{ZCurve, ZPoint};
use crate::env::{Played, TennisEnv, play_games};

/// Whole games in every slot of `env` (reset with `seed`: the same seed gives every agent the same
/// serves and targets), `agent` steered by `player`; games listed in `record` are kept step by
/// step. The paper's reward only.
pub fn play_assisted(
    env: &mut TennisEnv,
    agent: &DecoderAgent,
    player: &mut Player,
    seed: u64,
    record: &[usize],
) -> Played {
    play_games(env, seed, record, |obs| {
        let z = player.codes(obs, agent);
        agent.act(&z, obs)
    })
}

/// The Fig. 10 of Tennis: `lead` plays the first `steps` steps of every slot of `lead_env`
/// (reset with `seed`) steered by `player`; `follower` then replays the same code sequence in
/// `follow_env` from the same serves. Returns, per step 1..=`steps`, the distance between a point
/// of each bat, `back[0]` (lead) and `back[1]` (follower) back from its tip along the bat (0 and
/// 0: the two bat tips), in every game, `None` from the step either game ended (its ball dropped).
#[allow(clippy::too_many_arguments)]
pub fn replay_codes(
    lead_env: &mut TennisEnv,
    lead: &DecoderAgent,
    player: &mut Player,
    follow_env: &mut TennisEnv,
    follower: &DecoderAgent,
    seed: u64,
    steps: usize,
    back: [f64; 2],
) -> Vec<Vec<Option<f64>>> {
    let games = lead_env.num_envs();
    assert_eq!(follow_env.num_envs(), games, "replay_codes: both envs play the same games");
    let mut lead_codes = Vec::with_capacity(steps);
    let points =
        |env: &mut TennisEnv, agent: &DecoderAgent, back: f64, codes: &mut dyn FnMut(usize, &[f32]) -> Vec<f32>| {
            let chain = PlanarChain::new(env.links().to_vec()).expect("a game's arm is a valid chain");
            let mut obs = vec![0.0; games * env.obs_dim()];
            env.reset(seed, &mut obs);
            let mut out = StepOutput::new(games, env.obs_dim());
            let mut alive = vec![true; games];
            let mut path = Vec::with_capacity(steps);
            for t in 0..steps {
                let z = codes(t, &obs);
                env.step(&agent.act(&z, &obs), &mut out);
                let row: Vec<Option<[f64; 2]>> = (0..games)
                    .map(|g| {
                        alive[g] &= !(out.terminated[g] || out.truncated[g]);
                        alive[g].then(|| chain.point_before_effector(&env.state(g).q, back))
                    })
                    .collect();
                path.push(row);
                obs.copy_from_slice(&out.obs);
            }
            path
        };
    let lead_path = points(lead_env, lead, back[0], &mut |_, obs| {
        let z = player.codes(obs, lead);
        lead_codes.push(z.clone());
        z
    });
    let follow_path = points(follow_env, follower, back[1], &mut |t, _| lead_codes[t].clone());
    lead_path
        .iter()
        .zip(&follow_path)
        .map(|(a, b)| a.iter().zip(b).map(|(p, q)| Some(((*p)?[0] - (*q)?[0]).hypot((*p)?[1] - (*q)?[1]))).collect())
        .collect()
}

/// Plays every slot of `env` once at each z of `grid`, z held for the whole game (the same serves
/// at every z).
pub fn sweep_z(env: &mut TennisEnv, agent: &DecoderAgent, grid: &[f64], seed: u64) -> ZCurve {
    let points = grid
        .iter()
        .map(|&z| {
            let played = play_games(env, seed, &[], |obs| {
                let codes = vec![z as f32; obs.len() / (agent.dof() + 5) * agent.latent_dim()];
                agent.act(&codes, obs)
            });
            ZPoint {
                z,
                impacts: played.scores.iter().flat_map(|s| s.impacts.iter().copied()).collect(),
                bounces: played.scores.iter().map(|s| s.bounces).collect(),
            }
        })
        .collect();
    ZCurve { points }
}

#[cfg(test)]
mod tests {
    use crate::env::TennisConfig;

    use super::*;
    use crate::assistive::agent::test_decoder as decoder;
    use crate::assistive::scripted_players::PlayerConfig;

    fn point(z: f64, impacts: &[f64]) -> ZPoint {
        ZPoint { z, impacts: impacts.to_vec(), bounces: vec![impacts.len()] }
    }

    #[test]
    fn z_for_height_interpolates_the_curve_and_skips_points_without_impacts() {
        let curve =
            ZCurve { points: vec![point(-1.0, &[0.4, 0.6]), point(0.0, &[]), point(1.0, &[1.0]), point(2.0, &[1.2])] };
        // Between z = -1 (mean 0.5) and z = 1 (mean 1.0); the empty point at 0 is left out.
        assert!((curve.z_for_height(0.75) - 0.0).abs() < 1e-12);
        assert!((curve.z_for_height(1.1) - 1.5).abs() < 1e-12);
        // Beyond the ends: the end z.
        assert_eq!(curve.z_for_height(0.1), -1.0);
        assert_eq!(curve.z_for_height(3.0), 2.0);
        // A decreasing curve is inverted too.
        let down = ZCurve { points: vec![point(-1.0, &[1.2]), point(1.0, &[0.4])] };
        assert!((down.z_for_height(0.8) - 0.0).abs() < 1e-12);
        assert_eq!(ZCurve { points: vec![point(0.5, &[])] }.z_for_height(1.0), 0.0);
    }

    /// An agent replaying its own codes on its own arm follows itself exactly, so the distance
    /// between its tip and its wrist (0.25 back along a 4R's bat of 0.25) is the bat's length.
    #[test]
    fn a_replay_measures_the_points_it_is_given() {
        let agent = DecoderAgent::new(decoder(7, 1 + DecoderAgent::state_dim(4), 4), 4).unwrap();
        let env = || {
            let config = TennisConfig { max_steps: 40, ..TennisConfig::default() };
            TennisEnv::new(PlanarChain::new(vec![0.25; 4]).unwrap(), config, 3).unwrap()
        };
        let curve = ZCurve { points: vec![point(-1.0, &[0.5]), point(1.0, &[1.0])] };
        let replay = |back: [f64; 2]| {
            let (mut lead_env, mut follow_env) = (env(), env());
            let mut player = Player::new(PlayerConfig::Const, curve.clone(), &lead_env, 2);
            replay_codes(&mut lead_env, &agent, &mut player, &mut follow_env, &agent, 5, 10, back)
        };
        for (back, want) in [([0.0, 0.0], 0.0), ([0.25, 0.25], 0.0), ([0.0, 0.25], 0.25), ([0.25, 0.0], 0.25)] {
            let path = replay(back);
            assert_eq!(path.len(), 10);
            let measured: Vec<f64> = path.iter().flatten().flatten().copied().collect();
            assert!(!measured.is_empty(), "no game lasted a step");
            for d in measured {
                assert!((d - want).abs() < 1e-9, "points {back:?} back: {d} apart, expected {want}");
            }
        }
    }
}
