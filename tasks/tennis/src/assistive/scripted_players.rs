//! Scripted players: they choose z only, from what a person sees of the game (the ball's position
//! and velocity, the arm and bat, the target on the wall) and from what they learned of the agent
//! (its [`ZCurve`]: which z sends the ball how high).
//!
//! - `const`: asks for one aim for the whole game, the z whose impact height is nearest the
//!   game's target on the agent's curve.
//! - `tremor`: the same aim held by a shaky hand: z = aim + x_t, with x an AR(1) random walk
//!   x_{t+1} = rho x_t + s e_t (e_t ~ N(0, 1)), whose stationary spread is `std`.
//! - `lookahead`: every `every` steps it plays each z of a grid forward `horizon` steps in a copy
//!   of the simulation (the person's mental model of the ball) and keeps the best: a dropped ball
//!   scores `drop_penalty`, each wall impact 1 + `accuracy` exp(-|impact - target| / `scale`);
//!   ties go to the z nearest the aim.
//! - `sweep`, `jumps`, `hold`, `hands`: hands that move z as people do, whatever the aim
//!   (`hand_players.rs`).

use tsl_envs::StepOutput;
use tsl_envs::VecEnv;
use tsl_kinematics::PlanarChain;
use tsl_rng::Rng;

use crate::assistive::agent::DecoderAgent;
use crate::assistive::hand_players::hand_codes;
use crate::assistive::z_curve::ZCurve;
pub use crate::config::players::{HandKind, HandPlayersConfig, LookaheadConfig, PlayerConfig, TremorConfig};
use crate::env::{TennisEnv, TennisState};

/// A player of `games` games at once: one code per game and step.
pub struct Player {
    config: PlayerConfig,
    curve: ZCurve,
    offsets: Vec<f64>,
    rng: Rng,
    chosen: Vec<f32>,
    steps: usize,
    planner: Option<Planner>,
    /// A hand player's codes, per game and step, drawn when the player is made.
    scripts: Vec<Vec<f64>>,
}

impl Player {
    /// A player who knows `curve` of the agent it plays with; `env` is the game it plays (its
    /// copy of the simulation has the same arm and constants). Seeded, so games replay.
    pub fn new(config: PlayerConfig, curve: ZCurve, env: &TennisEnv, seed: u64) -> Self {
        let games = env.num_envs();
        let planner = match &config {
            PlayerConfig::Lookahead(c) => Some(Planner::new(c, env, games)),
            _ => None,
        };
        let mut rng = Rng::seed_from(seed);
        let scripts = match &config {
            PlayerConfig::Hand(kind, c) => {
                let (steps, dt) = (env.config().max_steps, env.config().dt);
                (0..games).map(|_| hand_codes(*kind, c, steps, dt, &mut rng)).collect()
            }
            _ => Vec::new(),
        };
        Self { config, curve, offsets: vec![0.0; games], rng, chosen: vec![0.0; games], steps: 0, planner, scripts }
    }

    /// The codes `[games, 1]` for the observations `obs` (`[games, dof + 5]`, the target last).
    pub fn codes(&mut self, obs: &[f32], agent: &DecoderAgent) -> Vec<f32> {
        assert_eq!(agent.latent_dim(), 1, "the scripted players steer a 1-D code");
        let od = agent.dof() + 5;
        let aims: Vec<f64> = obs.chunks_exact(od).map(|row| self.curve.z_for_height(f64::from(row[od - 1]))).collect();
        let codes = match &self.config {
            PlayerConfig::Const => aims.iter().map(|&z| z as f32).collect(),
            PlayerConfig::Tremor(t) => {
                let step = t.std * (1.0 - t.rho * t.rho).max(0.0).sqrt();
                self.offsets
                    .iter_mut()
                    .zip(&aims)
                    .map(|(x, &aim)| {
                        *x = t.rho * *x + step * self.rng.normal();
                        (aim + *x) as f32
                    })
                    .collect()
            }
            PlayerConfig::Lookahead(c) => {
                if self.steps.is_multiple_of(c.every.max(1)) {
                    let planner = self.planner.as_mut().expect("a lookahead player has a planner");
                    self.chosen = planner.choose(c, obs, &aims, agent);
                }
                self.chosen.clone()
            }
            PlayerConfig::Hand(..) => {
                self.scripts.iter().map(|codes| codes[self.steps.min(codes.len() - 1)] as f32).collect()
            }
        };
        self.steps += 1;
        codes
    }
}

/// The copy of the simulation a `lookahead` player plans in: one game per (game, candidate).
struct Planner {
    sim: TennisEnv,
    out: StepOutput,
    candidates: Vec<f32>,
}

impl Planner {
    fn new(config: &LookaheadConfig, env: &TennisEnv, games: usize) -> Self {
        let k = config.candidates.max(1);
        let chain = PlanarChain::new(env.links().to_vec()).expect("the game's arm is a valid chain");
        let mut task = env.config().clone();
        // The plan is never cut by the game clock.
        task.max_steps = usize::MAX;
        let sim = TennisEnv::new(chain, task, games * k).expect("the game's own config is valid");
        let [lo, hi] = config.z_range;
        let candidates =
            (0..k).map(|i| if k == 1 { lo } else { lo + (hi - lo) * i as f64 / (k - 1) as f64 } as f32).collect();
        let (n, od) = (sim.num_envs(), sim.obs_dim());
        Self { sim, out: StepOutput::new(n, od), candidates }
    }

