//! Gradient clipping by the global L2 norm over all of a module's parameters, as PyTorch's
//! `clip_grad_norm_` (Burn's own `GradientClipping::Norm` clips each tensor separately).

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{DType, FloatDType, Tensor};

/// The added constant of PyTorch's `clip_grad_norm_`: the scale is `max_norm / (norm + EPS)`.
const EPS: f64 = 1e-6;

/// The L2 norm of all of `model`'s float parameter gradients in `grads` taken together
/// (parameters without a gradient count as zero); one read-back from the device.
pub fn global_grad_norm<M: Module>(model: &M, grads: &GradientsParams) -> f64 {
    let mut visitor = SquaredSum { grads, total: None };
    model.visit(&mut visitor);
    match visitor.total {
        Some(total) => f64::from(total.into_scalar::<f32>()).sqrt(),
        None => 0.0,
    }
}

/// Clips `grads` by their global L2 norm over all of `model`'s parameters: when
/// `max_norm / (norm + 1e-6) < 1` every gradient is multiplied by that factor, otherwise they are
/// returned unchanged (PyTorch's `clip_grad_norm_`). Returns the clipped gradients and the norm
/// before clipping. A non-finite norm is returned as is and leaves the gradients unchanged.
pub fn clip_global_norm<M: Module>(model: &M, mut grads: GradientsParams, max_norm: f64) -> (GradientsParams, f64) {
    let norm = global_grad_norm(model, &grads);
    let scale = max_norm / (norm + EPS);
    if scale < 1.0 {
        model.visit(&mut Scale { grads: &mut grads, scale });
    }
    (grads, norm)
}

/// Sums the squares of every gradient into one `[1]` tensor (in F32 for half-precision grads).
struct SquaredSum<'a> {
    grads: &'a GradientsParams,
    total: Option<Tensor<1>>,
}

impl ModuleVisitor for SquaredSum<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let Some(grad) = self.grads.get::<D>(param.id) else {
            return;
        };
        let grad = match grad.dtype() {
            DType::F16 | DType::BF16 => grad.cast(FloatDType::F32),
            _ => grad,
        };
        let squares = grad.square().sum();
        self.total = Some(match self.total.take() {
            Some(total) => total + squares,
            None => squares,
        });
    }
}

/// Multiplies every gradient by `scale`.
struct Scale<'a> {
    grads: &'a mut GradientsParams,
    scale: f64,
}

impl ModuleVisitor for Scale<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(grad) = self.grads.remove::<D>(param.id) {
            self.grads.register::<D>(param.id, grad.mul_scalar(self.scale));
        }
    }
}

#[cfg(test)]
mod tests {
    use burn::module::{Module, ModuleVisitor, Param, ParamId};
    use burn::optim::GradientsParams;
    use burn::tensor::Tensor;

    use super::*;
    use crate::{DeviceKind, Mlp, MlpShape, OptimConfig, Trainer, matrix};

