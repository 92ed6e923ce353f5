//! Analytic Jacobians of the effector pose.

use crate::chain::PlanarChain;

impl PlanarChain {
    /// Position Jacobian, one column per joint: d effector / d q_j.
    ///
    /// Joint j rotates everything beyond it about p_j, so its column is the
    /// vector p_n - p_j turned by +90 degrees.
    pub fn jacobian(&self, q: &[f64]) -> Vec<[f64; 2]> {
        let p = self.joint_positions(q);
        let end = p[p.len() - 1];
        p[..p.len() - 1].iter().map(|pj| [-(end[1] - pj[1]), end[0] - pj[0]]).collect()
    }

    /// Pose Jacobian: position rows and the orientation row (all ones).
    pub fn pose_jacobian(&self, q: &[f64]) -> Vec<[f64; 3]> {
        self.jacobian(q).into_iter().map(|[dx, dy]| [dx, dy, 1.0]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic values in [-pi, pi) so the test needs no rand crate.
    struct Lcg(u64);
    impl Lcg {
        fn angle(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (self.0 >> 11) as f64 / (1u64 << 53) as f64;
            (2.0 * u - 1.0) * std::f64::consts::PI
        }
    }

    #[test]
    fn matches_central_differences() {
        let h = 1e-6;
        let mut rng = Lcg(42);
        let arms = [
            PlanarChain::new(vec![0.5, 0.3, 0.2]).unwrap(),
            PlanarChain::new(vec![0.4, 0.1, 0.3, 0.2]).unwrap(),
            PlanarChain::uniform(5, 1.0).unwrap(),
        ];
        for arm in &arms {
            for _ in 0..6 {
                let q: Vec<f64> = (0..arm.dof()).map(|_| rng.angle()).collect();
                let jac = arm.pose_jacobian(&q);
                let pos = arm.jacobian(&q);
                assert_eq!(jac.len(), arm.dof());
                for j in 0..arm.dof() {
                    let mut qp = q.clone();
                    let mut qm = q.clone();
                    qp[j] += h;
                    qm[j] -= h;
                    let (ep, em) = (arm.effector(&qp), arm.effector(&qm));
                    let fd = [
                        (ep[0] - em[0]) / (2.0 * h),
                        (ep[1] - em[1]) / (2.0 * h),
                        (arm.orientation(&qp) - arm.orientation(&qm)) / (2.0 * h),
                    ];
                    for r in 0..3 {
                        assert!(
                            (jac[j][r] - fd[r]).abs() < 1e-6,
                            "dof {} joint {j} row {r}: {} vs {}",
                            arm.dof(),
                            jac[j][r],
                            fd[r]
                        );
                    }
                    assert_eq!([jac[j][0], jac[j][1]], pos[j]);
                }
            }
        }
    }

    #[test]
    fn last_column_is_last_link_turned() {
        // At q = 0 the last joint moves the tip straight up by its link length.
        let arm = PlanarChain::new(vec![1.0, 0.5]).unwrap();
        let jac = arm.jacobian(&[0.0, 0.0]);
        assert!((jac[1][0]).abs() < 1e-12 && (jac[1][1] - 0.5).abs() < 1e-12);
        assert!((jac[0][0]).abs() < 1e-12 && (jac[0][1] - 1.5).abs() < 1e-12);
    }
}
