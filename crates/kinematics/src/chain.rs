//! The planar serial chain and its forward kinematics.

use crate::error::KinematicsError;

/// A planar serial arm of revolute joints, base at the origin.
///
/// Only the link lengths are stored; they are validated once in [`PlanarChain::new`]
/// so every other method can assume finite, positive lengths.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarChain {
    links: Vec<f64>,
}

impl PlanarChain {
    /// A chain with the given link lengths (base to effector).
    pub fn new(links: Vec<f64>) -> Result<Self, KinematicsError> {
        if links.is_empty() {
            return Err(KinematicsError::NoLinks);
        }
        if let Some((index, &length)) = links.iter().enumerate().find(|&(_, &l)| !(l.is_finite() && l > 0.0)) {
            return Err(KinematicsError::BadLink { index, length });
        }
        Ok(Self { links })
    }

    /// `n` equal links adding up to `total_length`.
    pub fn uniform(n: usize, total_length: f64) -> Result<Self, KinematicsError> {
        Self::new(vec![total_length / n as f64; n])
    }

    pub fn links(&self) -> &[f64] {
        &self.links
    }

    /// Number of joints (= number of links).
    pub fn dof(&self) -> usize {
        self.links.len()
    }

    /// Sum of the link lengths: the reach of the fully stretched arm.
    pub fn total_length(&self) -> f64 {
        self.links.iter().sum()
    }

    /// n+1 points: the base (0,0), every joint, the effector last.
    ///
    /// Panics if `q.len() != dof()`; use [`PlanarChain::check_dof`] first for
    /// input from outside.
    pub fn joint_positions(&self, q: &[f64]) -> Vec<[f64; 2]> {
        self.assert_dof(q);
        let mut points = Vec::with_capacity(self.links.len() + 1);
        let (mut x, mut y, mut theta) = (0.0, 0.0, 0.0);
        points.push([x, y]);
        for (&l, &qi) in self.links.iter().zip(q) {
            theta += qi;
            x += l * theta.cos();
            y += l * theta.sin();
            points.push([x, y]);
        }
        points
    }

    /// Position of the end of the last link. Panics on a wrong `q` length.
    pub fn effector(&self, q: &[f64]) -> [f64; 2] {
        // The last joint position; no need to allocate the full list.
        self.assert_dof(q);
        let (mut x, mut y, mut theta) = (0.0, 0.0, 0.0);
        for (&l, &qi) in self.links.iter().zip(q) {
            theta += qi;
            x += l * theta.cos();
            y += l * theta.sin();
        }
        [x, y]
    }

    /// The point `back` (m) from the effector back along the last link (0: the effector; the
    /// last link's length: the last joint). Panics on a wrong `q` length.
    pub fn point_before_effector(&self, q: &[f64], back: f64) -> [f64; 2] {
        let (tip, theta) = (self.effector(q), self.orientation(q));
        [tip[0] - back * theta.cos(), tip[1] - back * theta.sin()]
    }

    /// Absolute angle of every link, theta_i = q_0 + ... + q_i (not wrapped). Panics on a wrong
    /// `q` length.
    pub fn link_angles(&self, q: &[f64]) -> Vec<f64> {
        self.assert_dof(q);
        q.iter()
            .scan(0.0, |theta, qi| {
                *theta += qi;
                Some(*theta)
            })
            .collect()
    }

    /// Absolute angle of the last link (not wrapped). Panics on a wrong `q` length.
    pub fn orientation(&self, q: &[f64]) -> f64 {
        self.assert_dof(q);
        q.iter().sum()
    }

    /// Checked variant for input from outside.
    pub fn check_dof(&self, q: &[f64]) -> Result<(), KinematicsError> {
        if q.len() == self.dof() {
            Ok(())
        } else {
            Err(KinematicsError::WrongDof { expected: self.dof(), got: q.len() })
        }
    }