    /// Every parameter's gradient, read out as plain values, in visiting order.
    struct ReadOut<'a> {
        grads: &'a GradientsParams,
        out: Vec<(ParamId, Vec<f32>)>,
    }

    impl ModuleVisitor for ReadOut<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let grad = self.grads.get::<D>(param.id).expect("every parameter has a gradient");
            self.out.push((param.id, grad.into_data().try_into_vec::<f32>().unwrap()));
        }
    }

    fn read_out(model: &Mlp, grads: &GradientsParams) -> Vec<(ParamId, Vec<f32>)> {
        let mut visitor = ReadOut { grads, out: Vec::new() };
        model.visit(&mut visitor);
        visitor.out
    }

    fn norm_of(values: &[(ParamId, Vec<f32>)]) -> f64 {
        values.iter().flat_map(|(_, v)| v).map(|&x| f64::from(x) * f64::from(x)).sum::<f64>().sqrt()
    }

    /// A 3-4-2 MLP (two layers: four tensors) and the gradients of a fixed squared loss.
    fn model_and_grads() -> (Mlp, GradientsParams) {
        let device = DeviceKind::Ndarray.device().unwrap().autodiff();
        device.seed(7);
        let model = Mlp::new(&MlpShape::new(3, &[4], 2), &device);
        let x = matrix(vec![0.5, -1.0, 2.0, 1.5, 0.25, -0.75], 2, 3, &device);
        let y = matrix(vec![3.0, -2.0, 1.0, 4.0], 2, 2, &device);
        let loss = (model.forward(x) - y).square().sum().mul_scalar(5.0);
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        (model, grads)
    }

    #[test]
    fn norm_is_the_l2_norm_over_all_parameters() {
        let (model, grads) = model_and_grads();
        let values = read_out(&model, &grads);
        assert_eq!(values.len(), 4, "two layers, weight and bias each");
        let expected = norm_of(&values);
        // Not the norm of one tensor: every tensor has a non-zero part.
        for (_, v) in &values {
            let part = v.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>().sqrt();
            assert!(part > 1e-3 && part < expected * (1.0 - 1e-3), "{part} vs {expected}");
        }
        let norm = global_grad_norm(&model, &grads);
        assert!((norm - expected).abs() <= 1e-5 * expected, "{norm} vs {expected}");
        let (_, returned) = clip_global_norm(&model, grads, 1e9);
        assert_eq!(returned, norm);
    }

    #[test]
    fn clipping_scales_every_gradient_by_one_factor_to_the_max_norm() {
        let (model, grads) = model_and_grads();
        let before = read_out(&model, &grads);
        let norm = norm_of(&before);
        let max = norm / 7.0;
        let (clipped, returned) = clip_global_norm(&model, grads, max);
        assert!((returned - norm).abs() <= 1e-5 * norm);
        let after = read_out(&model, &clipped);
        let new_norm = norm_of(&after);
        assert!((new_norm - max).abs() <= 1e-4 * max, "{new_norm} vs {max}");
        let factor = max / (returned + 1e-6);
        for ((id_b, b), (id_a, a)) in before.iter().zip(&after) {
            assert_eq!(id_b, id_a);
            assert_eq!(b.len(), a.len());
            for (&x, &y) in b.iter().zip(a) {
                let want = f64::from(x) * factor;
                assert!((f64::from(y) - want).abs() <= 1e-6 * (1.0 + want.abs()), "{y} vs {want}");
            }
        }
    }

    #[test]
    fn a_norm_below_the_max_leaves_gradients_unchanged() {
        let (model, grads) = model_and_grads();
        let before = read_out(&model, &grads);
        let norm = norm_of(&before);
        let (clipped, returned) = clip_global_norm(&model, grads, norm * 1.5);
        assert!((returned - norm).abs() <= 1e-5 * norm);
        assert_eq!(read_out(&model, &clipped), before);
    }

    #[test]
    fn trainer_records_the_global_norm_only_when_clipping() {
        let device = DeviceKind::Ndarray.device().unwrap().autodiff();
        let x = matrix(vec![0.5, -1.0, 2.0, 1.5, 0.25, -0.75], 2, 3, &device);
        let loss_of = |m: &Mlp| m.forward(x.clone()).square().sum().mul_scalar(5.0);
        let (model, _) = model_and_grads();
        let expected = norm_of(&read_out(&model, &GradientsParams::from_grads(loss_of(&model).backward(), &model)));

        let optim =
            OptimConfig { lr: 1e-3, weight_decay: 0.0, lr_final_ratio: 1.0, grad_clip_norm: Some(1e-3), threads: 1 };
        let mut trainer = Trainer::new(&optim);
        assert_eq!(trainer.last_grad_norm(), None);
        let loss = loss_of(&model);
        let _ = trainer.step(model.clone(), loss, 1e-3);
        let got = trainer.last_grad_norm().expect("clipping records the norm");
        assert!((got - expected).abs() <= 1e-5 * expected, "{got} vs {expected}");

        let mut plain = Trainer::new(&OptimConfig { grad_clip_norm: None, ..optim });
        let loss = loss_of(&model);
        let _ = plain.step(model, loss, 1e-3);
        assert_eq!(plain.last_grad_norm(), None);
    }
}
