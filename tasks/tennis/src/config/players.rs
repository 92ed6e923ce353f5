//! The settings of the players of the assistive games (`[eval]`'s `tremor`, `lookahead` and
//! `hands`, and which player each is). The players themselves are in `crate::assistive`.

use serde::{Deserialize, Serialize};

/// The shaky hand of `tremor` (`[eval.tremor]` of a Tennis config).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TremorConfig {
    /// Stationary standard deviation of the hand's offset from the aim, in z units.
    pub std: f64,
    /// Correlation of the offset from one step (20 ms) to the next.
    pub rho: f64,
}

impl Default for TremorConfig {
    fn default() -> Self {
        Self { std: 0.4, rho: 0.95 }
    }
}

/// The planner of `lookahead` (`[eval.lookahead]` of a Tennis config).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookaheadConfig {
    /// Candidate codes, evenly spaced over `[lo, hi]`.
    pub z_range: [f64; 2],
    pub candidates: usize,
    /// Steps between two choices (the chosen z is held in between).
    pub every: usize,
    /// Steps each candidate is played forward.
    pub horizon: usize,
    pub drop_penalty: f64,
    /// Weight and length scale (m) of the accuracy bonus of an impact.
    pub accuracy: f64,
    pub scale: f64,
}

impl Default for LookaheadConfig {
    fn default() -> Self {
        Self {
            z_range: [-2.5, 2.5],
            candidates: 11,
            every: 5,
            horizon: 30,
            drop_penalty: -10.0,
            accuracy: 0.5,
            scale: 0.2,
        }
    }
}

/// Which player, with its settings.
#[derive(Debug, Clone, PartialEq)]
pub enum PlayerConfig {
    Const,
    Tremor(TremorConfig),
    Lookahead(LookaheadConfig),
    Hand(HandKind, HandPlayersConfig),
}

impl PlayerConfig {
    /// The player's name in reports: `const`, `tremor`, `lookahead`, or a hand's name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Const => "const",
            Self::Tremor(_) => "tremor",
            Self::Lookahead(_) => "lookahead",
            Self::Hand(kind, _) => kind.name(),
        }
    }
}

/// `[eval.hands]` of a Tennis config: the range and pace of the hand players.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandPlayersConfig {
    /// The codes a hand reaches, z units.
    pub z_range: [f64; 2],
    /// Slowest and fastest sweep, z units per second.
    pub sweep_speed: [f64; 2],
    /// Shortest and longest time a level (or a piece of `hands`) is held, s.
    pub hold_s: [f64; 2],
}

impl Default for HandPlayersConfig {
    fn default() -> Self {
        Self { z_range: [-2.0, 2.0], sweep_speed: [0.25, 2.0], hold_s: [0.5, 4.0] }
    }
}

impl HandPlayersConfig {
    /// A description of the first thing wrong, naming the field.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    pub fn validate(&self) -> Result<(), String> {
        let ordered = |[lo, hi]: [f64; 2]| lo.is_finite() && hi.is_finite() && lo <= hi;
        if !(ordered(self.z_range) && self.z_range[0] < self.z_range[1]) {
            return Err("z_range must be [lowest, highest] with lowest < highest".into());
        }
        if !(ordered(self.sweep_speed) && self.sweep_speed[0] > 0.0) {
            return Err("sweep_speed must be [slowest, fastest] z units per second, both > 0".into());
        }
        if !(ordered(self.hold_s) && self.hold_s[0] > 0.0) {
            return Err("hold_s must be [shortest, longest] seconds, both > 0".into());
        }
        Ok(())
    }
}

/// Which hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HandKind {
    Sweep,
    Jumps,
    Hold,
    Hands,
}

impl HandKind {
    pub const ALL: [HandKind; 4] = [Self::Sweep, Self::Jumps, Self::Hold, Self::Hands];

    pub fn name(self) -> &'static str {
        match self {
            Self::Sweep => "sweep",
            Self::Jumps => "jumps",
            Self::Hold => "hold",
            Self::Hands => "hands",
        }
    }
}
