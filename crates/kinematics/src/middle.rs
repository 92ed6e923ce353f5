//! A pose reached with the middle links' absolute angles given: closed-form, for a chain whose
//! first two links are free and whose last link is the bat.

use crate::PlanarChain;

/// What [`PlanarChain::pose_with_middle_angles`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct MiddlePose {
    /// Relative joint angles.
    pub q: Vec<f64>,
    /// Distance (m) by which the end of the two free links misses the start of the given middle
    /// links: 0 when the pose is reachable with those angles; otherwise the two free links point
    /// straight at it (or fold back on themselves).
    pub residual: f64,
}

impl PlanarChain {
    /// The joints that put the effector at `tip` with orientation `orientation`, the links between
    /// the first two and the last at the absolute angles `middle`, and the first two links bent
    /// the way `bend_sign` says (the sign of joint 1; >= 0: counter-clockwise). The chain must
    /// have exactly `middle.len() + 3` links; panics otherwise.
    pub fn pose_with_middle_angles(
        &self,
        middle: &[f64],
        tip: [f64; 2],
        orientation: f64,
        bend_sign: f64,
    ) -> MiddlePose {
        let (n, m) = (self.dof(), middle.len());
        assert_eq!(n, m + 3, "pose_with_middle_angles: {n} links cannot be two free, {m} given and the last");
        let links = self.links();
        // Walk back from the tip: the bat, then the given links, to where the free links end.
        let mut target = [tip[0] - links[n - 1] * orientation.cos(), tip[1] - links[n - 1] * orientation.sin()];
        for (l, a) in links[2..n - 1].iter().zip(middle) {
            target = [target[0] - l * a.cos(), target[1] - l * a.sin()];
        }
        let (a, b) = (links[0], links[1]);
        let d = target[0].hypot(target[1]);
        let cos_bend = ((d * d - a * a - b * b) / (2.0 * a * b)).clamp(-1.0, 1.0);
        let bend = if bend_sign >= 0.0 { cos_bend.acos() } else { -cos_bend.acos() };
        let first = target[1].atan2(target[0]) - (b * bend.sin()).atan2(a + b * bend.cos());
        let absolute: Vec<f64> =
            [first, first + bend].into_iter().chain(middle.iter().copied()).chain([orientation]).collect();
        let q = relative_angles(&absolute);
        let reached = [a * first.cos() + b * (first + bend).cos(), a * first.sin() + b * (first + bend).sin()];
        MiddlePose { q, residual: (reached[0] - target[0]).hypot(reached[1] - target[1]) }
    }
}

impl PlanarChain {
    /// The joints that put every link but the first at the absolute angles `trailing` (the last
    /// one the effector's orientation) and the first link pointing at where they start, walked
    /// back from `tip`; the residual is how far the first link's end misses that start (0 when the
    /// pose is reachable so). The chain must have exactly `trailing.len() + 1` links.
    pub fn pose_with_trailing_angles(&self, trailing: &[f64], tip: [f64; 2]) -> MiddlePose {
        let (n, m) = (self.dof(), trailing.len());
        assert_eq!(n, m + 1, "pose_with_trailing_angles: {n} links cannot be one free and {m} given");
        let links = self.links();
        let mut start = tip;
        for (l, a) in links[1..].iter().zip(trailing) {
            start = [start[0] - l * a.cos(), start[1] - l * a.sin()];
        }
        let first = start[1].atan2(start[0]);
        let absolute: Vec<f64> = std::iter::once(first).chain(trailing.iter().copied()).collect();
        MiddlePose { q: relative_angles(&absolute), residual: (start[0].hypot(start[1]) - links[0]).abs() }
    }
}

/// Relative joint angles from absolute link angles (the inverse of [`PlanarChain::link_angles`]).
pub fn relative_angles(absolute: &[f64]) -> Vec<f64> {
    let mut previous = 0.0;
    absolute
        .iter()
        .map(|t| {
            let q = t - previous;
            previous = *t;
            q
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trailing_angles_give_the_posture_back_and_measure_a_miss() {
        let chain = PlanarChain::new(vec![0.25; 4]).unwrap();
        for q0 in [[1.2, -0.3, -0.9, -1.8], [1.5, 0.4, -1.1, -1.6]] {
            let theta = chain.link_angles(&q0);
            let found = chain.pose_with_trailing_angles(&theta[1..], chain.effector(&q0));
            assert!(found.residual < 1e-12, "{found:?}");
            assert!(found.q.iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-12), "{found:?} against {q0:?}");
        }
        // A tip moved 1 cm along the first link's direction is missed by that centimetre.
        let q0 = [0.7, -0.2, -0.4, -0.6];
        let (theta, tip) = (chain.link_angles(&q0), chain.effector(&q0));
        let moved = [tip[0] + 0.01 * 0.7f64.cos(), tip[1] + 0.01 * 0.7f64.sin()];
        let found = chain.pose_with_trailing_angles(&theta[1..], moved);
        assert!((found.residual - 0.01).abs() < 1e-9, "{found:?}");
    }

    #[test]
    fn reaches_the_pose_with_the_given_middle_angles_and_bend() {
        let chain = PlanarChain::new(vec![0.2; 5]).unwrap();
        let q0 = [0.9, -0.7, -0.5, 0.4, -0.2];
        let theta = chain.link_angles(&q0);
        for sign in [1.0, -1.0] {
            let found = chain.pose_with_middle_angles(&theta[2..4], chain.effector(&q0), chain.orientation(&q0), sign);
            assert!(found.residual < 1e-12, "{found:?}");
            let (tip, want) = (chain.effector(&found.q), chain.effector(&q0));
            assert!((tip[0] - want[0]).abs() < 1e-12 && (tip[1] - want[1]).abs() < 1e-12);
            assert!((chain.orientation(&found.q) - chain.orientation(&q0)).abs() < 1e-12);
            let found_theta = chain.link_angles(&found.q);
            assert!((found_theta[2] - theta[2]).abs() < 1e-12 && (found_theta[3] - theta[3]).abs() < 1e-12);
            assert_eq!(found.q[1].signum(), sign, "{found:?}");
        }
        // The bend of q0 (joint 1 negative) gives q0 back.
        let same = chain.pose_with_middle_angles(&theta[2..4], chain.effector(&q0), chain.orientation(&q0), -1.0);
        assert!(same.q.iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-12), "{same:?}");
    }

    #[test]
    fn an_unreachable_pose_is_reported_by_its_miss() {
        let chain = PlanarChain::new(vec![0.25; 4]).unwrap();
        // The middle link points back towards the base from a far tip: the free links fall short.
        let found = chain.pose_with_middle_angles(&[0.0], [0.95, 0.0], 0.0, 1.0);
        assert!(found.residual.abs() < 1e-12, "{found:?}");
        let found = chain.pose_with_middle_angles(&[std::f64::consts::PI], [0.95, 0.0], 0.0, 1.0);
        // Free links must reach (0.95 - 0.25 + 0.25, 0) = 0.95 m with 0.5 m of links.
        assert!((found.residual - 0.45).abs() < 1e-12, "{found:?}");
    }
}
