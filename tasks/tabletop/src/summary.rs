//! `summary.json`: the run's numbers in the shape other tools read (the output contract:
//! `students.NAME.{position_mm, position_ratio, orientation_deg, steering, limit_violations,
//! random_init, never_moving, direct_vae}`).

use anyhow::Result;
use serde::{Deserialize, Serialize};
use tsl_report::{Percentiles, percentiles};

use crate::drift::DriftReport;
use crate::steering::SteeringReport;

/// A tabletop run's `summary.json`.
pub type Summary = tsl_arm_task::Summary<TeacherSummary, StudentSummary>;
pub use tsl_arm_task::Timings;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeacherSummary {
    pub robot: String,
    /// The teacher's reach (m), the unit of every `_ratio`.
    pub reach_m: f64,
    pub final_reconstruction_loss: f64,
    pub final_kl: f64,
    /// The expert's steps that met a limit (velocity or position).
    pub expert_limit_events: usize,
}

/// A decoder's errors after the fixed-z actions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseStats {
    pub position_mm: Percentiles,
    /// Position distance / the teacher's reach.
    pub position_ratio: Percentiles,
    pub orientation_deg: Percentiles,
    /// Joint steps (over all samples and actions) whose command exceeded a velocity limit or
    /// that a position limit stopped.
    pub limit_violations: usize,
    pub limit_events: LimitEvents,
    /// Starts whose student IK missed the teacher's pose.
    pub unreachable_starts: usize,
}

/// Position and orientation errors alone: those of a student that never moves (`never_moving`:
/// its start against the teacher's end, what a decoder must beat to have learnt to move at all),
/// and the error part of every [`PoseStats`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseErrors {
    pub position_mm: Percentiles,
    pub position_ratio: Percentiles,
    pub orientation_deg: Percentiles,
}

impl PoseErrors {
    /// The never-moving student's errors of `report`.
    pub fn never_moving(report: &DriftReport, reach: f64) -> Result<Self> {
        Self::of(&report.still_position_m, &report.still_orientation_rad, reach)
    }

    fn of(position_m: &[f64], orientation_rad: &[f64], reach: f64) -> Result<Self> {
        let (mm, ratio, deg) = scaled(position_m, orientation_rad, reach);
        Ok(Self {
            position_mm: percentiles(&mm)?,
            position_ratio: percentiles(&ratio)?,
            orientation_deg: percentiles(&deg)?,
        })
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitEvents {
    pub velocity: usize,
    pub position: usize,
}

impl PoseStats {
    pub fn new(report: &DriftReport, reach: f64) -> Result<Self> {
        let PoseErrors { position_mm, position_ratio, orientation_deg } =
            PoseErrors::of(&report.position_m, &report.orientation_rad, reach)?;
        Ok(Self {
            position_mm,
            position_ratio,
            orientation_deg,
            limit_violations: report.velocity_events + report.position_events,
            limit_events: LimitEvents { velocity: report.velocity_events, position: report.position_events },
            unreachable_starts: report.unreachable_starts,
        })
    }
}

/// Millimetres, fractions of `reach` and degrees.
fn scaled(position_m: &[f64], orientation_rad: &[f64], reach: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        position_m.iter().map(|m| m * 1000.0).collect(),
        position_m.iter().map(|m| m / reach).collect(),
        orientation_rad.iter().map(|r| r.to_degrees()).collect(),
    )
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudentSummary {
    #[serde(flatten)]
    pub tsl: PoseStats,
    pub random_init: PoseStats,
    pub never_moving: PoseErrors,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub direct_vae: Option<PoseStats>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub steering: Option<SteeringSummary>,
    pub samples: usize,
    pub steps: usize,
    /// Start pairs of the transfer whose student IK missed.
    pub unreachable_pairs: usize,
}

/// `students.NAME.steering`: errors after the last steered action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteeringSummary {
    pub steps: usize,
    pub samples: usize,
    /// Share of the paths whose teacher gripper stayed over the region throughout.
    pub in_region_share: f64,
    /// Over the in-region paths (`None` when none stayed in the region).
    pub position_ratio_final: Option<Percentiles>,
    pub orientation_deg_final: Option<Percentiles>,
    /// Over all paths.
    pub all_position_ratio_final: Percentiles,
    /// The TSL student's limit events over the in-region paths, and their share of those paths'
    /// joint steps (the steering bar's measure).
    pub limit_events: LimitEvents,
    pub limit_event_share: f64,
    /// Its limit events over all paths, and their share of all joint steps.
    pub limit_violations: usize,
    pub all_limit_event_share: f64,
    pub random_init_position_ratio_final: Option<Percentiles>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub direct_vae_position_ratio_final: Option<Percentiles>,
}

impl SteeringSummary {
    pub fn new(
        tsl: &SteeringReport,
        random_init: &SteeringReport,
        direct: Option<&SteeringReport>,
        steps: usize,
        reach: f64,
    ) -> Result<Self> {
        let in_region = |r: &SteeringReport| {
            let (_, ratio, _) = scaled(&r.position_m, &r.orientation_rad, reach);
            let inside = r.in_region_only(&ratio);
            if inside.is_empty() { Ok(None) } else { percentiles(&inside).map(Some) }
        };
        let (_, ratio, deg) = scaled(&tsl.position_m, &tsl.orientation_rad, reach);
        let inside_deg = tsl.in_region_only(&deg);
        let (velocity, position, inside_steps) = tsl.events_where(|inside| inside);
        let (all_velocity, all_position, all_steps) = tsl.events_where(|_| true);
        Ok(Self {
            steps,
            samples: tsl.position_m.len(),
            in_region_share: tsl.in_region_share(),
            position_ratio_final: in_region(tsl)?,
            orientation_deg_final: if inside_deg.is_empty() { None } else { Some(percentiles(&inside_deg)?) },
            all_position_ratio_final: percentiles(&ratio)?,
            limit_events: LimitEvents { velocity, position },
            limit_event_share: (velocity + position) as f64 / inside_steps.max(1) as f64,
            limit_violations: all_velocity + all_position,
            all_limit_event_share: (all_velocity + all_position) as f64 / all_steps.max(1) as f64,
            random_init_position_ratio_final: in_region(random_init)?,
            direct_vae_position_ratio_final: direct.map(in_region).transpose()?.flatten(),
        })
    }
}