    fn choose(&mut self, c: &LookaheadConfig, obs: &[f32], aims: &[f64], agent: &DecoderAgent) -> Vec<f32> {
        let (dof, k) = (agent.dof(), self.candidates.len());
        let od = dof + 5;
        let games = obs.len() / od;
        let mut sim_obs = vec![0.0f32; games * k * od];
        let mut codes = vec![0.0f32; games * k];
        for (g, row) in obs.chunks_exact(od).enumerate() {
            // The player sees the game at the observation's f32 precision.
            let state = TennisState::from_obs(row, dof, 0, 0);
            for (j, &z) in self.candidates.iter().enumerate() {
                let slot = g * k + j;
                self.sim.set_state(slot, &state);
                sim_obs[slot * od..(slot + 1) * od].copy_from_slice(row);
                codes[slot] = z;
            }
        }
        let mut score = vec![0.0f64; games * k];
        let mut alive = vec![true; games * k];
        for _ in 0..c.horizon {
            let actions = agent.act(&codes, &sim_obs);
            self.sim.step(&actions, &mut self.out);
            for (slot, info) in self.sim.info().iter().enumerate() {
                if !alive[slot] {
                    continue;
                }
                if let Some(y) = info.wall_contact {
                    let target = f64::from(obs[(slot / k) * od + od - 1]);
                    score[slot] += 1.0 + c.accuracy * (-(y - target).abs() / c.scale).exp();
                }
                if self.out.terminated[slot] {
                    score[slot] += c.drop_penalty;
                    alive[slot] = false;
                }
            }
            sim_obs.copy_from_slice(&self.out.obs);
        }
        (0..games)
            .map(|g| {
                let near_aim = |j: usize| (f64::from(self.candidates[j]) - aims[g]).abs();
                let best = (0..k)
                    .min_by(|&a, &b| {
                        score[g * k + b].total_cmp(&score[g * k + a]).then(near_aim(a).total_cmp(&near_aim(b)))
                    })
                    .expect("at least one candidate");
                self.candidates[best]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assistive::agent::test_decoder;
    use crate::assistive::z_curve::ZPoint;
    use crate::env::TennisConfig;

    fn agent() -> DecoderAgent {
        DecoderAgent::new(test_decoder(3, 9, 4), 4).unwrap()
    }

    /// z -> impact height 0.8 + 0.2 z, so the aim for a target t is (t - 0.8) / 0.2.
    fn curve() -> ZCurve {
        let point = |z: f64| ZPoint { z, impacts: vec![0.8 + 0.2 * z], bounces: vec![1] };
        ZCurve { points: vec![point(-2.0), point(0.0), point(2.0)] }
    }

    fn env(games: usize) -> TennisEnv {
        TennisEnv::new(PlanarChain::new(vec![0.25; 4]).unwrap(), TennisConfig::default(), games).unwrap()
    }

    fn obs_with_targets(targets: &[f32]) -> Vec<f32> {
        targets.iter().flat_map(|&t| [0.9f32, -0.4, -0.4, -0.4, 1.1, 1.2, -1.5, 0.5, t]).collect()
    }

    #[test]
    fn const_holds_the_aim_of_each_games_target() {
        let (agent, env) = (agent(), env(2));
        let mut p = Player::new(PlayerConfig::Const, curve(), &env, 1);
        let obs = obs_with_targets(&[1.0, 0.6]);
        for _ in 0..3 {
            let z = p.codes(&obs, &agent);
            assert!((z[0] - 1.0).abs() < 1e-6 && (z[1] + 1.0).abs() < 1e-6, "{z:?}");
        }
    }

    #[test]
    fn tremor_wanders_around_the_aim_with_its_spread() {
        let (agent, env) = (agent(), env(1));
        let config = TremorConfig { std: 0.4, rho: 0.9 };
        let mut p = Player::new(PlayerConfig::Tremor(config), curve(), &env, 7);
        let obs = obs_with_targets(&[1.0]);
        let offsets: Vec<f64> = (0..20_000).map(|_| f64::from(p.codes(&obs, &agent)[0]) - 1.0).collect();
        let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
        let std = (offsets.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / offsets.len() as f64).sqrt();
        assert!(mean.abs() < 0.05 && (std - 0.4).abs() < 0.05, "mean {mean}, std {std}");
        // Correlated from step to step, as a hand is.
        let lag1: f64 = offsets.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (offsets.len() - 1) as f64;
        assert!((lag1 / (std * std) - 0.9).abs() < 0.05, "lag-1 correlation {}", lag1 / (std * std));
    }

    #[test]
    fn lookahead_chooses_from_its_grid_and_holds_between_choices() {
        let (agent, env) = (agent(), env(2));
        let config = LookaheadConfig { candidates: 5, every: 3, horizon: 8, ..LookaheadConfig::default() };
        let grid = [-2.5f32, -1.25, 0.0, 1.25, 2.5];
        let mut p = Player::new(PlayerConfig::Lookahead(config), curve(), &env, 1);
        let obs = obs_with_targets(&[1.0, 0.6]);
        let z0 = p.codes(&obs, &agent);
        assert!(z0.iter().all(|z| grid.contains(z)), "{z0:?}");
        assert_eq!(p.codes(&obs, &agent), z0);
        assert_eq!(p.codes(&obs, &agent), z0);
    }
}
