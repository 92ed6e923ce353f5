//! The gradient of a [`DenseMlp`] in plain Rust: a forward that keeps every layer's output, and
//! the backward through it, with the matrix products on the `gemm` crate (the kernels Burn's
//! Flex backend calls, here without a graph, an allocation per operation or a dispatch).
//!
//! For training steps whose loss gradient with respect to the network's output is written by
//! hand (a task's analytic TSL step, `tsl_transfer::AnalyticLoss`): the caller runs [`DenseMlp::forward_trace`], computes
//! d loss / d output itself, and [`DenseMlp::backward`] gives every layer's weight and bias
//! gradient, which [`Mlp::gradients`](crate::Mlp::gradients) hands to Burn's optimiser. The
//! products sum in another order than Burn's, so results match its autodiff to rounding (tested
//! against it, and against finite differences), not to the bit; the same inputs give the same
//! bits every run (`gemm` runs here on one thread; callers split the batch themselves).

use crate::activation::fast_tanh;
use crate::dense::DenseMlp;
use crate::mlp::LayerWeights;

/// One forward pass kept for the backward: the input and every layer's output (after tanh for
/// the hidden layers; the last is the network's output), row-major `[rows, width]`.
#[derive(Debug, Clone)]
pub struct DenseTrace {
    rows: usize,
    input: Vec<f32>,
    outputs: Vec<Vec<f32>>,
}

impl DenseTrace {
    /// The network's output `[rows, output_dim]`.
    pub fn output(&self) -> &[f32] {
        self.outputs.last().expect("an MLP has at least one layer")
    }
}

/// A row-major matrix operand of [`product`]: its first element and its row and column strides.
#[derive(Clone, Copy)]
struct Operand<'a> {
    data: &'a [f32],
    row_stride: usize,
    column_stride: usize,
}

impl<'a> Operand<'a> {
    /// `data` as `[_, width]` row-major.
    fn rows(data: &'a [f32], width: usize) -> Self {
        Self { data, row_stride: width, column_stride: 1 }
    }

    /// The transpose of `data` taken as `[_, width]` row-major.
    fn transposed(data: &'a [f32], width: usize) -> Self {
        Self { data, row_stride: 1, column_stride: width }
    }
}

/// `dst [m, n] (row-major) = (dst if accumulate) + lhs [m, k] * rhs [k, n]`.
fn product(m: usize, n: usize, k: usize, dst: &mut [f32], lhs: Operand, rhs: Operand, accumulate: bool) {
    let last = |o: &Operand, r: usize, c: usize| (r - 1) * o.row_stride + (c - 1) * o.column_stride;
    assert!(dst.len() >= m * n, "the product's destination is too small");
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            dst[..m * n].fill(0.0);
        }
        return;
    }
    assert!(lhs.data.len() > last(&lhs, m, k) && rhs.data.len() > last(&rhs, k, n), "operand out of range");
    // SAFETY: the asserts above keep every element the strides reach inside the slices, and
    // `dst` is borrowed mutably, so it overlaps neither operand.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            lhs.data.as_ptr(),
            lhs.column_stride as isize,
            lhs.row_stride as isize,
            rhs.data.as_ptr(),
            rhs.column_stride as isize,
            rhs.row_stride as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

impl DenseMlp {
    /// The forward pass of `input` (row-major `[rows, input_dim]`), every layer's output kept.
    pub fn forward_trace(&self, input: Vec<f32>) -> DenseTrace {
        let rows = input.len() / self.input_dim();
        assert_eq!(rows * self.input_dim(), input.len(), "input length is not a multiple of the input width");
        let last = self.layers.len() - 1;
        let mut outputs: Vec<Vec<f32>> = Vec::with_capacity(self.layers.len());
        for (i, layer) in self.layers.iter().enumerate() {
            let x = if i == 0 { &input } else { &outputs[i - 1] };
            let mut y = vec![0.0f32; rows * layer.output];
            product(
                rows,
                layer.output,
                layer.input,
                &mut y,
                Operand::rows(x, layer.input),
                Operand::rows(&layer.weight, layer.output),
                false,
            );
            // The bias and the activation in one pass over the product.
            for row in y.chunks_exact_mut(layer.output) {
                if i < last {
                    row.iter_mut().zip(&layer.bias).for_each(|(v, b)| *v = fast_tanh(*v + b));
                } else {
                    row.iter_mut().zip(&layer.bias).for_each(|(v, b)| *v += b);
                }
            }
            outputs.push(y);
        }
        DenseTrace { rows, input, outputs }
    }

    /// The gradient of a loss with respect to every layer's weight `[in, out]` and bias, from its
    /// gradient `output_grad` `[rows, output_dim]` with respect to `trace`'s output.
    pub fn backward(&self, trace: &DenseTrace, output_grad: &[f32]) -> Vec<LayerWeights> {
        let rows = trace.rows;
        assert_eq!(output_grad.len(), rows * self.output_dim(), "one output gradient per output");
        let mut grads: Vec<LayerWeights> = Vec::with_capacity(self.layers.len());
        let mut delta = output_grad.to_vec();
        for (i, layer) in self.layers.iter().enumerate().rev() {
            let x = if i == 0 { &trace.input } else { &trace.outputs[i - 1] };
            let mut weight = vec![0.0f32; layer.input * layer.output];
            product(
                layer.input,
                layer.output,
                rows,
                &mut weight,
                Operand::transposed(x, layer.input),
                Operand::rows(&delta, layer.output),
                false,
            );
            let mut bias = vec![0.0f32; layer.output];
            for row in delta.chunks_exact(layer.output) {
                bias.iter_mut().zip(row).for_each(|(b, d)| *b += d);
            }
            grads.push((weight, bias));
            if i > 0 {
                let mut before = vec![0.0f32; rows * layer.input];
                product(
                    rows,
                    layer.input,
                    layer.output,
                    &mut before,
                    Operand::rows(&delta, layer.output),
                    Operand::transposed(&layer.weight, layer.output),
                    false,
                );
                // Through the tanh of the layer below, from its saved output: 1 - y^2.
                before.iter_mut().zip(x).for_each(|(g, y)| *g *= 1.0 - y * y);
                delta = before;
            }
        }
        grads.reverse();
        grads
    }
}

