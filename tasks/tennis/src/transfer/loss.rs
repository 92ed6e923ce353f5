//! Eq. 13, the Tennis loss: L_tennis = L_circle on a point of the bat (the last link: the paper's
//! bat tip, or its inner end where the bats differ in length, [`BatPoint`](crate::transfer::BatPoint)) + the same Eq. 12
//! term on the bat orientation (the absolute angle of the last link, differences wrapped to
//! (-pi, pi], [`wrapped_angle_distance`]) + an action term. The paper writes that term
//! ||A_t - A_s||, a difference of vectors of different sizes when the robots differ; its text
//! speaks of "the difference between the magnitude of the actions", which is what is
//! implemented: | ||a_T|| - ||a_S|| | ([`action_magnitude_gap`]), averaged over steps and batch,
//! not weighted by w_i (an action is not a distance that starts small). Each of the three terms
//! has a weight ([`TennisWeights`], the paper's 1, 1, 1); the orientation term's w_i uses the
//! orientation distance itself, with the same alpha_task (in 1/rad there). Eq. 5-10 and 12 are
//! `tsl_transfer`'s.

use burn::tensor::Tensor;
use tsl_transfer::tsl_loss;

pub use crate::config::loss::{ClampGradient, GapTerm, TennisWeights};

/// The gap-closing variant of Eq. 12 (beyond the paper): the mean over steps i and batch of
/// exp(-alpha_task d_i) d_{i+1}. For pairs that start together (d_0 = 0) and one step it equals
/// Eq. 8-10; for pairs that start apart it asks the student to reach the teacher's next point,
/// where Eq. 8 only asks it to keep its distance.
pub fn closing_loss(distances: &[Tensor<2>], alpha_task: f64) -> Tensor<1> {
    assert!(distances.len() >= 2, "the closing loss needs d_0 and at least one later distance");
    let steps = distances.len() - 1;
    let terms: Vec<Tensor<1>> = distances
        .windows(2)
        .map(|d| (d[1].clone() * d[0].clone().detach().mul_scalar(-alpha_task).exp()).mean())
        .collect();
    Tensor::cat(terms, 0).sum().div_scalar(steps as f64)
}

/// The orientation distance of Eq. 13: |theta_S - theta_T| with the difference wrapped to
/// (-pi, pi], `[batch, 1]` from two `[batch, 1]` angle batches. The wrap subtracts a whole number
/// of turns taken from the detached difference, so the gradient is that of the plain difference.
pub fn wrapped_angle_distance(student: Tensor<2>, teacher: Tensor<2>) -> Tensor<2> {
    let turn = 2.0 * std::f64::consts::PI;
    let difference = student - teacher;
    // ceil((d - pi) / 2 pi) turns map d into (-pi, pi].
    let turns = difference.clone().detach().sub_scalar(std::f64::consts::PI).div_scalar(turn).ceil();
    (difference - turns.mul_scalar(turn)).abs()
}

/// The action term of Eq. 13 for one step: | ||a_T|| - ||a_S|| | `[batch, 1]`, from the student's
/// actions `[batch, n_S]` and the magnitudes of the teacher's `[batch, 1]`. The tiny constant under
/// the root keeps the gradient finite at a zero action.
pub fn action_magnitude_gap(student: Tensor<2>, teacher_magnitude: Tensor<2>) -> Tensor<2> {
    (student.square().sum_dim(1).add_scalar(1e-12).sqrt() - teacher_magnitude).abs()
}

impl GapTerm {
    pub fn loss(self, distances: &[Tensor<2>], alpha_task: f64) -> Tensor<1> {
        match self {
            Self::Keep => tsl_loss(distances, alpha_task),
            Self::Close => closing_loss(distances, alpha_task),
        }
    }
}

impl ClampGradient {
    /// `action` clamped to [-1, 1] in the forward pass, with this gradient.
    pub fn clamp(self, action: Tensor<2>) -> Tensor<2> {
        match self {
            Self::Zero => action.clamp(-1.0, 1.0),
            Self::StraightThrough => action.clone() + (action.clone().clamp(-1.0, 1.0) - action).detach(),
        }
    }
}

/// Eq. 13 and its three terms before weighting (all `[1]`).
pub struct TennisLoss {
    pub total: Tensor<1>,
    pub position: Tensor<1>,
    pub orientation: Tensor<1>,
    pub action: Tensor<1>,
    /// Zero when no posture distances were given.
    pub posture: Tensor<1>,
}

