//! Batched, differentiable forward kinematics of a [`SpatialChain`] on Burn tensors: the tool
//! frame's position and rotation matrix for every row of a joint batch, the F of Eq. 11 of the
//! paper for spatial arms.
//!
//! A revolute joint's motion after its fixed origin is `R_pre Rot(a, q) = cos q A + sin q B + C`
//! with constant `A = R_pre (I - a aᵀ)`, `B = R_pre [a]x`, `C = R_pre a aᵀ` (Rodrigues), so one
//! matrix product `[cos q, sin q, 1] W` gives every joint's 3 x 3 motion for the whole batch.
//! The chain then composes them: `p += R p_pre`, `R = R M_j`, as broadcast products summed over
//! the shared index (faster here than a batch of 3 x 3 matrix products). Fixed
//! joints are folded into the next movable joint's origin, as in the `f64` chain. Gradients come
//! from autodiff; the tests check them against finite differences and the values against the `k`
//! crate in `f64`.

use burn::tensor::{DType, Device, Tensor, TensorData};

use super::chain::SpatialChain;
use super::math::{M3, Pose, V3, mat_mul, mat_vec};

/// A [`SpatialChain`] prepared for batched FK on one device, in one float type.
#[derive(Debug, Clone)]
pub struct TensorSpatialChain {
    dof: usize,
    /// With a mimic joint on the path: `[dof, movable]` and `[1, movable]`, the path's joint
    /// values `q C + o` (a linear map, so autodiff carries the chain rule).
    mimic: Option<(Tensor<2>, Tensor<2>)>,
    /// `[2 dof + 1, 9 dof]`: `[cos q, sin q, 1] W` gives each revolute joint's `R_pre Rot(a, q)`
    /// (row-major, 9 columns per joint); a prismatic joint's block is its constant `R_pre`.
    motion: Tensor<2>,
    /// Per joint `[1, 1, 3]`: the origin offset `p_pre` in the parent joint's frame.
    offsets: Vec<Tensor<3>>,
    /// Per joint: for a prismatic joint, `[1, 1, 3]` the direction `R_pre a` of its travel.
    slides: Vec<Option<Tensor<3>>>,
    /// `[1, 3, 3]` and `[1, 3, 1]`: the base pose in the world.
    base_rotation: Tensor<3>,
    base_position: Tensor<3>,
    /// `[1, 3, 3]` and `[1, 1, 3]`: the fixed joints after the last movable one, then the tool.
    end_rotation: Tensor<3>,
    end_offset: Tensor<3>,
    dtype: DType,
}

fn outer(a: V3, b: V3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i] * b[j]))
}

fn flat(m: &M3) -> impl Iterator<Item = f64> + '_ {
    m.iter().flatten().copied()
}

impl TensorSpatialChain {
    /// `chain` on `device` in the device's default float type (`f32` for training).
    pub fn new(chain: &SpatialChain, device: &Device) -> Self {
        Self::with_dtype(chain, device, DType::F32)
    }

    /// `chain` on `device` in `dtype` (`DType::F64` for checks against `f64` kinematics).
    pub fn with_dtype(chain: &SpatialChain, device: &Device, dtype: DType) -> Self {
        let (segments, end, base) = chain.parts();
        let n = segments.len();
        let mut weights = vec![0.0f64; (2 * n + 1) * 9 * n];
        let mut offsets = Vec::with_capacity(n);
        let mut slides = Vec::with_capacity(n);
        let row = |tensor: V3| Self::constant(tensor.to_vec(), [1, 1, 3], device, dtype);
        for (j, segment) in segments.iter().enumerate() {
            let (r, a) = (segment.pre.rotation, segment.axis);
            let aa = outer(a, a);
            let blocks: [(usize, M3); 3] = if segment.prismatic {
                [(j, [[0.0; 3]; 3]), (n + j, [[0.0; 3]; 3]), (2 * n, r)]
            } else {
                let identity_minus: M3 = std::array::from_fn(|i| std::array::from_fn(|k| f64::from(i == k) - aa[i][k]));
                let skew: M3 = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
                [(j, mat_mul(&r, &identity_minus)), (n + j, mat_mul(&r, &skew)), (2 * n, mat_mul(&r, &aa))]
            };
            for (row, block) in blocks {
                for (k, v) in flat(&block).enumerate() {
                    weights[row * 9 * n + 9 * j + k] += v;
                }
            }
            offsets.push(row(segment.pre.position));
            slides.push(segment.prismatic.then(|| row(mat_vec(&r, a))));
        }
        let rotation = |m: &M3| Self::constant(flat(m).collect(), [1, 3, 3], device, dtype);
        let mimic = chain.mimic_map().map(|(matrix, offsets)| {
            let m = offsets.len();
            (Self::constant(matrix, [chain.dof(), m], device, dtype), Self::constant(offsets, [1, m], device, dtype))
        });
        Self {
            dof: chain.dof(),
            mimic,
            motion: Self::constant(weights, [2 * n + 1, 9 * n], device, dtype),
            offsets,
            slides,
            base_rotation: rotation(&base.rotation),
            base_position: Self::constant(base.position.to_vec(), [1, 3, 1], device, dtype),
            end_rotation: rotation(&end.rotation),
            end_offset: row(end.position),
            dtype,
        }
    }

