//! Batched, differentiable forward kinematics on Burn tensors: the F of Eq. 11 of the paper.
//!
//! Written as two matrix products so a batch costs a handful of tensor operations whatever the
//! number of joints: absolute angles theta = q T with T upper-triangular ones, then the effector
//! [cos theta, sin theta] M with M holding the link lengths. Gradients come from autodiff; a test
//! checks them against finite differences of the f64 [`PlanarChain::effector`].

use burn::tensor::{Device, Tensor, TensorData};

use crate::PlanarChain;

/// A [`PlanarChain`] prepared for batched FK on one device.
#[derive(Debug, Clone)]
pub struct TensorChain {
    dof: usize,
    /// `[n, n]`, `T[i][j] = 1` for `i <= j`: absolute angles from relative ones.
    cumulate: Tensor<2>,
    /// `[2n, 2]`: rows `j` give `(l_j, 0)`, rows `n + j` give `(0, l_j)`.
    lengths: Tensor<2>,
    /// `[1, n]`: the link lengths.
    links: Tensor<2>,
    /// `[n, n]`, `B[k][j] = 1` for `k < j`: joint j's position sums the links before it.
    before: Tensor<2>,
}

impl TensorChain {
    pub fn new(chain: &PlanarChain, device: &Device) -> Self {
        let n = chain.dof();
        let mut cumulate = vec![0.0f32; n * n];
        for i in 0..n {
            for j in i..n {
                cumulate[i * n + j] = 1.0;
            }
        }
        let before: Vec<f32> = (0..n * n).map(|i| if i / n < i % n { 1.0 } else { 0.0 }).collect();
        let links: Vec<f32> = chain.links().iter().map(|&l| l as f32).collect();
        let mut lengths = vec![0.0f32; 2 * n * 2];
        for (j, l) in chain.links().iter().enumerate() {
            lengths[j * 2] = *l as f32;
            lengths[(n + j) * 2 + 1] = *l as f32;
        }
        Self {
            dof: n,
            cumulate: Tensor::from_data(TensorData::new(cumulate, [n, n]), device),
            lengths: Tensor::from_data(TensorData::new(lengths, [2 * n, 2]), device),
            links: Tensor::from_data(TensorData::new(links, [1, n]), device),
            before: Tensor::from_data(TensorData::new(before, [n, n]), device),
        }
    }

    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Absolute link angles `[batch, n]` of joint angles `q` `[batch, n]`.
    pub fn link_angles(&self, q: Tensor<2>) -> Tensor<2> {
        q.matmul(self.cumulate.clone())
    }

    /// Effector positions `[batch, 2]`.
    pub fn effector(&self, q: Tensor<2>) -> Tensor<2> {
        self.effector_of_angles(self.link_angles(q))
    }

    /// Effector positions `[batch, 2]` and last-link orientations `[batch, 1]`.
    pub fn pose(&self, q: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let theta = self.link_angles(q);
        let orientation = theta.clone().slice([0..theta.dims()[0], self.dof - 1..self.dof]);
        (self.effector_of_angles(theta), orientation)
    }

    /// The joints' positions from absolute link angles `theta` `[batch, n]`: x and y `[batch, n]`,
    /// column j joint j's (column 0 the base, column n - 1 the last joint, where the last link
    /// starts).
    pub fn joint_positions(&self, theta: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let along = |t: Tensor<2>| (t * self.links.clone()).matmul(self.before.clone());
        (along(theta.clone().cos()), along(theta.sin()))
    }