/// Eq. 13: Eq. 12 on the bat point distances `position` and on the bat orientation distances
/// `orientation` (steps 0..=k), plus the mean of the per-step action gaps `action_gaps` (steps
/// 1..=k), each weighted by `weights`.
pub fn tennis_loss(
    position: &[Tensor<2>],
    orientation: &[Tensor<2>],
    action_gaps: &[Tensor<2>],
    posture: &[Tensor<2>],
    weights: &TennisWeights,
    alpha_task: f64,
) -> TennisLoss {
    assert!(!action_gaps.is_empty(), "the action term needs at least one step");
    let position_term = weights.gap.loss(position, alpha_task);
    let orientation = weights.gap.loss(orientation, alpha_task);
    let action = Tensor::cat(action_gaps.iter().map(|g| g.clone().mean()).collect(), 0).mean();
    let posture = if posture.is_empty() { position_term.zeros_like() } else { weights.gap.loss(posture, alpha_task) };
    let total = position_term.clone().mul_scalar(weights.position)
        + orientation.clone().mul_scalar(weights.orientation)
        + action.clone().mul_scalar(weights.action)
        + posture.clone().mul_scalar(weights.posture);
    TennisLoss { total, position: position_term, orientation, action, posture }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::Device;
    use tsl_models::{DeviceKind, matrix, to_vec};

    fn device() -> Device {
        DeviceKind::Ndarray.device().unwrap()
    }

    #[test]
    fn straight_through_clamps_forward_and_passes_the_gradient() {
        let dev = tsl_models::DeviceKind::Ndarray.device().unwrap().autodiff();
        let a = tsl_models::matrix(vec![0.3, -1.7, 1.2, -0.9], 1, 4, &dev).require_grad();
        for (mode, expected_grad) in
            [(ClampGradient::Zero, [1.0f32, 0.0, 0.0, 1.0]), (ClampGradient::StraightThrough, [1.0; 4])]
        {
            let out = mode.clamp(a.clone());
            assert_eq!(tsl_models::to_vec(out.clone()), [0.3, -1.0, 1.0, -0.9], "{mode:?}");
            let grads = out.sum().backward();
            assert_eq!(tsl_models::to_vec(a.grad(&grads).unwrap()), expected_grad, "{mode:?}");
        }
    }

    #[test]
    fn closing_loss_asks_for_the_next_distance() {
        let dev = device();
        let d0 = matrix(vec![0.0, 0.5], 2, 1, &dev);
        let d1 = matrix(vec![0.1, 0.2], 2, 1, &dev);
        let close = to_vec(closing_loss(&[d0.clone(), d1.clone()], 2.0))[0] as f64;
        let expected = (0.1 + (-1.0f64).exp() * 0.2) / 2.0;
        assert!((close - expected).abs() < 1e-6, "{close} vs {expected}");
        // Pairs that start together: the same as Eq. 8-10.
        let zero = matrix(vec![0.0, 0.0], 2, 1, &dev);
        let keep = to_vec(tsl_loss(&[zero.clone(), d1.clone()], 2.0))[0];
        assert!((to_vec(closing_loss(&[zero, d1], 2.0))[0] - keep).abs() < 1e-7);
    }

    #[test]
    fn wrapped_angle_distance_takes_the_short_way_round() {
        let dev = device();
        let pi = std::f32::consts::PI;
        let s = matrix(vec![0.1, 3.0, -3.0, 7.0, 0.0], 5, 1, &dev);
        let t = matrix(vec![0.3, -3.0, 3.0, 0.0, pi], 5, 1, &dev);
        let d = to_vec(wrapped_angle_distance(s, t));
        let two_pi = 2.0 * pi;
        let expected = [0.2, two_pi - 6.0, two_pi - 6.0, 7.0 - two_pi, pi];
        for (got, want) in d.iter().zip(expected) {
            assert!((got - want).abs() < 1e-5, "{d:?} vs {expected:?}");
        }
    }

    #[test]
    fn action_gap_compares_magnitudes_of_different_sizes() {
        let dev = device();
        // 3-joint actions of norms 5 and 0 against teacher magnitudes 2 and 0.
        let a = matrix(vec![3.0, 4.0, 0.0, 0.0, 0.0, 0.0], 2, 3, &dev);
        let gap = to_vec(action_magnitude_gap(a, matrix(vec![2.0, 0.0], 2, 1, &dev)));
        assert!((gap[0] - 3.0).abs() < 1e-5 && gap[1].abs() < 1e-5, "{gap:?}");
    }

    #[test]
    fn tennis_loss_weighs_its_three_terms() {
        let dev = device();
        let d = |v: Vec<f32>| matrix(v, 2, 1, &dev);
        let (p, o, g) =
            ([d(vec![0.0, 0.5]), d(vec![0.1, 0.2])], [d(vec![0.0, 0.0]), d(vec![0.3, 0.1])], [d(vec![0.4, 0.2])]);
        let weights = TennisWeights { position: 2.0, orientation: 0.5, action: 3.0, ..TennisWeights::default() };
        let loss = tennis_loss(&p, &o, &g, &[], &weights, 2.0);
        let position = (0.1 + (-1.0f64).exp() * 0.3) / 2.0;
        let orientation = (0.3 + 0.1) / 2.0;
        let action = 0.3;
        let total = to_vec(loss.total)[0] as f64;
        assert!((to_vec(loss.position)[0] as f64 - position).abs() < 1e-6);
        assert!((to_vec(loss.orientation)[0] as f64 - orientation).abs() < 1e-6);
        assert!((to_vec(loss.action)[0] as f64 - action).abs() < 1e-6);
        assert!((total - (2.0 * position + 0.5 * orientation + 3.0 * action)).abs() < 1e-6, "{total}");
    }
}
