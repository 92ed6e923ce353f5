//! A ready posture found from the arm and the region, for an arm whose table gives none.
//!
//! The ready posture is where every start-pair IK begins and what it is pulled towards, so it
//! must hold the gripper over the region's middle, pointing down at the held yaw, on a branch of
//! the IK from which the whole region is reached without crossing a limit. The search: IK onto
//! the middle pose from the middle of the joint ranges and from [`STARTS`] - 1 seeded draws
//! within them; each posture it reaches is kept if IK from it also reaches the region's corners
//! and edge middles; of those, the one whose worst posture (its own and the nine it reaches)
//! keeps the most room to its limits wins. Deterministic: the same arm and region give the same
//! posture on every run.

use serde::{Deserialize, Serialize};
use tsl_kinematics::SpatialChain;
use tsl_rng::Rng;

use crate::placing::place_on;
use crate::region::TableRegion;

/// IK starts tried.
pub const STARTS: usize = 64;

/// A found ready posture, and how the search went (written into the run's records).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoundReady {
    pub q: Vec<f64>,
    /// The smallest distance to a limit, as a share of the joint's range, over the posture and
    /// the postures it reaches at the region's corners and edge middles (0.5: every joint centred).
    pub margin: f64,
    /// Starts whose IK reached the middle pose, and those of them that reached the whole region.
    pub reached_middle: usize,
    pub reached_region: usize,
}

/// The ready posture of `chain` for `region`, or why none was found.
pub fn find_ready(chain: &SpatialChain, region: &TableRegion) -> Result<FoundReady, String> {
    let ranges = sampling_ranges(chain);
    let centre: Vec<f64> = ranges.iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect();
    let mut rng = Rng::seed_from(0);
    let starts = std::iter::once(centre.clone())
        .chain((1..STARTS).map(|_| ranges.iter().map(|&(lo, hi)| rng.uniform(lo, hi)).collect()));
    let middle = region_points(region)[4];
    let (mut reached_middle, mut reached_region) = (0, 0);
    let mut best: Option<(f64, Vec<f64>)> = None;
    for start in starts {
        let Some(q) = solve(chain, region, middle, &start, &centre) else { continue };
        reached_middle += 1;
        let reached: Option<Vec<Vec<f64>>> =
            region_points(region).into_iter().map(|p| solve(chain, region, p, &q, &q)).collect();
        let Some(reached) = reached else { continue };
        reached_region += 1;
        let margin = reached.iter().chain([&q]).map(|p| limit_margin(chain, p)).fold(f64::INFINITY, f64::min);
        if best.as_ref().is_none_or(|(m, _)| margin > *m) {
            best = Some((margin, q));
        }
    }
    match best {
        Some((margin, q)) => Ok(FoundReady { q, margin, reached_middle, reached_region }),
        None => Err(format!(
            "no ready posture found: of {STARTS} IK starts, {reached_middle} put the gripper over the region's middle \
             pointing down, and none of them reaches the whole region from there; give `ready` (rad) in the arm's table"
        )),
    }
}

/// Each joint's range to draw starts from: its limits, or [-pi, pi] for a joint without.
fn sampling_ranges(chain: &SpatialChain) -> Vec<(f64, f64)> {
    let pi = std::f64::consts::PI;
    chain.position_limits().into_iter().map(|(lo, hi)| (lo.max(-pi), hi.min(pi))).collect()
}

/// The region's corners, edge middles and middle, at its height (the middle is index 4).
fn region_points(region: &TableRegion) -> Vec<[f64; 3]> {
    let radii = [region.inner_radius, 0.5 * (region.inner_radius + region.outer_radius), region.outer_radius];
    let (a0, a1) = (region.angle_min_deg.to_radians(), region.angle_max_deg.to_radians());
    let angles = [a0, 0.5 * (a0 + a1), a1];
    radii.iter().flat_map(|r| angles.iter().map(move |a| [r * a.cos(), r * a.sin(), region.z()])).collect()
}

/// IK onto the region's pose at `point` from `start`, pulled towards `rest` in the null space.
fn solve(chain: &SpatialChain, region: &TableRegion, point: [f64; 3], start: &[f64], rest: &[f64]) -> Option<Vec<f64>> {
    let placed = place_on(chain, &region.target(point), start, rest, 500);
    placed.converged.then_some(placed.q)
}

/// The smallest distance of `q` to a limit as a share of that joint's range (joints without
/// limits count 0.5, the most a limited joint can have).
fn limit_margin(chain: &SpatialChain, q: &[f64]) -> f64 {
    chain
        .position_limits()
        .iter()
        .zip(q)
        .map(|(&(lo, hi), &v)| if lo.is_finite() && hi.is_finite() { (v - lo).min(hi - v) / (hi - lo) } else { 0.5 })
        .fold(0.5, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn region() -> TableRegion {
        TableRegion::shipped()
    }

    fn robot(file: &str, base: &str, tip: &str, tool: f64) -> SpatialChain {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots").join(file);
        SpatialChain::from_urdf_file(path, base, tip).unwrap().with_tool([0.0, 0.0, tool], [0.0; 3])
    }

    #[test]
    fn a_found_ready_posture_points_down_over_the_middle_and_reaches_the_region_within_the_limits() {
        let region = region();
        for (chain, name) in [
            (robot("ur5e.urdf", "base_link", "tool0", 0.15), "ur5e"),
            (robot("ur10e.urdf", "base_link", "tool0", 0.15), "ur10e"),
            (robot("gen3.urdf", "base_link", "end_effector_link", 0.12), "gen3"),
        ] {
            let found = find_ready(&chain, &region).unwrap();
            let pose = chain.fk(&found.q).unwrap();
            let middle = region.target(region_points(&region)[4]);
            let miss = (0..3).map(|i| (pose.position[i] - middle.position[i]).powi(2)).sum::<f64>().sqrt();
            assert!(miss < 1e-6, "{name}: the gripper is {miss} m off the region's middle");
            let turn = pose.rotation_error_to(&middle);
            assert!(turn.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-6, "{name}: not pointing down");
            assert!(found.margin > 0.05, "{name}: {found:?}");
            // Some postures over the middle cannot reach the whole region from there.
            assert!(found.reached_region < found.reached_middle, "{name}: {found:?}");
            for p in region_points(&region) {
                assert!(solve(&chain, &region, p, &found.q, &found.q).is_some(), "{name}: misses {p:?}");
            }
            // Deterministic.
            assert_eq!(find_ready(&chain, &region).unwrap(), found);
        }
    }

    #[test]
    fn a_region_out_of_reach_gives_a_one_line_reason() {
        let far = TableRegion { inner_radius: 3.0, outer_radius: 3.5, ..region() };
        let err = find_ready(&robot("ur5e.urdf", "base_link", "tool0", 0.15), &far).unwrap_err();
        assert!(err.contains("no ready posture found") && err.contains("give `ready`") && !err.contains('\n'), "{err}");
    }
}
