//! What a planar task gives: its region of the plane, in which the effector moves, and how it
//! is drawn.

use tsl_assist::Window;
use tsl_envs::{Arm, ArmError};
use tsl_report::Arc;
use tsl_rng::Rng;

/// A planar task's region and control period. Lengths are fractions of the arm's total length
/// L; a method with `l` scales them to an arm of length `l`.
pub trait PlanarRegion: Clone + std::fmt::Debug + PartialEq + Send + Sync + 'static {
    /// The task's name: the configs' `task` value and the table that holds the region.
    const NAME: &'static str;
    /// The name as a title ("Circle").
    const TITLE: &'static str;

    /// A description of the first thing wrong, naming the field.
    fn validate(&self) -> Result<(), String>;
    /// The control period (s).
    fn dt(&self) -> f64;
    /// The distance from the base where rest postures should reach, in units of L.
    fn middle_radius(&self) -> f64;
    /// A point of the region drawn from the task's start distribution, for an arm of length `l`.
    fn sample_point(&self, l: f64, rng: &mut Rng) -> [f64; 2];
    /// Whether `p` lies in the region (boundary included), for an arm of length `l`.
    fn contains(&self, p: [f64; 2], l: f64) -> bool;
    /// The region's border as polylines, in units of L (the live scene's outline).
    fn outline(&self) -> Vec<Vec<[f64; 2]>>;
    /// The arcs the report's arm grids draw for an arm of length `l` (none: no border drawn).
    fn arcs(&self, _l: f64) -> Vec<Arc> {
        Vec::new()
    }
    /// Which part of the plane the live scene shows.
    fn window(&self) -> Window;

    /// A start configuration of `arm`: a sampled point reached with the posture term.
    fn sample_start(&self, arm: &Arm, rng: &mut Rng) -> Result<Vec<f64>, ArmError> {
        arm.reach(self.sample_point(arm.total_length(), rng))
    }
}