    fn constant<const D: usize>(values: Vec<f64>, shape: [usize; D], device: &Device, dtype: DType) -> Tensor<D> {
        Tensor::from_data(TensorData::new(values, shape), (device, dtype))
    }

    pub fn dof(&self) -> usize {
        self.dof
    }

    pub fn dtype(&self) -> DType {
        self.dtype
    }

    /// The tool frame for joint values `q` `[batch, dof]`: positions `[batch, 3]` and rotation
    /// matrices `[batch, 3, 3]` (world frame).
    pub fn pose(&self, q: Tensor<2>) -> (Tensor<2>, Tensor<3>) {
        let [batch, dof] = q.dims();
        assert_eq!(dof, self.dof, "one column of q per independent joint");
        let q = match &self.mimic {
            Some((matrix, offsets)) => q.matmul(matrix.clone()) + offsets.clone(),
            None => q,
        };
        let n = self.offsets.len();
        let ones = Tensor::<2>::ones([batch, 1], (&q.device(), self.dtype));
        let motions = Tensor::cat(vec![q.clone().cos(), q.clone().sin(), ones], 1).matmul(self.motion.clone());
        // The base's rotation and position broadcast over the batch until the first joint.
        let mut rotation = self.base_rotation.clone();
        let mut position = self.base_position.clone();
        for j in 0..n {
            position = position + rotate(rotation.clone(), self.offsets[j].clone());
            if let Some(slide) = &self.slides[j] {
                let travel = q.clone().slice([0..batch, j..j + 1]).reshape([batch, 1, 1]);
                position = position + rotate(rotation.clone(), slide.clone()) * travel;
            }
            let m = motions.clone().slice([0..batch, 9 * j..9 * (j + 1)]).reshape([batch, 3, 3]);
            rotation = compose(rotation, m);
        }
        let position = (position + rotate(rotation.clone(), self.end_offset.clone())).expand([batch, 3, 1]);
        (position.reshape([batch, 3]), compose(rotation, self.end_rotation.clone()).expand([batch, 3, 3]))
    }

    /// [`Self::pose`] with each rotation flattened row-major: `[batch, 3]` and `[batch, 9]`.
    pub fn pose_rows(&self, q: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let batch = q.dims()[0];
        let (position, rotation) = self.pose(q);
        (position, rotation.reshape([batch, 9]))
    }
}

/// `R v` for rotations `[b, 3, 3]` and vectors as rows `[1, 1, 3]`: `[b, 3, 1]`. Broadcast
/// products and a sum over 9 values a row cost less than a batch of 3 x 3 matrix products.
fn rotate(rotation: Tensor<3>, vector: Tensor<3>) -> Tensor<3> {
    (rotation * vector).sum_dim(2)
}

/// `A B` for rotations `[a, 3, 3]` and `[b, 3, 3]` (a or b may be 1: broadcast), as a broadcast
/// product `[., 3, 3, 1] * [., 1, 3, 3]` summed over the shared index.
fn compose(a: Tensor<3>, b: Tensor<3>) -> Tensor<3> {
    let (na, nb) = (a.dims()[0], b.dims()[0]);
    let product = a.reshape([na, 3, 3, 1]) * b.reshape([nb, 1, 3, 3]);
    product.sum_dim(2).reshape([na.max(nb), 3, 3])
}

/// A [`Pose`] as one row of [`TensorSpatialChain::pose_rows`]: position then row-major rotation.
pub fn pose_row(pose: &Pose) -> [f64; 12] {
    let mut row = [0.0; 12];
    row[..3].copy_from_slice(&pose.position);
    for (cell, v) in row[3..].iter_mut().zip(flat(&pose.rotation)) {
        *cell = v;
    }
    row
}
