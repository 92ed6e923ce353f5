//! The Tennis students of a run's config (`[transfer]`, `[loss]`, `[pool]`, `[students.NAME]`):
//! their bodies and joint-speed limits, the TSL task of each, and the games they play.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_envs::Arm;
use tsl_transfer::{GradientKind, HandConfig};

use super::TennisRun;
use super::loss::{BatPoint, TennisPairConfig, TennisWeights};
use super::players::TremorConfig;
use crate::env::default_posture;

/// A student robot: `[students.3r] links = [...], max_joint_speed = 5.0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisStudent {
    pub links: Vec<f64>,
    /// Joint speed (rad/s) of a full action, as `tennis.max_joint_speed` is the teacher's.
    pub max_joint_speed: f64,
    /// The point of the bats this student's position term matches, instead of `[loss]
    /// bat_point` (a bat longer than the teacher's covers its strikes with the tips matched).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bat_point: Option<BatPoint>,
}

/// `[pool]`: the teacher's visits the start pairs are made of. The frozen teacher plays `games`
/// whole games, each with one code z ~ N(0, 1) held (the TSL's code distribution, Eq. 6) unless
/// `hold_steps` or `walk` change it; every `every`-th step of a game that has `horizon` more
/// steps is a visit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisPool {
    pub games: usize,
    pub every: usize,
    /// Steps after which each game's z is drawn afresh (0, the default: held for the game).
    #[serde(default)]
    pub hold_steps: usize,
    /// An AR(1) offset added to z at every step, as a hand on the stick moves it (none by
    /// default): `walk = { std = 0.4, rho = 0.95 }`.
    #[serde(default)]
    pub walk: Option<TremorConfig>,
    /// Beyond the paper: a hand on the stick (`tsl_transfer::HandConfig`) that gives the codes of
    /// a share `hand_share` of the games instead, sweeping, holding and jumping as people do.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<HandConfig>,
    /// The share of the games the hand plays (the last ones), in [0, 1].
    #[serde(default, skip_serializing_if = "is_zero")]
    pub hand_share: f64,
    /// `[pool.pairs]`: how each visit becomes a pair (`tsl_tennis::transfer::TennisPairConfig`).
    pub pairs: TennisPairConfig,
}

/// Left out of the serialised config at its default, so configs without a hand keep their hash.
fn is_zero(share: &f64) -> bool {
    *share == 0.0
}

impl TennisPool {
    /// Games of `count` the hand plays: the last ones.
    pub fn hand_games(&self, count: usize) -> usize {
        if self.hand.is_some() { (self.hand_share * count as f64).round() as usize } else { 0 }
    }
}

/// `[own_states]`, beyond the paper (the paper's student never moves before it is trained): after
/// the TSL on the teacher's pairs, `rounds` rounds each replay the pool's teacher games on the
/// current student (`transfer::own_states::shadow_games`), add a pair at every `every`-th state it reaches
/// (put back on the teacher's bat beyond `max_gap` L), and train it `steps` more steps on all pairs
/// so far.
/// `rounds = 0` (the default) is the pure TSL.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OwnStates {
    pub rounds: usize,
    pub steps: usize,
    pub every: usize,
    pub max_gap: f64,
    /// Teacher games replayed each round: the first `games` of the pool's (0, the default: all).
    /// Each replay steps every game's student once per step, so this sets a round's cost.
    #[serde(default)]
    pub games: usize,
    /// Each round after the first replays new teacher games (new serves and codes, the same
    /// `[pool]` settings) instead of the pool's.
    #[serde(default)]
    pub fresh_games: bool,
    /// Which teacher state labels each pair (`tsl_transfer::OwnStateLabel`).
    #[serde(default)]
    pub label: OwnStateLabelKind,
}

/// `[own_states] label`: `"recorded"`, the teacher's state at the same step of its game (the pair
/// starts apart), or `"reattached"`, the teacher put at the posture corresponding to the
/// student's own (needs `[pool.pairs] lead`) and decoded on from there (the pair starts together).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OwnStateLabelKind {
    #[default]
    Recorded,
    Reattached,
}

impl Default for OwnStates {
    fn default() -> Self {
        Self {
            rounds: 0,
            steps: 1000,
            every: 1,
            max_gap: 0.1,
            games: 0,
            fresh_games: false,
            label: OwnStateLabelKind::Recorded,
        }
    }
}

