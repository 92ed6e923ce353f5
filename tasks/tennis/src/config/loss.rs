//! The settings of the Tennis transfer (`[loss]`, `[pool.pairs]`): the weights and variants of
//! Eq. 13 and how the teacher's visits become start pairs. What they do is in
//! `crate::transfer` (the loss, its clamp and gap terms, the bat points, the pairs).

use serde::{Deserialize, Serialize};

/// Weights of the three terms of Eq. 13 (the paper's are 1, 1, 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisWeights {
    pub position: f64,
    pub orientation: f64,
    pub action: f64,
    /// The student's middle links against the teacher's in posture correspondence (beyond the
    /// paper; only with `pool.pairs.lead`, see `TennisPairConfig::lead`): Eq. 12 on the mean
    /// wrapped angle distance of those links.
    #[serde(default)]
    pub posture: f64,
    /// The gradient the student's step takes through the environment's clamp of its action to
    /// [-1, 1] (the forward pass clamps exactly either way).
    #[serde(default)]
    pub clamp_gradient: ClampGradient,
    /// What the position and orientation terms ask of a pair that starts apart.
    #[serde(default)]
    pub gap: GapTerm,
    /// The point of the bats the position term matches.
    #[serde(default)]
    pub bat_point: BatPoint,
    /// Beyond the paper: at the teacher's strikes, the student's bat surface against the ball's
    /// centre (| |c - P| - r | / L, see `transfer/ball.rs`); 0: off.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub ball_contact: f64,
    /// Beyond the paper: at the teacher's strikes, the ball's velocity after the student's bat
    /// against after the teacher's (m/s, see `transfer/ball.rs`); 0: off.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub ball_velocity: f64,
}

impl TennisWeights {
    /// A description of the first thing wrong.
    pub fn validate(&self) -> Result<(), String> {
        let terms = [self.position, self.orientation, self.action, self.ball_contact, self.ball_velocity];
        if !terms.iter().all(|w| *w >= 0.0 && w.is_finite()) {
            return Err("the term weights must be finite and >= 0".into());
        }
        Ok(())
    }

    /// The loss has the ball terms of `transfer/ball.rs`.
    pub fn on_ball(&self) -> bool {
        self.ball_contact > 0.0 || self.ball_velocity > 0.0
    }
}

fn is_zero(weight: &f64) -> bool {
    *weight == 0.0
}

impl Default for TennisWeights {
    fn default() -> Self {
        Self {
            position: 1.0,
            orientation: 1.0,
            action: 1.0,
            posture: 0.0,
            clamp_gradient: ClampGradient::Zero,
            gap: GapTerm::Keep,
            bat_point: BatPoint::Tip,
            ball_contact: 0.0,
            ball_velocity: 0.0,
        }
    }
}

/// The per-step distance term of the position and orientation parts of Eq. 13.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GapTerm {
    /// Eq. 12, |d_{i+1} - d_i| (`tsl_transfer::tsl_loss`): keep the distance the pair started with.
    #[default]
    Keep,
    /// d_{i+1} (`crate::transfer::loss::closing_loss`, beyond the paper): reach the teacher's next point.
    Close,
}

/// How a clamped action passes the gradient back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClampGradient {
    /// The clamp's own: zero for an action beyond the limit. An output that starts saturated
    /// never learns (measured: the 5R student's one-step bat-tip error stalled at 3.5 cm).
    #[default]
    Zero,
    /// Straight through: the gradient of an unclamped step, so a saturated output is pulled
    /// back (the same 5R student reached 0.42 cm).
    StraightThrough,
}

/// The point of each arm's bat that the position term of Eq. 13 matches; the orientation term
/// matches the bats' angles, so with the point matched the bats lie on one line from it.
///
/// Where the bats differ in length the choice decides which part of the teacher's bat the
/// student's covers. An expert may strike the ball well back from its bat's tip, beyond the whole
/// length of a shorter student's bat held tip to tip; then the wrists matched let the student's
/// bat cover the teacher's strikes. The measurements: docs/method.md, "Tennis: the students, the
/// transfer of Eq. 13" (design 4, the bats' inner ends matched).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BatPoint {
    /// The bat's far end, the arm's effector (the paper's).
    #[default]
    Tip,
    /// The bat's inner end, its last joint: the student's bat lies over the teacher's from there.
    Wrist,
}

/// How start pairs are made from the teacher's visits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisPairConfig {
    /// Gaussian noise (rad) on the student's joints, pulled back onto the teacher's bat pose by IK
    /// so that it survives only in the null space; used for students with more than 3 joints
    /// (a 3-joint arm has no null space for a planar pose).
    pub posture_noise: f64,
    /// A pair counts as unreachable when the student's IK residual, in units of its length L
    /// (the orientation error counting as L per radian), stays above this.
    #[serde(default = "default_reach_tolerance")]
    pub reach_tolerance: f64,
    /// Standard deviation (m) of a random offset of the student's start pose from the teacher's
    /// (0: pairs start together).
    #[serde(default)]
    pub pose_offset: f64,
    /// Along runs of consecutive visits, the student's posture follows on from the previous
    /// pair's (no posture noise then): the postures it reaches while following the teacher.
    #[serde(default)]
    pub track: bool,
    /// The student's posture lies along the teacher's arm (see `shape_posture`), at the pairs
    /// and at the ready pose, instead of its own IK posture.
    #[serde(default)]
    pub shape: bool,
    /// The student's posture is the teacher's in one-to-one correspondence (see
    /// `lead_posture`), at the pairs, at the ready pose and where a replayed student is put back:
    /// a 5R's own joints then tell the 4R teacher's whole posture.
    #[serde(default)]
    pub lead: bool,
}

fn default_reach_tolerance() -> f64 {
    1e-4
}

impl TennisPairConfig {
    /// A description of the first thing wrong.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    pub fn validate(&self) -> Result<(), String> {
        if !(self.posture_noise >= 0.0 && self.reach_tolerance > 0.0 && self.pose_offset >= 0.0) {
            return Err("posture_noise and pose_offset must be >= 0 and reach_tolerance > 0".into());
        }
        Ok(())
    }
}

/// Pairs that start together at the student's IK posture, without noise.
impl Default for TennisPairConfig {
    fn default() -> Self {
        Self {
            posture_noise: 0.0,
            reach_tolerance: default_reach_tolerance(),
            pose_offset: 0.0,
            track: false,
            shape: false,
            lead: false,
        }
    }
}
