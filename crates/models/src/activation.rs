//! tanh, the one activation of every network here, as one fused pass forward and one backward.
//!
//! Burn 0.22's CPU backends compute `tanh` with a scalar libm call per element, and a tanh composed
//! of Burn ops (`1 - 2 / (exp(2x) + 1)`) costs six element passes forward and as many backward,
//! each with its own output buffer; in a cVAE step at batch 4096 that was the largest share of the
//! time (libm `expf` alone 25 % of `tsl bench` under perf). Here tanh is a Burn backend extension:
//! on Flex and NdArray the forward is one in-place pass of a rational tanh that vectorises
//! ([`fast_tanh`], the same function the plain-Rust [`crate::DenseMlp`] forward uses, so a policy
//! acts the same in training and in rollouts), and the autodiff backward is one pass of
//! `grad * (1 - y^2)` on the saved output. Other backends (wgpu, cuda) take the composite of Burn
//! ops, so the same model code runs everywhere.

// Burn 0.22 marks burn-ndarray deprecated; it is still the project's default CPU backend.
#![allow(deprecated)]

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind, unary};
use burn::backend::ops::FloatTensorOps;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Backend, Flex, NdArray, backend_extension};
use burn::tensor::Tensor;

/// tanh of every element; fused on the CPU backends, composed of Burn ops elsewhere.
pub fn tanh<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    if crate::device::is_cpu(x.device().as_dispatch()) {
        Tensor::from_dispatch(<burn::backend::Dispatch as FusedTanh>::fused_tanh(x.into_dispatch()))
    } else {
        tanh_composite(x)
    }
}

/// tanh(x) = 1 - 2 / (exp(2x) + 1) from Burn ops: exact limits (exp overflowing gives +-1), and
/// the path of the backends without the fused kernel.
pub fn tanh_composite<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    x.mul_scalar(2.0).exp().add_scalar(1.0).recip().mul_scalar(-2.0).add_scalar(1.0)
}

/// tanh as a clamped rational function (the odd 13/6 fit Eigen uses for f32): plain arithmetic
/// that vectorises, within 2e-6 of libm's tanh (tested), where libm's tanhf costs tens of
/// nanoseconds an element.
#[inline(always)]
pub(crate) fn fast_tanh(x: f32) -> f32 {
    const CLAMP: f32 = 7.905_311;
    let x = x.clamp(-CLAMP, CLAMP);
    let x2 = x * x;
    let mut p = x2 * -2.760_768_5e-16 + 2.000_188e-13;
    p = x2 * p + -8.604_672e-11;
    p = x2 * p + 5.122_297e-8;
    p = x2 * p + 1.485_722_4e-5;
    p = x2 * p + 6.372_619_3e-4;
    p = x2 * p + 4.893_524_6e-3;
    p *= x;
    let mut q = x2 * 1.198_258_4e-6 + 1.185_347_1e-4;
    q = x2 * q + 2.268_434_6e-3;
    q = x2 * q + 4.893_525e-3;
    p / q
}

/// The derivative of tanh from its output: `grad * (1 - y^2)`.
#[inline]
fn tanh_grad(grad: f32, y: f32) -> f32 {
    grad * (1.0 - y * y)
}

/// The extension: the forward, and the backward from the forward's output.
#[backend_extension(Autodiff, Flex, NdArray)]
pub trait FusedTanh: Backend {
    fn fused_tanh(x: FloatTensor<Self>) -> FloatTensor<Self>;
    fn fused_tanh_backward(output: FloatTensor<Self>, grad: FloatTensor<Self>) -> FloatTensor<Self>;
}

impl FusedTanh for Flex {
    fn fused_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        // In place when `x` is contiguous and not shared (the output of a Linear layer is).
        burn_flex::ops::unary::unary_op(x, fast_tanh, f64::tanh)
    }

    fn fused_tanh_backward(output: FloatTensor<Self>, grad: FloatTensor<Self>) -> FloatTensor<Self> {
        burn_flex::ops::binary::binary_op(grad, output, tanh_grad, |g, y| g * (1.0 - y * y), None)
    }
}

impl FusedTanh for NdArray {
    fn fused_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        use burn_ndarray::NdArrayTensor;
        match x {
            // `into_owned` copies only when the array is shared, so a Linear output is updated in place.
            NdArrayTensor::F32(storage) => {
                let mut array = storage.into_owned();
                array.mapv_inplace(fast_tanh);
                NdArrayTensor::from(array)
            }
            other => Self::float_tanh(other),
        }
    }

    fn fused_tanh_backward(output: FloatTensor<Self>, grad: FloatTensor<Self>) -> FloatTensor<Self> {
        use burn_ndarray::NdArrayTensor;
        match (grad, output) {
            (NdArrayTensor::F32(grad), NdArrayTensor::F32(output)) => {
                let mut grad = grad.into_owned();
                grad.zip_mut_with(&output.view(), |g, &y| *g = tanh_grad(*g, y));
                NdArrayTensor::from(grad)
            }
            (grad, output) => {
                let one_minus_square =
                    Self::float_add_scalar(Self::float_neg(Self::float_mul(output.clone(), output)), 1f32.into());
                Self::float_mul(grad, one_minus_square)
            }
        }
    }
}

impl<B: Backend + FusedTanh, C: CheckpointStrategy> FusedTanh for Autodiff<B, C> {
    fn fused_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        #[derive(Debug)]
        struct TanhBackward;

