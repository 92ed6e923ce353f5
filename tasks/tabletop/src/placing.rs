//! IK that places a gripper on a pose, pulled towards a rest posture in the null space: what an
//! arm's start pairs and the ready-posture search both use.

use tsl_kinematics::{Pose, SpatialChain, SpatialIkOptions, SpatialIkTarget};

/// Whether an IK solve met its tolerances.
pub struct Placed {
    pub q: Vec<f64>,
    pub converged: bool,
}

/// IK of `chain` onto `target` from `start` within `max_iterations`, pulled towards `rest` in
/// the null space, to 1e-7 m and rad.
pub(crate) fn place_on(
    chain: &SpatialChain,
    target: &Pose,
    start: &[f64],
    rest: &[f64],
    max_iterations: usize,
) -> Placed {
    let options = SpatialIkOptions {
        max_iterations,
        position_tolerance: 1e-7,
        orientation_tolerance: 1e-7,
        posture: Some((rest.to_vec(), vec![1.0; chain.dof()], 0.1)),
        ..SpatialIkOptions::default()
    };
    let solution = chain.ik(&SpatialIkTarget::pose(*target), start, &options).expect("q has the arm's dof");
    Placed { q: solution.q, converged: solution.converged }
}
