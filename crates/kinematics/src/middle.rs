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
        let mut previous = 0.0;
        let q = absolute
            .iter()
            .map(|t| {
                let relative = t - previous;
                previous = *t;
                relative
            })
            .collect();
        let reached = [a * first.cos() + b * (first + bend).cos(), a * first.sin() + b * (first + bend).sin()];
        MiddlePose { q, residual: (reached[0] - target[0]).hypot(reached[1] - target[1]) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
