//! The `[coachgan]` table: the CoachGAN baseline's data, widths and training (Sect. 3). The
//! baseline is in `crate::coachgan`.

use serde::{Deserialize, Serialize};
use tsl_models::OptimConfig;

/// The `[coachgan]` table of a Tennis config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoachGanConfig {
    /// x (m) of the line in front of the arm at which the incoming ball's configuration is read.
    pub line_x: f64,
    /// Whole expert games recorded for the ISV data, and other games (other serves) held out.
    pub games: usize,
    pub heldout_games: usize,
    pub noise_dim: usize,
    /// Hidden widths of every generator and of the critic.
    pub hidden: Vec<usize>,
    pub teacher: GanTraining,
    pub student: GanTraining,
    /// K: proposals per ball, the best by the critic is taken.
    pub proposals: usize,
    /// Serves of the interception test.
    pub serves: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GanTraining {
    pub steps: usize,
    pub batch: usize,
    pub optim: OptimConfig,
}

impl CoachGanConfig {
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    pub fn validate(&self) -> Result<(), String> {
        if !(self.line_x > 0.0) {
            return Err("line_x must be > 0 (in front of the arm)".into());
        }
        if self.games == 0 || self.heldout_games == 0 || self.noise_dim == 0 || self.proposals == 0 || self.serves == 0
        {
            return Err("games, heldout_games, noise_dim, proposals and serves must be at least 1".into());
        }
        for (name, t) in [("teacher", &self.teacher), ("student", &self.student)] {
            if t.steps == 0 || t.batch == 0 {
                return Err(format!("{name}: steps and batch must be at least 1"));
            }
        }
        Ok(())
    }
}
