//! The run's context and the records its stages write (each stage's `records/NAME.json`): below
//! both the stages that write them and the summary, figures and report that read them.

use serde::{Deserialize, Serialize};
pub use tsl_arm_task::VaeRecord;

use crate::config::{Arms, Config};
use crate::drift::DriftReport;
use crate::own_states::OwnStateRound;
use crate::steering::SteeringReport;

/// The stages' context: a tabletop run's.
pub type Context = tsl_pipeline::Context<Config>;

/// A run: its context and its arms, loaded from their URDFs.
pub struct Run {
    pub ctx: Context,
    pub arms: Arms,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExpertRecord {
    pub robot: String,
    pub samples: usize,
    pub seconds: f64,
    /// The expert's steps that met a velocity or a position limit.
    pub limit_events: usize,
    /// The teacher's ready posture (rad), and how it was found when its table gave none.
    #[serde(default)]
    pub ready: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub found_ready: Option<crate::ready::FoundReady>,
}

/// A tabletop transfer's record.
pub type TransferRecord = tsl_arm_task::TransferRecord<TransferExtras>;

/// What a tabletop transfer records beside the TSL loss.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TransferExtras {
    /// Start pairs whose student IK missed the teacher's pose (both phases).
    pub unreachable_pairs: usize,
    /// The rounds of pairs at the student's own states (`[own_states]`); their steps follow in
    /// the curves.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub own_state_rounds: Vec<OwnStateRound>,
    /// The student's ready posture (rad), and how it was found when its table gave none.
    #[serde(default)]
    pub ready: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub found_ready: Option<crate::ready::FoundReady>,
    /// Per step: the mean position (mm) and orientation (degrees) errors after the horizon.
    pub position_mm: Vec<f64>,
    pub orientation_deg: Vec<f64>,
}

/// One decoder's reports: fixed z, and steered when the config has `[steering]`.
pub type DecoderEval = tsl_arm_task::DecoderEval<DriftReport, SteeringReport>;

/// A student and its baselines, on identical starts and codes.
pub type StudentEval = tsl_arm_task::StudentEval<DriftReport, SteeringReport>;