/// The rest radius of a Tennis arm's IK posture, as a fraction of its length: the ready pose's
/// bat lies about this far from the base.
const REST_REACH: f64 = 0.75;

impl TennisRun {
    pub(crate) fn validate_students(&self) -> Result<()> {
        self.transfer.validate().map_err(|e| anyhow::anyhow!("[transfer]: {e}"))?;
        let p = &self.pool;
        if p.games == 0 || p.every == 0 {
            bail!("[pool]: games and every must be at least 1");
        }
        if let Some(w) = &p.walk {
            #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the check too
            if !(w.std >= 0.0 && w.rho.abs() < 1.0) {
                bail!("[pool] `walk`: expected std >= 0 and -1 < rho < 1, got std {} and rho {}", w.std, w.rho);
            }
        }
        if let Some(h) = &p.hand {
            h.validate().map_err(|m| anyhow::anyhow!("[pool.hand] {m}"))?;
        }
        if !(0.0..=1.0).contains(&p.hand_share) || (p.hand_share > 0.0 && p.hand.is_none()) {
            bail!(
                "[pool] `hand_share`: expected a share in [0, 1] of the games, with a [pool.hand], got {}",
                p.hand_share
            );
        }
        let o = &self.own_states;
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the check too
        if o.steps == 0 || o.every == 0 || !(o.max_gap > 0.0) {
            bail!("[own_states]: steps and every must be at least 1 and max_gap > 0");
        }
        if o.games > p.games {
            bail!("[own_states] `games`: {} replayed games, but [pool] plays only {}", o.games, p.games);
        }
        if o.rounds > 0 && o.label == OwnStateLabelKind::Reattached && !self.pool.pairs.lead {
            bail!("[own_states] `label`: \"reattached\" needs the posture correspondence, [pool.pairs] lead = true");
        }
        let l = &self.loss;
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the check too
        if !(l.ball_contact >= 0.0
            && l.ball_velocity >= 0.0
            && l.ball_contact.is_finite()
            && l.ball_velocity.is_finite())
        {
            bail!("[loss] `ball_contact`, `ball_velocity`: expected weights >= 0");
        }
        if l.on_ball() && self.transfer.gradient == GradientKind::Analytic {
            bail!("[loss] `ball_velocity`: the ball terms need [transfer] gradient = \"autodiff\"");
        }
        if l.on_ball() && o.rounds > 0 && o.label == OwnStateLabelKind::Reattached {
            bail!(
                "[loss] `ball_velocity`: the ball terms need [own_states] label = \"recorded\" (the teacher's strikes)"
            );
        }
        for (name, s) in &self.students {
            if !(s.max_joint_speed.is_finite() && s.max_joint_speed > 0.0) {
                bail!("[students.{name}] `max_joint_speed`: expected a speed > 0 (rad/s), got {}", s.max_joint_speed);
            }
            Self::arm(name, &s.links, &format!("students.{name}"))?;
        }
        Self::arm(&self.teacher.robot, &self.teacher.links, "teacher")?;
        self.loss.validate().map_err(|e| anyhow::anyhow!("[loss]: {e}"))?;
        self.pool.pairs.validate().map_err(|e| anyhow::anyhow!("[pool.pairs]: {e}"))?;
        Ok(())
    }

    /// The arm `name` of links `links`, from table `table` (for errors).
    pub(crate) fn arm(name: &str, links: &[f64], table: &str) -> Result<Arm> {
        let length: f64 = links.iter().sum();
        Arm::new(name, links.to_vec(), None, REST_REACH * length, 1.0)
            .map_err(|e| anyhow::anyhow!("[{table}] `links`: {e}"))
    }

    /// The loss weights of student `name`: `[loss]`, with the student's own `bat_point` if it
    /// has one.
    pub fn student_loss(&self, name: &str) -> TennisWeights {
        let own = self.students.get(name).and_then(|s| s.bat_point);
        TennisWeights { bat_point: own.unwrap_or(self.loss.bat_point), ..self.loss.clone() }
    }

    /// The teacher's joints at each serve.
    pub(crate) fn teacher_ready(&self) -> Vec<f64> {
        self.teacher.start_posture.clone().unwrap_or_else(|| default_posture(self.teacher.links.len()))
    }
}
