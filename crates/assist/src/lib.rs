//! The assistive Tennis game (paper, Sect. 6.2 and Fig. 13): a decoder D(z, s) moves the arm and a
//! player gives it the code z, moving it while the game goes on, from what a person sees.
//!
//! - [`DecoderAgent`]: a decoder as a Tennis controller (its state is the joints and the ball;
//!   the wall target P_wall is never its input: z takes its place).
//! - [`Player`]: three scripted players of clearly different skill, who only choose z:
//!   `const` holds one aim for the whole game, `tremor` is that aim with a shaky hand (a random
//!   walk on z), `lookahead` plays every candidate z of a grid forward in a copy of the
//!   simulation every few steps and keeps the best; four hands move z as people do, whatever
//!   the aim: `sweep`, `jumps`, `hold` and a random mixture, `hands`.
//! - [`ZCurve`]: what z does to the impact height (whole games at each z of a grid), the
//!   players' knowledge of an agent and the figure "impact height against z".
//! - [`play_assisted`], [`sweep_z`]: seeded whole games, the same serves for every agent;
//!   [`replay_codes`]: a student replays the codes a player gave the teacher (Fig. 10 of Tennis).
//! - [`live`]: a person steering an agent step by step (Circle and Tennis), the model behind
//!   `tsl play`: inputs in, exact states out, no terminal.
//!
//! Depends on `envs` (the Tennis simulation), `models` (the plain-Rust decoder forward),
//! `kinematics` and `rng`; knows nothing of training.

mod agent;
mod games;
mod hand_players;
pub mod live;
pub mod live_circle;
pub mod live_tennis;
#[cfg(test)]
mod live_tests;
mod players;

pub use agent::DecoderAgent;
pub use games::{ZCurve, ZPoint, play_assisted, replay_codes, sweep_z};
pub use hand_players::{HandKind, HandPlayersConfig, hand_codes};
pub use live::{LiveInput, LiveScene, LiveState, RecordedTick, SESSION_FORMAT, SessionHeader, Tick};
pub use live_circle::{CircleAgent, CircleLive, CircleState};
pub use live_tennis::{LiveGame, TennisLive, TennisLiveState, TennisSeat};
pub use players::{LookaheadConfig, Player, PlayerConfig, TremorConfig};