        impl<B: Backend + FusedTanh> Backward<B, 1> for TanhBackward {
            /// The forward's output: the backward needs nothing else.
            type State = FloatTensor<B>;

            fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
                let output = ops.state;
                unary::<B, _>(ops.parents, ops.node, grads, |grad| B::fused_tanh_backward(output, grad));
            }
        }

        match TanhBackward.prepare::<C>([x.node()]).compute_bound().stateful() {
            OpsKind::Tracked(prep) => {
                let output = B::fused_tanh(x.into_primitive());
                prep.finish(output.clone(), output)
            }
            OpsKind::UnTracked(prep) => prep.finish(B::fused_tanh(x.into_primitive())),
        }
    }

    fn fused_tanh_backward(output: FloatTensor<Self>, grad: FloatTensor<Self>) -> FloatTensor<Self> {
        // Only the backward pass above calls the backward, on the inner backend; a second-order
        // gradient would come here and goes through differentiable ops.
        let square = Self::float_mul(output.clone(), output);
        Self::float_mul(grad, Self::float_add_scalar(Self::float_neg(square), 1f32.into()))
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Tensor};

    use super::{tanh, tanh_composite};

    fn devices() -> Vec<Device> {
        #[allow(deprecated)]
        let ndarray = Device::ndarray();
        vec![ndarray, Device::flex()]
    }

    fn values(t: Tensor<2>) -> Vec<f32> {
        t.into_data().to_vec::<f32>().unwrap()
    }

    #[test]
    fn fast_tanh_matches_tanh() {
        let mut worst = 0.0f32;
        for i in -20_000..=20_000 {
            let x = i as f32 * 1e-3;
            worst = worst.max((super::fast_tanh(x) - x.tanh()).abs());
        }
        assert!(worst < 2e-6, "worst error {worst}");
    }

    /// The fused forward against the composite one, on a shared input (not updated in place)
    /// and on both CPU backends, with and without autodiff.
    #[test]
    fn the_fused_tanh_equals_the_composite_and_leaves_shared_inputs_alone() {
        let xs: Vec<f32> = (0..6 * 37).map(|i| (i as f32 * 0.173).sin() * 4.0).collect();
        for device in devices() {
            for device in [device.clone(), device.autodiff()] {
                let x = Tensor::<1>::from_floats(xs.as_slice(), &device).reshape([6, 37]);
                let fused = values(tanh(x.clone()));
                let composite = values(tanh_composite(x.clone()));
                assert_eq!(values(x), xs, "the input was changed on {device:?}");
                let worst = fused.iter().zip(&composite).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
                assert!(worst < 3e-6, "{device:?}: fused and composite differ by {worst}");
            }
        }
    }

    /// The hand-written backward against central finite differences of the forward, through
    /// a weighted sum so every element's gradient counts, and against the composite's autodiff.
    #[test]
    fn the_fused_backward_matches_finite_differences() {
        let xs: Vec<f32> = (0..4 * 9).map(|i| (i as f32 * 0.41).cos() * 2.5).collect();
        let weights: Vec<f32> = (0..4 * 9).map(|i| 0.5 + (i as f32 * 0.77).sin()).collect();
        for device in devices() {
            let ad = device.clone().autodiff();
            let weight = Tensor::<1>::from_floats(weights.as_slice(), &ad).reshape([4, 9]);
            let grad_of = |f: fn(Tensor<2>) -> Tensor<2>| {
                let x = Tensor::<1>::from_floats(xs.as_slice(), &ad).reshape([4, 9]).require_grad();
                let grads = (f(x.clone()) * weight.clone()).sum().backward();
                x.grad(&grads).unwrap().into_data().to_vec::<f32>().unwrap()
            };
            let fused = grad_of(tanh);
            let composite = grad_of(tanh_composite);
            let h = 1e-3f64;
            for (i, ((&x, &w), (&g, &c))) in xs.iter().zip(&weights).zip(fused.iter().zip(&composite)).enumerate() {
                let f = |v: f64| super::fast_tanh(v as f32) as f64;
                let numeric = w as f64 * (f(x as f64 + h) - f(x as f64 - h)) / (2.0 * h);
                assert!(
                    (g as f64 - numeric).abs() < 1e-4,
                    "{device:?} element {i}: {g} vs finite difference {numeric}"
                );
                assert!((g - c).abs() < 1e-5, "{device:?} element {i}: {g} vs composite {c}");
            }
        }
    }

    /// An untracked input (no gradient wanted) still goes through the fused path and a tracked
    /// parameter beside it still gets its gradient.
    #[test]
    fn an_untracked_input_mixes_with_tracked_ones() {
        let ad = Device::flex().autodiff();
        let constant = Tensor::<2>::from_floats([[0.3, -1.2]], &ad);
        let param = Tensor::<2>::from_floats([[0.5, 0.25]], &ad).require_grad();
        let out = tanh(constant.clone()) + tanh(param.clone() * constant);
        let grads = out.sum().backward();
        let g = param.grad(&grads).unwrap().into_data().to_vec::<f32>().unwrap();
        let expected = [0.3 * (1.0 - (0.15f32).tanh().powi(2)), -1.2 * (1.0 - (0.3f32).tanh().powi(2))];
        for (a, b) in g.iter().zip(expected) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }
}