    fn effector_of_angles(&self, theta: Tensor<2>) -> Tensor<2> {
        Tensor::cat(vec![theta.clone().cos(), theta.sin()], 1).matmul(self.lengths.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[allow(deprecated)] // ndarray is the project's default CPU backend
    fn device() -> Device {
        Device::ndarray()
    }

    fn random_q(rng: &mut tsl_rng::Rng, batch: usize, n: usize) -> Vec<f64> {
        (0..batch * n).map(|_| rng.uniform(-2.0, 2.0)).collect()
    }

    #[test]
    fn batched_fk_matches_f64_fk() {
        let mut rng = tsl_rng::Rng::seed_from(11);
        for links in [vec![0.25; 4], vec![0.2; 5], vec![0.5, 0.3, 0.2]] {
            let chain = PlanarChain::new(links).unwrap();
            let n = chain.dof();
            let q = random_q(&mut rng, 16, n);
            let tc = TensorChain::new(&chain, &device());
            let qt = Tensor::<2>::from_data(TensorData::new(q.iter().map(|&v| v as f32).collect(), [16, n]), &device());
            let (eff, ori) = tc.pose(qt);
            let eff = eff.into_data().try_into_vec::<f32>().unwrap();
            let ori = ori.into_data().try_into_vec::<f32>().unwrap();
            for b in 0..16 {
                let qb = &q[b * n..(b + 1) * n];
                let e = chain.effector(qb);
                assert!((eff[2 * b] as f64 - e[0]).abs() < 1e-5 && (eff[2 * b + 1] as f64 - e[1]).abs() < 1e-5);
                assert!((ori[b] as f64 - chain.orientation(qb)).abs() < 1e-5);
            }
        }
    }

    /// The batched joint positions are the f64 chain's, the base first.
    #[test]
    fn batched_joint_positions_match_f64_joints() {
        let mut rng = tsl_rng::Rng::seed_from(13);
        for links in [vec![0.2; 5], vec![0.5, 0.3, 0.2]] {
            let chain = PlanarChain::new(links).unwrap();
            let (n, batch) = (chain.dof(), 6);
            let q = random_q(&mut rng, batch, n);
            let tc = TensorChain::new(&chain, &device());
            let qt =
                Tensor::<2>::from_data(TensorData::new(q.iter().map(|&v| v as f32).collect(), [batch, n]), &device());
            let (x, y) = tc.joint_positions(tc.link_angles(qt));
            let (x, y) = (x.into_data().try_to_vec::<f32>().unwrap(), y.into_data().try_to_vec::<f32>().unwrap());
            for b in 0..batch {
                let joints = chain.joint_positions(&q[b * n..(b + 1) * n]);
                for j in 0..n {
                    let (ex, ey) = (joints[j][0], joints[j][1]);
                    let (gx, gy) = (f64::from(x[b * n + j]), f64::from(y[b * n + j]));
                    assert!(
                        (gx - ex).abs() < 1e-5 && (gy - ey).abs() < 1e-5,
                        "row {b} joint {j}: ({gx}, {gy}) vs ({ex}, {ey})"
                    );
                }
            }
        }
    }

    /// The autodiff gradient of w . F(q) + v * orientation against central differences of the f64 model.
    #[test]
    fn autodiff_gradient_matches_finite_differences() {
        let device = device().autodiff();
        let chain = PlanarChain::new(vec![0.2; 5]).unwrap();
        let tc = TensorChain::new(&chain, &device);
        let mut rng = tsl_rng::Rng::seed_from(12);
        let (batch, n) = (8, 5);
        let q = random_q(&mut rng, batch, n);
        let weights: Vec<f64> = (0..batch * 2).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let v = 0.7;
        let objective = |qb: &[f64], wb: &[f64]| {
            let e = chain.effector(qb);
            wb[0] * e[0] + wb[1] * e[1] + v * chain.orientation(qb)
        };

        let qt = Tensor::<2>::from_data(TensorData::new(q.iter().map(|&x| x as f32).collect(), [batch, n]), &device)
            .require_grad();
        let wt =
            Tensor::<2>::from_data(TensorData::new(weights.iter().map(|&x| x as f32).collect(), [batch, 2]), &device);
        let (eff, ori) = tc.pose(qt.clone());
        let loss = (eff * wt).sum() + ori.sum().mul_scalar(v);
        let grads = loss.backward();
        let grad = qt.grad(&grads).unwrap().into_data().try_into_vec::<f32>().unwrap();

        let h = 1e-6;
        for b in 0..batch {
            let wb = &weights[2 * b..2 * b + 2];
            for j in 0..n {
                let mut plus = q[b * n..(b + 1) * n].to_vec();
                let mut minus = plus.clone();
                plus[j] += h;
                minus[j] -= h;
                let fd = (objective(&plus, wb) - objective(&minus, wb)) / (2.0 * h);
                let ad = grad[b * n + j] as f64;
                assert!((fd - ad).abs() < 1e-4, "batch {b} joint {j}: autodiff {ad} vs finite difference {fd}");
            }
        }
    }
}