    /// A wrong length is a programming error inside the workspace, hence a panic.
    pub(crate) fn assert_dof(&self, q: &[f64]) {
        debug_assert_eq!(q.len(), self.dof(), "wrong number of joint values");
        assert!(q.len() == self.dof(), "expected {} joint values, got {}", self.dof(), q.len());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// Back along the last link: 0 is the effector, the link's length the last joint, half of it
    /// halfway between them.
    #[test]
    fn a_point_before_the_effector_lies_on_the_last_link() {
        let chain = PlanarChain::new(vec![0.4, 0.3, 0.2]).unwrap();
        let q = [0.7, -1.1, 0.4];
        let joints = chain.joint_positions(&q);
        let (wrist, tip) = (joints[2], joints[3]);
        assert!(close(chain.point_before_effector(&q, 0.0), tip, 1e-12));
        assert!(close(chain.point_before_effector(&q, 0.2), wrist, 1e-12));
        let middle = [(wrist[0] + tip[0]) / 2.0, (wrist[1] + tip[1]) / 2.0];
        assert!(close(chain.point_before_effector(&q, 0.1), middle, 1e-12));
    }

    fn close(a: [f64; 2], b: [f64; 2], tol: f64) -> bool {
        (a[0] - b[0]).abs() < tol && (a[1] - b[1]).abs() < tol
    }

    #[test]
    fn two_link_hand_pose() {
        let arm = PlanarChain::new(vec![1.0, 0.5]).unwrap();
        let q = [FRAC_PI_2, -FRAC_PI_2];
        // First link points up to (0, 1); the second turns back to horizontal: (0.5, 1).
        assert!(close(arm.effector(&q), [0.5, 1.0], 1e-12));
        assert!(arm.orientation(&q).abs() < 1e-12);
        let p = arm.joint_positions(&q);
        assert!(close(p[1], [0.0, 1.0], 1e-12));
    }

    #[test]
    fn three_link_zero_angles_is_stretched_along_x() {
        let arm = PlanarChain::new(vec![0.3, 0.2, 0.5]).unwrap();
        let p = arm.joint_positions(&[0.0; 3]);
        let expected = [[0.0, 0.0], [0.3, 0.0], [0.5, 0.0], [1.0, 0.0]];
        for (a, b) in p.iter().zip(expected) {
            assert!(close(*a, b, 1e-12), "{a:?} vs {b:?}");
        }
        assert_eq!(arm.orientation(&[0.0; 3]), 0.0);
    }

    #[test]
    fn five_link_with_one_right_angle() {
        let arm = PlanarChain::uniform(5, 1.0).unwrap();
        let q = [0.0, FRAC_PI_2, 0.0, 0.0, 0.0];
        // One link along x (0.2, 0), then four links straight up: (0.2, 0.8).
        assert!(close(arm.effector(&q), [0.2, 0.8], 1e-12));
        assert!((arm.orientation(&q) - FRAC_PI_2).abs() < 1e-12);
        let p = arm.joint_positions(&q);
        assert!(close(p[2], [0.2, 0.2], 1e-12));
    }

    #[test]
    fn folded_back_two_link() {
        let arm = PlanarChain::new(vec![1.0, 0.5]).unwrap();
        // Second link folded onto the first: effector at (0.5, 0), pointing along -x.
        let q = [0.0, PI];
        assert!(close(arm.effector(&q), [0.5, 0.0], 1e-12));
        assert!((arm.orientation(&q) - PI).abs() < 1e-12);
    }

    #[test]
    fn joint_positions_shape() {
        let arm = PlanarChain::new(vec![0.4, 0.3, 0.2, 0.1]).unwrap();
        let q = [0.3, -0.7, 1.1, 0.25];
        let p = arm.joint_positions(&q);
        assert_eq!(p.len(), 5);
        assert_eq!(p[0], [0.0, 0.0]);
        assert!(close(*p.last().unwrap(), arm.effector(&q), 1e-14));
        // Consecutive points are one link length apart.
        for (i, w) in p.windows(2).enumerate() {
            let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            assert!((d - arm.links()[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn construction_is_validated() {
        assert_eq!(PlanarChain::new(vec![]), Err(KinematicsError::NoLinks));
        assert_eq!(PlanarChain::uniform(0, 1.0), Err(KinematicsError::NoLinks));
        assert_eq!(PlanarChain::new(vec![1.0, 0.0]), Err(KinematicsError::BadLink { index: 1, length: 0.0 }));
        assert_eq!(PlanarChain::new(vec![-1.0]), Err(KinematicsError::BadLink { index: 0, length: -1.0 }));
        assert!(matches!(
            PlanarChain::new(vec![1.0, f64::NAN]),
            Err(KinematicsError::BadLink { index: 1, length }) if length.is_nan()
        ));
        assert!(matches!(PlanarChain::new(vec![f64::INFINITY]), Err(KinematicsError::BadLink { index: 0, .. })));
        let arm = PlanarChain::uniform(4, 2.0).unwrap();
        assert_eq!(arm.links(), &[0.5; 4]);
        assert_eq!(arm.dof(), 4);
        assert!((arm.total_length() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn check_dof_reports_wrong_dof() {
        let arm = PlanarChain::uniform(3, 1.0).unwrap();
        assert_eq!(arm.check_dof(&[0.0; 3]), Ok(()));
        assert_eq!(arm.check_dof(&[0.0; 2]), Err(KinematicsError::WrongDof { expected: 3, got: 2 }));
    }

    #[test]
    #[should_panic]
    fn fk_panics_on_wrong_dof() {
        let arm = PlanarChain::uniform(3, 1.0).unwrap();
        arm.effector(&[0.0; 2]);
    }
}
