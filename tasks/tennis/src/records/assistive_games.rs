//! The record of the assistive games (`records/eval_tennis.json`): what `tsl eval` played, read
//! back by the report and by CoachGAN's comparison with the TSL students.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::NoisePoint;
use crate::assistive::z_curve::ZPoint;

/// Every game of one agent, kept for the figures (`records/eval_tennis.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AgentGames {
    /// Wall contacts of each game, per player.
    pub bounces: BTreeMap<String, Vec<usize>>,
    /// The z sweep: per z, the impact heights and the contacts of each game.
    pub z_sweep: Vec<ZPoint>,
    pub noise: Vec<NoisePoint>,
}

/// What the games measured: per agent (`teacher KIND`, `random init`) and the expert's row.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisEvalRecord {
    pub agents: BTreeMap<String, AgentGames>,
    /// Per `KIND/NAME`: the student replaying the `tremor` player's codes given to its teacher.
    pub tip_distance: BTreeMap<String, TipDistance>,
    pub expert_bounces: Vec<usize>,
    pub players: Vec<String>,
}

/// The median distance / L between teacher and student bat points (`[loss] bat_point`: the tips
/// by default) after 10 and 25 steps of the same codes from the same serves, over the games still
/// in play for both (`None`: none was).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TipDistance {
    pub after_10: Option<f64>,
    pub after_25: Option<f64>,
    /// Games still in play for both at step 10 and at step 25.
    pub games: [usize; 2],
    /// The median distance / L after each of the 25 steps: how the gap grows.
    pub per_step: Vec<Option<f64>>,
}
