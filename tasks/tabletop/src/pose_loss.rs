//! The task-space distance of the tabletop TSL (the f_ISV distance of Eq. 5 and 7, on the
//! gripper's pose): d = sqrt(|p_S - p_T|^2 + (l * theta)^2), where theta is the geodesic angle
//! of R_T^T R_S and l (`[pose_loss] length_scale`, metres per radian) weighs the orientation
//! against the position. Eq. 12 then runs on d as on Circle's effector distance.
//!
//! theta comes from the chord: |R_S - R_T|_F = 2 sqrt(2) sin(theta / 2), so theta = 2 asin(|R_S -
//! R_T|_F / (2 sqrt 2)), exact on [0, pi] and with a finite gradient at theta = 0, where the
//! pairs start (acos of the trace would have an infinite one).

use burn::tensor::Tensor;

/// What the loss compares at one step, `[batch, 1]` each.
pub struct PoseTerms {
    /// d, m.
    pub distance: Tensor<2>,
    /// |p_S - p_T|, m.
    pub position: Tensor<2>,
    /// theta, rad.
    pub angle: Tensor<2>,
    /// The squared excess of the action that led here over the velocity limits, summed over the
    /// joints: sum_j max(|a_j| - 1, 0)^2 (`None` at the start).
    pub excess: Option<Tensor<2>>,
    /// The posture residual of that action ([`posture_residual`]; `None` at the start or when
    /// the term is off).
    pub posture: Option<Tensor<2>>,
}

/// sum_j (v_j - k (r_j - q_j))^2 per row `[batch, 1]`: how far the commanded joint speeds v =
/// v_max clamp(a) (rad/s) lie from a pull of gain k (1/s) from the joint values q towards the
/// ready posture r. With a small weight it moves nothing the TSL holds (whose |d_1 - d_0| has a
/// gradient of constant size), and it decides what the TSL leaves free: a redundant arm's
/// null-space motion, which the IK expert's posture term decides for the teacher.
pub fn posture_residual(action: Tensor<2>, q: Tensor<2>, speed: &Tensor<2>, ready: &Tensor<2>, gain: f64) -> Tensor<2> {
    let velocity = action.clamp(-1.0, 1.0) * speed.clone();
    (velocity - (ready.clone() - q).mul_scalar(gain)).square().sum_dim(1)
}

/// sum_j max(|a_j| - 1, 0)^2 per row `[batch, 1]` of actions `[batch, dof]` (in units of the
/// velocity limits). The step clamps such a command, and the clamp passes no gradient, so without
/// this term a joint that saturates stays saturated; with it, training pulls it back.
pub fn velocity_excess(action: Tensor<2>) -> Tensor<2> {
    (action.abs().sub_scalar(1.0)).clamp_min(0.0).square().sum_dim(1)
}

/// The terms between the student's tool poses (`position` `[batch, 3]`, row-major `rotation`
/// `[batch, 9]`) and the teacher's path rows `[batch, 12]` (position, then rotation).
pub fn pose_terms(position: Tensor<2>, rotation: Tensor<2>, teacher: Tensor<2>, length_scale: f64) -> PoseTerms {
    let batch = teacher.dims()[0];
    let (tp, tr) = (teacher.clone().slice([0..batch, 0..3]), teacher.slice([0..batch, 3..12]));
    let squared = (position - tp).square().sum_dim(1);
    let chord = (rotation - tr).square().sum_dim(1).add_scalar(1e-12).sqrt();
    let angle = chord.div_scalar(2.0 * std::f64::consts::SQRT_2).clamp(0.0, 1.0).asin().mul_scalar(2.0);
    let distance =
        (squared.clone() + angle.clone().square().mul_scalar(length_scale * length_scale)).add_scalar(1e-12).sqrt();
    PoseTerms { distance, position: squared.add_scalar(1e-12).sqrt(), angle, excess: None, posture: None }
}

