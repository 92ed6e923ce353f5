//! The evaluation settings every arm task's config shares: the fixed-z measurement (Fig. 10),
//! steering with a hand, and the "no transfer" comparison.

use serde::{Deserialize, Serialize};

use crate::hand::HandConfig;

/// The Fig. 10 measurement: `samples` coinciding starts, `steps` actions of one z from each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalConfig {
    pub samples: usize,
    /// Successive actions with the same z (10 in the paper).
    pub steps: usize,
    /// Pairs drawn in the figures.
    pub examples: usize,
}

/// The steering evaluation: `samples` code sequences of `steps` actions from a simulated hand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringEval {
    pub samples: usize,
    pub steps: usize,
    #[serde(default)]
    pub hand: HandConfig,
}

/// The "no transfer" comparison: the student's own VAE trained on its own IK expert data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectConfig {
    pub enabled: bool,
}

impl Default for DirectConfig {
    fn default() -> Self {
        Self { enabled: true }
    }
}
