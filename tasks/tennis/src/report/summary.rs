//! `summary.json` of a Tennis run: the output contract other tools read.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use crate::records::NoisePoint;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisSummary {
    pub task: String,
    pub device: String,
    pub seed: u64,
    pub timings_s: TennisTimings,
    pub expert: ExpertRow,
    /// One entry per teacher kind (`paper`, `aim`, ...).
    pub teachers: BTreeMap<String, TeacherRow>,
    /// Whole games every player played with every agent (the same serves for all).
    pub games: usize,
    /// People's games saved by `tsl play --games N --player NAME`, by name; each is also a
    /// player (`person NAME`) in the rows of the agents they played.
    #[serde(default)]
    pub people: BTreeMap<String, crate::people::PersonRow>,
    /// `tsl coachgan --student NAME` results by student, beside the TSL's on the same serves.
    #[serde(default)]
    pub coachgan: BTreeMap<String, CoachGanRow>,
    /// `tsl boost --student NAME` results by student: PPO from the TSL student against PPO from
    /// scratch.
    #[serde(default)]
    pub boost: BTreeMap<String, crate::report::boost::BoostRow>,
}

/// CoachGAN (the paper's Sect. 3) for one student, and the TSL students on the same serves.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CoachGanRow {
    /// Training the student generator against the frozen critic, s.
    pub transfer_s: f64,
    /// Distance from the best of `proposals` proposals to the expert's contact / L, on
    /// `heldout_contacts` held-out contacts: the student, an untrained one, the teacher.
    pub proposal_error_p50: f64,
    pub proposal_error_p90: f64,
    pub random_init_proposal_error_p50: f64,
    pub teacher_proposal_error_p50: f64,
    pub heldout_contacts: usize,
    pub proposals: usize,
    /// Share of `serves` serves whose ball reached the wall when the arm moved to the proposal.
    pub interception: f64,
    pub random_init_interception: f64,
    pub teacher_interception: f64,
    pub serves: usize,
    /// Per teacher kind: the TSL student's transfer time (s) and first-return share on the same
    /// serves (the `const` player).
    pub tsl_transfer_s: BTreeMap<String, f64>,
    pub tsl_first_return: BTreeMap<String, f64>,
    pub expert_first_return: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TennisTimings {
    /// PPO's wall-clock training time, summed over resumed sessions.
    pub expert_training: f64,
    /// Both datasets (clean and DART).
    pub dataset: f64,
    pub teacher: BTreeMap<String, f64>,
    /// Per `KIND/NAME`: playing the teacher for the start pairs, building them and training.
    pub transfer: BTreeMap<String, f64>,
    pub eval: f64,
}

/// The PPO expert on the same serves, given the target P_wall: the reference row of Fig. 13.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExpertRow {
    /// Wall contacts per 30 s game, mean over the games.
    pub mean_bounces: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TeacherRow {
    pub final_reconstruction_loss: f64,
    pub final_kl: f64,
    /// Wall contacts per 30 s game, mean over the player's games.
    pub mean_bounces: BTreeMap<String, f64>,
    /// The same players with a randomly initialised decoder of the same shape.
    pub random_init_mean_bounces: BTreeMap<String, f64>,
    /// Rank correlation between z and the mean impact height over the z grid (whole games at
    /// each z); NaN (written as null) when fewer than two z reached the wall.
    pub z_impact_spearman: Option<f64>,
    /// The highest minus the lowest mean impact height over the grid, m.
    pub z_impact_range_m: Option<f64>,
    /// Contacts per game of the `const` player under actuator noise.
    pub noise_tolerance: Vec<NoisePoint>,
    /// The z sweep itself: mean impact height and contacts per game at each z.
    pub z_curve: Vec<ZCurvePoint>,
    /// This teacher's TSL students.
    pub students: BTreeMap<String, StudentRow>,
}

/// A student of one teacher kind in the same games.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudentRow {
    pub mean_bounces: BTreeMap<String, f64>,
    /// A randomly initialised decoder of the student's shape, with the same players.
    pub random_init_mean_bounces: BTreeMap<String, f64>,
    /// The student's mean contacts / its teacher's, same player and serves (null when the
    /// teacher made none).
    pub retention: BTreeMap<String, Option<f64>>,
    pub z_impact_spearman: Option<f64>,
    /// Mean over the z grid of |student's mean impact height - teacher's| / L, over the z at
    /// which both reached the wall (`z_points_compared`); null when there is none.
    pub z_impact_gap: Option<f64>,
    pub z_points_compared: usize,
    /// Median distance / L between the matched bat points (`[loss] bat_point`, the tips by
    /// default) after 10 and 25 steps of the teacher's recorded codes.
    pub tip_distance: TipDistanceRow,
    pub unreachable_pairs: usize,
    /// The student's joint-speed limit (rad/s).
    pub max_joint_speed: f64,
    /// Rounds of pairs at the student's own replayed states (`[own_states]`, beyond the paper);
    /// 0: the pure TSL.
    pub own_state_rounds: usize,
    /// Median distance / L between the matched bat points when the teacher's pool games are
    /// replayed on the trained student (the ball the teacher's).
    pub replay_gap: Option<f64>,
    pub z_curve: Vec<ZCurvePoint>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TipDistanceRow {
    pub after_10: Option<f64>,
    pub after_25: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ZCurvePoint {
    pub z: f64,
    /// NaN (null) when no ball reached the wall at this z.
    pub mean_impact: Option<f64>,
    pub mean_bounces: f64,
}