/// The geodesic angle between two rotations (rad), by the same chord formula.
pub fn geodesic_angle(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> f64 {
    let chord = a.iter().flatten().zip(b.iter().flatten()).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    2.0 * (chord / (2.0 * std::f64::consts::SQRT_2)).min(1.0).asin()
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{DType, Device, TensorData};

    fn rot_z(angle: f64) -> [[f64; 3]; 3] {
        let (s, c) = angle.sin_cos();
        [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    }

    fn rot_x(angle: f64) -> [[f64; 3]; 3] {
        let (s, c) = angle.sin_cos();
        [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
    }

    #[test]
    fn the_excess_counts_only_what_lies_beyond_the_limits() {
        let device = device();
        let a = rows(vec![0.5, -1.5, 2.0, 0.0, 1.0, -0.99], 3, &device);
        let e = velocity_excess(a).into_data().try_to_vec::<f64>().unwrap();
        assert!((e[0] - 0.25 - 1.0).abs() < 1e-12 && e[1].abs() < 1e-12, "{e:?}");
    }

    #[test]
    fn the_angle_is_the_rotation_between_them() {
        for angle in [0.0, 1e-4, 0.3, 1.5, 3.0] {
            assert!((geodesic_angle(&rot_z(0.2), &rot_z(0.2 + angle)) - angle).abs() < 1e-9);
            assert!((geodesic_angle(&rot_x(-0.4), &rot_x(-0.4 + angle)) - angle).abs() < 1e-9);
        }
    }

    #[allow(deprecated)] // ndarray is the project's default CPU backend for tests
    fn device() -> Device {
        Device::ndarray()
    }

    fn rows(values: Vec<f64>, width: usize, device: &Device) -> Tensor<2> {
        let batch = values.len() / width;
        Tensor::from_data(TensorData::new(values, [batch, width]), (device, DType::F64))
    }

    /// The tensor terms are the f64 ones, and the gradient of d by autodiff matches central
    /// differences (in f64, at a pose off the teacher's).
    #[test]
    fn the_distance_and_its_gradient_match_the_plain_formula() {
        let device = device().autodiff();
        let (ls, p_t, r_t) = (0.2, [0.5, 0.1, 0.15], rot_x(3.0));
        let p_s = [0.503, 0.098, 0.151];
        let r_s = [[0.99, 0.1, 0.02], [0.1, -0.98, 0.05], [0.03, 0.04, -0.97]];
        let plain = |p: &[f64], r: &[f64]| -> f64 {
            let mut m = [[0.0; 3]; 3];
            m.iter_mut().flatten().zip(r).for_each(|(c, v)| *c = *v);
            let dp: f64 = p.iter().zip(p_t).map(|(a, b)| (a - b).powi(2)).sum();
            (dp + (ls * geodesic_angle(&m, &r_t)).powi(2) + 1e-12).sqrt()
        };
        let teacher: Vec<f64> = p_t.iter().copied().chain(r_t.iter().flatten().copied()).collect();
        let student: Vec<f64> = p_s.iter().copied().chain(r_s.iter().flatten().copied()).collect();
        let input = rows(student.clone(), 12, &device).require_grad();
        let terms = pose_terms(
            input.clone().slice([0..1, 0..3]),
            input.clone().slice([0..1, 3..12]),
            rows(teacher, 12, &device),
            ls,
        );
        let d = terms.distance.clone().into_data().try_to_vec::<f64>().unwrap()[0];
        assert!((d - plain(&student[..3], &student[3..])).abs() < 1e-12);
        let grad = input.grad(&terms.distance.sum().backward()).unwrap().into_data().try_to_vec::<f64>().unwrap();
        let h = 1e-7;
        for k in 0..12 {
            let (mut plus, mut minus) = (student.clone(), student.clone());
            plus[k] += h;
            minus[k] -= h;
            let fd = (plain(&plus[..3], &plus[3..]) - plain(&minus[..3], &minus[3..])) / (2.0 * h);
            assert!((fd - grad[k]).abs() < 1e-6, "input {k}: autodiff {} vs finite difference {fd}", grad[k]);
        }
    }
}
