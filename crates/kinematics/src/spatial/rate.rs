//! Resolved-rate control of a [`SpatialChain`]: the joint velocities that give the tool frame a
//! commanded twist, by damped least squares, plus a null-space pull towards a rest posture.

use super::chain::SpatialChain;
use super::math::solve_spd;
use crate::error::KinematicsError;

impl SpatialChain {
    /// Joint velocities `qdot = Jᵀ (J Jᵀ + d² I)⁻¹ v + (I - Jᵀ (J Jᵀ + d² I)⁻¹ J) k (rest - q)`
    /// for the world-frame `twist` v (linear m/s, then angular rad/s) at `q`, with `posture =
    /// (rest, k)` (k in 1/s) or none.
    pub fn joint_velocity(
        &self,
        q: &[f64],
        twist: [f64; 6],
        posture: Option<(&[f64], f64)>,
        damping: f64,
    ) -> Result<Vec<f64>, KinematicsError> {
        let jac = self.jacobian(q)?;
        let n = self.dof();
        let mut a = [[0.0; 6]; 6];
        for (r, row) in a.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                *cell =
                    (0..n).map(|k| jac[r][k] * jac[c][k]).sum::<f64>() + if r == c { damping * damping } else { 0.0 };
            }
        }
        let solve = |v: &[f64; 6]| solve_spd(&a, v).ok_or(KinematicsError::Singular);
        let transpose_times =
            |y: [f64; 6]| -> Vec<f64> { (0..n).map(|k| (0..6).map(|r| jac[r][k] * y[r]).sum()).collect() };
        let mut qdot = transpose_times(solve(&twist)?);
        if let Some((rest, gain)) = posture {
            self.check_dof(rest.len())?;
            let pull: Vec<f64> = rest.iter().zip(q).map(|(r, q)| gain * (r - q)).collect();
            let moved: [f64; 6] = std::array::from_fn(|r| (0..n).map(|k| jac[r][k] * pull[k]).sum());
            let removed = transpose_times(solve(&moved)?);
            for ((v, p), x) in qdot.iter_mut().zip(&pull).zip(&removed) {
                *v += p - x;
            }
        }
        Ok(qdot)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::arm;

    /// The joint velocity moves the tool with the commanded twist (small damping), and the
    /// posture part moves no tool.
    #[test]
    fn joint_velocity_gives_the_commanded_twist() {
        let chain = arm();
        let q = [0.3, -0.4, 0.05, 1.0, 0.7, -0.2];
        let twist = [0.05, -0.02, 0.03, 0.1, 0.0, -0.2];
        let jac = chain.jacobian(&q).unwrap();
        let apply = |qdot: &[f64]| -> Vec<f64> { (0..6).map(|r| (0..6).map(|k| jac[r][k] * qdot[k]).sum()).collect() };
        let plain = chain.joint_velocity(&q, twist, None, 1e-6).unwrap();
        for (got, want) in apply(&plain).iter().zip(twist) {
            assert!((got - want).abs() < 1e-6, "{got} vs {want}");
        }
        // A 6-dof arm has no null space: the posture changes nothing the tool feels.
        let rest = [0.0; 6];
        let pulled = chain.joint_velocity(&q, twist, Some((&rest, 1.0)), 1e-6).unwrap();
        for (got, want) in apply(&pulled).iter().zip(twist) {
            assert!((got - want).abs() < 1e-5, "{got} vs {want}");
        }
    }
}
