//! The Task-Specific Loss of the paper for any task: Eq. 5-10 and 12.
//!
//! For start states s_S, s_T of student and teacher, d_0 = ||f_ISV(s_S) - f_ISV(s_T)|| (Eq. 5).
//! Both decode the same z and step through their differentiable models (Eq. 6), giving
//! d_1 = ||f_ISV(s'_S) - f_ISV(s'_T)|| (Eq. 7). The loss is |d_1 - d_0| (Eq. 8), weighted by
//! w = exp(-alpha_task * d_0) (Eq. 9) so only pairs that start close teach, averaged over the
//! batch (Eq. 10). Over an unrolled horizon of k steps it is Eq. 12:
//! E_i [w_i |d_i - d_{i+1}|] ([`tsl_loss`]), here on [`effector_distance`]s. A task's own loss
//! (its ISV, and any terms beyond these) lives with the task.

use burn::tensor::Tensor;
/// Eq. 5 and 7: the Euclidean distance `[batch, 1]` between two ISV batches `[batch, k]`.
/// A tiny constant under the root keeps the gradient finite when the two coincide.
pub fn effector_distance(student: Tensor<2>, teacher: Tensor<2>) -> Tensor<2> {
    (student - teacher).square().sum_dim(1).add_scalar(1e-12).sqrt()
}

/// Eq. 12 (Eq. 8-10 when `distances` holds d_0 and d_1 only): the mean over steps i and batch of
/// exp(-alpha_task d_i) |d_{i+1} - d_i|. The weights are constants of the step (detached): they
/// select which pairs teach, they are not something to optimise.
pub fn tsl_loss(distances: &[Tensor<2>], alpha_task: f64) -> Tensor<1> {
    assert!(distances.len() >= 2, "the TSL needs d_0 and at least one later distance");
    let steps = distances.len() - 1;
    let terms: Vec<Tensor<1>> = distances
        .windows(2)
        .map(|d| {
            let weight = d[0].clone().detach().mul_scalar(-alpha_task).exp();
            ((d[1].clone() - d[0].clone()).abs() * weight).mean()
        })
        .collect();
    Tensor::cat(terms, 0).sum().div_scalar(steps as f64)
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
    fn loss_matches_hand_computed_value() {
        let dev = device();
        // Two pairs: d0 = (0, 0.5), d1 = (0.1, 0.2), alpha = 2.
        let d0 = matrix(vec![0.0, 0.5], 2, 1, &dev);
        let d1 = matrix(vec![0.1, 0.2], 2, 1, &dev);
        let loss = to_vec(tsl_loss(&[d0.clone(), d1.clone()], 2.0))[0] as f64;
        let expected = (1.0 * 0.1 + (-1.0f64).exp() * 0.3) / 2.0;
        assert!((loss - expected).abs() < 1e-6, "{loss} vs {expected}");
        // Unrolled: the mean of the per-step terms.
        let d2 = matrix(vec![0.1, 0.2], 2, 1, &dev);
        let loss2 = to_vec(tsl_loss(&[d0, d1, d2], 2.0))[0] as f64;
        assert!((loss2 - expected / 2.0).abs() < 1e-6);
    }

    #[test]
    fn distance_is_euclidean() {
        let dev = device();
        let a = matrix(vec![0.0, 0.0, 1.0, 1.0], 2, 2, &dev);
        let b = matrix(vec![3.0, 4.0, 1.0, 1.0], 2, 2, &dev);
        let d = to_vec(effector_distance(a, b));
        assert!((d[0] - 5.0).abs() < 1e-5 && d[1].abs() < 1e-5);
    }

    /// The gradient of the loss with respect to the student's effector against finite differences.
    #[test]
    fn gradient_matches_finite_differences() {
        let dev = device().autodiff();
        let teacher0 = vec![0.3f32, 0.4, -0.2, 0.1];
        let teacher1 = vec![0.35f32, 0.38, -0.1, 0.15];
        let student0 = vec![0.31f32, 0.41, -0.25, 0.12];
        let student1 = vec![0.2f32, 0.5, -0.15, 0.05];
        let alpha = 3.0;
        let eval = |s1: &[f32]| -> f64 {
            let d0 = effector_distance(matrix(student0.clone(), 2, 2, &dev), matrix(teacher0.clone(), 2, 2, &dev));
            let d1 = effector_distance(matrix(s1.to_vec(), 2, 2, &dev), matrix(teacher1.clone(), 2, 2, &dev));
            to_vec(tsl_loss(&[d0, d1], alpha))[0] as f64
        };
        let s1 = matrix(student1.clone(), 2, 2, &dev).require_grad();
        let d0 = effector_distance(matrix(student0.clone(), 2, 2, &dev), matrix(teacher0.clone(), 2, 2, &dev));
        let d1 = effector_distance(s1.clone(), matrix(teacher1.clone(), 2, 2, &dev));
        let grads = tsl_loss(&[d0, d1], alpha).backward();
        let g = to_vec(s1.grad(&grads).unwrap());
        let h = 1e-3f32;
        for j in 0..4 {
            let mut p = student1.clone();
            let mut m = student1.clone();
            p[j] += h;
            m[j] -= h;
            let fd = (eval(&p) - eval(&m)) / (2.0 * h as f64);
            assert!((fd - g[j] as f64).abs() < 2e-3, "coordinate {j}: autodiff {} vs finite difference {fd}", g[j]);
        }
    }
}
