//! Steering for seconds in a planar run (beyond the paper): the summary block of each student
//! and the figure of the effector distance against time.

use anyhow::Result;
use serde::{Deserialize, Serialize};
use tsl_report::{Percentiles, Series, line_chart, percentiles};

use crate::records::StudentEval;
use crate::steering::SteeringReport;

/// One student's steering reports and its baselines', on identical starts and code sequences.
pub struct SteeringEvals<'a> {
    pub tsl: &'a SteeringReport,
    pub random_init: &'a SteeringReport,
    pub direct: Option<&'a SteeringReport>,
}

impl<'a> SteeringEvals<'a> {
    /// The student's, when the config has `[steering]`.
    pub fn of(e: &'a StudentEval) -> Option<Self> {
        e.steering().map(|(tsl, random_init, direct)| Self { tsl, random_init, direct })
    }
}

/// `summary.json`'s `students.NAME.steering`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteeringSummary {
    pub steps: usize,
    pub samples: usize,
    /// Effector distance / L after the last action, over all paths.
    pub distance_ratio_final: Percentiles,
    /// Share of the paths whose teacher effector stayed in the task region throughout.
    pub in_region_share: f64,
    /// The same over the in-region paths; `None` when no path stayed in the region.
    pub in_region_distance_ratio_final: Option<Percentiles>,
    pub null_space_share: NullSpaceShare,
    /// In-region p50 and p99 after each action (1..=steps).
    pub in_region_by_step: ByStep,
    pub random_init_distance_ratio_final: Percentiles,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub direct_vae_distance_ratio_final: Option<Percentiles>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NullSpaceShare {
    pub teacher: f64,
    pub student: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ByStep {
    pub p50: Vec<f64>,
    pub p99: Vec<f64>,
}

/// Percentiles of the in-region paths after each action; `None` where no path stayed inside.
fn in_region_by_step(report: &SteeringReport) -> Vec<Option<Percentiles>> {
    (1..=report.distance_ratio.len()).map(|t| percentiles(&report.in_region_at(t)).ok()).collect()
}

impl SteeringSummary {
    pub fn new(e: SteeringEvals) -> Result<Self> {
        let by_step = in_region_by_step(e.tsl);
        let at = |f: fn(&Percentiles) -> f64| by_step.iter().map(|p| p.as_ref().map_or(f64::NAN, f)).collect();
        Ok(Self {
            steps: e.tsl.distance_ratio.len(),
            samples: e.tsl.in_region.len(),
            distance_ratio_final: percentiles(&e.tsl.final_distances(false))?,
            in_region_share: e.tsl.in_region_share(),
            in_region_distance_ratio_final: percentiles(&e.tsl.final_distances(true)).ok(),
            null_space_share: NullSpaceShare {
                teacher: e.tsl.null_space_share_teacher,
                student: e.tsl.null_space_share_student,
            },
            in_region_by_step: ByStep { p50: at(|p| p.p50), p99: at(|p| p.p99) },
            random_init_distance_ratio_final: percentiles(&e.random_init.final_distances(false))?,
            direct_vae_distance_ratio_final: e.direct.map(|d| percentiles(&d.final_distances(false))).transpose()?,
        })
    }
}

/// The figure: in-region p50 and p90 of the distance against time for the TSL student, the
/// random initialisation and the direct VAE (log scale: they lie orders of magnitude apart).
pub fn steering_chart(name: &str, e: &SteeringEvals<'_>, dt: f64) -> Result<String> {
    let mut series = Vec::new();
    for (label, report) in [("TSL", Some(e.tsl)), ("random init", Some(e.random_init)), ("direct VAE", e.direct)] {
        let Some(report) = report else { continue };
        let steps = in_region_by_step(report);
        for (quantile, pick) in [("p50", (|p: &Percentiles| p.p50) as fn(&Percentiles) -> f64), ("p90", |p| p.p90)] {
            let points =
                steps.iter().enumerate().filter_map(|(i, p)| Some(((i + 1) as f64 * dt, pick(p.as_ref()?)))).collect();
            series.push(Series { name: format!("{label} {quantile}"), points });
        }
    }
    let title = format!("{name}: effector distance while z is steered (in-region paths)");
    Ok(line_chart(&title, "time (s)", "distance / L", &series, true)?)
}