/// Adds `from` into `into`, layer by layer (the gradients of two parts of a batch).
pub fn add_layer_gradients(into: &mut [LayerWeights], from: &[LayerWeights]) {
    assert_eq!(into.len(), from.len(), "gradients of two different networks");
    for ((wi, bi), (wf, bf)) in into.iter_mut().zip(from) {
        wi.iter_mut().zip(wf).for_each(|(a, b)| *a += b);
        bi.iter_mut().zip(bf).for_each(|(a, b)| *a += b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::optim::GradientsParams;

    use crate::{DeviceKind, Mlp, MlpShape, matrix, seeded};

    fn network(widths: &[usize]) -> (Mlp, DenseMlp) {
        let device = DeviceKind::Ndarray.device().unwrap();
        let mlp = seeded(&device, 3, |device| Mlp::new(&MlpShape(widths.to_vec()), device));
        let dense = DenseMlp::from_mlp(&mlp);
        (mlp, dense)
    }

    fn inputs(rows: usize, width: usize) -> Vec<f32> {
        (0..rows * width).map(|i| (i as f32 * 0.37).sin() * 1.5).collect()
    }

    /// The traced forward is the plain forward, to rounding.
    #[test]
    fn the_traced_forward_is_the_forward() {
        let (_, dense) = network(&[6, 32, 17, 3]);
        let x = inputs(9, 6);
        let traced = dense.forward_trace(x.clone());
        let plain = dense.forward(&x);
        assert_eq!(traced.output().len(), plain.len());
        for (a, b) in traced.output().iter().zip(&plain) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }

    /// The loss sum(output * g) for fixed g: each weight's and bias's gradient from the backward
    /// matches a central finite difference of the loss (in f64 sums of the f32 forward).
    #[test]
    fn the_backward_matches_finite_differences() {
        let widths = [4, 8, 5, 2];
        let (mlp, dense) = network(&widths);
        let rows = 6;
        let x = inputs(rows, widths[0]);
        let g: Vec<f32> = (0..rows * 2).map(|i| (i as f32 * 0.9).cos()).collect();
        let loss = |layers: &[LayerWeights]| -> f64 {
            let device = DeviceKind::Ndarray.device().unwrap();
            let net = DenseMlp::from_mlp(&Mlp::from_layers(layers, &device).unwrap());
            net.forward(&x).iter().zip(&g).map(|(o, g)| f64::from(*o) * f64::from(*g)).sum()
        };
        let grads = dense.backward(&dense.forward_trace(x.clone()), &g);
        let layers = mlp.export();
        let h = 1e-2f32;
        let mut checked = 0;
        for (l, (weight, bias)) in layers.iter().enumerate() {
            for (which, len) in [(0, weight.len()), (1, bias.len())] {
                for k in (0..len).step_by(3) {
                    let nudged = |delta: f32| {
                        let mut copy = layers.clone();
                        if which == 0 {
                            copy[l].0[k] += delta
                        } else {
                            copy[l].1[k] += delta
                        }
                        loss(&copy)
                    };
                    let numeric = (nudged(h) - nudged(-h)) / (2.0 * f64::from(h));
                    let analytic = f64::from(if which == 0 { grads[l].0[k] } else { grads[l].1[k] });
                    assert!(
                        (numeric - analytic).abs() < 2e-3 * (1.0 + numeric.abs()),
                        "layer {l} {} {k}: numeric {numeric}, backward {analytic}",
                        if which == 0 { "weight" } else { "bias" }
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 30);
    }

    /// The same gradients as Burn's autodiff of the same loss.
    #[test]
    fn the_backward_is_burns_autodiff() {
        let widths = [11, 64, 64, 5];
        let device = DeviceKind::Flex.device().unwrap().autodiff();
        let mlp = seeded(&device, 5, |device| Mlp::new(&MlpShape(widths.to_vec()), device));
        let dense = DenseMlp::from_mlp(&mlp);
        let rows = 37;
        let x = inputs(rows, widths[0]);
        let g: Vec<f32> = (0..rows * 5).map(|i| (i as f32 * 0.23).cos() * 0.1).collect();
        let out = mlp.forward(matrix(x.clone(), rows, widths[0], &device));
        let burn_grads = (out * matrix(g.clone(), rows, 5, &device)).sum().backward();
        let theirs = mlp.gradient_layers(&GradientsParams::from_grads(burn_grads, &mlp));
        let ours = mlp.gradient_layers(&mlp.gradients(&dense.backward(&dense.forward_trace(x), &g)));
        let mut compared = 0;
        for ((wa, ba), (wb, bb)) in ours.iter().zip(&theirs) {
            for (p, q) in wa.iter().chain(ba).zip(wb.iter().chain(bb)) {
                assert!((p - q).abs() < 1e-5 * (1.0 + q.abs()), "{p} vs {q}");
                compared += 1;
            }
        }
        let parameters: usize = widths.windows(2).map(|w| (w[0] + 1) * w[1]).sum();
        assert_eq!(compared, parameters);
    }
}
