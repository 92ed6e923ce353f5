//! A named robot: its chain and the null-space posture that keeps a redundant arm's IK consistent.

use tsl_kinematics::{IkOptions, IkTarget, KinematicsError, PlanarChain, Posture};

#[derive(Debug, thiserror::Error)]
pub enum ArmError {
    #[error("robot `{robot}`: {source}")]
    Kinematics { robot: String, source: KinematicsError },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// The robot's name in the config, e.g. "5r".
    pub name: String,
    pub chain: PlanarChain,
    pub posture: Posture,
}

impl Arm {
    /// `bend` is the rest angle of every joint but the base; `None` picks the bend whose evenly
    /// curled arm reaches `rest_reach` (so any nR arm gets a sensible posture without tuning).
    pub fn new(
        name: &str,
        links: Vec<f64>,
        bend: Option<f64>,
        rest_reach: f64,
        posture_gain: f64,
    ) -> Result<Self, ArmError> {
        let chain =
            PlanarChain::new(links).map_err(|source| ArmError::Kinematics { robot: name.to_string(), source })?;
        let bend = bend.unwrap_or_else(|| bend_for_reach(&chain, rest_reach));
        let posture = Posture::uniform_bend(chain.dof(), bend, posture_gain);
        Ok(Self { name: name.to_string(), chain, posture })
    }

    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    pub fn total_length(&self) -> f64 {
        self.chain.total_length()
    }

    /// The arm's configuration with the effector at `point` and the posture term satisfied.
    /// The guess is the rest posture turned towards the point, so the same point always gives
    /// the same configuration (the posture objective also has a mirror-image minimum).
    pub fn reach(&self, point: [f64; 2]) -> Result<Vec<f64>, ArmError> {
        let n = self.dof();
        let bend = self.posture.rest.get(1).copied().unwrap_or(0.0);
        let mut guess = vec![bend; n];
        guess[0] = point[1].atan2(point[0]) - bend * (n as f64 - 1.0) / 2.0;
        let options = IkOptions { max_iterations: 500, ..IkOptions::default() };
        self.chain
            .solve_ik(IkTarget::Position(point), &guess, Some(&self.posture), &options)
            .map(|s| s.q)
            .map_err(|source| ArmError::Kinematics { robot: self.name.clone(), source })
    }

    /// Moves `q` to reach `point` again after a perturbation, without the posture term, so the
    /// perturbed posture is kept as far as the task allows.
    pub fn reattach(&self, q: &[f64], point: [f64; 2]) -> Result<Vec<f64>, ArmError> {
        self.chain
            .solve_ik(IkTarget::Position(point), q, None, &IkOptions::default())
            .map(|s| s.q)
            .map_err(|source| ArmError::Kinematics { robot: self.name.clone(), source })
    }
}

/// The uniform bend b at which an arm with every joint but the base at b reaches `reach`
/// (bisection on the monotone part, b in [0, pi)).
fn bend_for_reach(chain: &PlanarChain, reach: f64) -> f64 {
    let n = chain.dof();
    let reach_at = |b: f64| {
        let mut q = vec![b; n];
        q[0] = 0.0;
        let e = chain.effector(&q);
        e[0].hypot(e[1])
    };
    if n < 2 || reach >= chain.total_length() {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, std::f64::consts::PI / (n as f64 - 1.0).max(1.0));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if reach_at(mid) > reach {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_bend_reaches_the_asked_radius() {
        for links in [vec![0.2; 5], vec![0.25; 4], vec![1.0 / 3.0; 3]] {
            let arm = Arm::new("x", links, None, 0.65, 1.0).unwrap();
            let mut q = arm.posture.rest.clone();
            q[0] = 0.0;
            let e = arm.chain.effector(&q);
            assert!((e[0].hypot(e[1]) - 0.65).abs() < 1e-6);
        }
    }

    #[test]
    fn reach_is_exact_and_repeatable() {
        let arm = Arm::new("5r", vec![0.2; 5], None, 0.65, 1.0).unwrap();
        for point in [[0.5, 0.1], [0.1, 0.75], [0.4, 0.4]] {
            let q = arm.reach(point).unwrap();
            let e = arm.chain.effector(&q);
            assert!((e[0] - point[0]).hypot(e[1] - point[1]) < 1e-5);
            assert_eq!(q, arm.reach(point).unwrap());
        }
        let err = arm.reach([3.0, 0.0]).unwrap_err().to_string();
        assert!(err.contains("5r"), "{err}");
    }
}
