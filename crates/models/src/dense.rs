//! A plain-Rust forward pass over weights copied out of a Burn [`Mlp`](crate::Mlp).
//!
//! Rollouts and evaluation only need inference on small batches, where Burn's per-operation
//! overhead dominates (Burn 0.22's CPU backends run every small op through its own allocation and
//! dispatch); this forward allocates one buffer
//! per layer per call, keeps its accumulators in registers, and matches Burn's to 1e-5 (tested).

use crate::activation::fast_tanh;
use crate::mlp::Mlp;

#[derive(Debug, Clone, PartialEq)]
pub struct DenseMlp {
    /// Per layer: weights row-major `[in, out]`, bias `[out]`, and the two widths.
    pub(crate) layers: Vec<DenseLayer>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DenseLayer {
    pub(crate) weight: Vec<f32>,
    pub(crate) bias: Vec<f32>,
    pub(crate) input: usize,
    pub(crate) output: usize,
}

impl DenseMlp {
    pub fn from_mlp(mlp: &Mlp) -> Self {
        let widths = mlp.shape().0;
        let layers = mlp
            .export()
            .into_iter()
            .zip(widths.windows(2))
            .map(|((weight, bias), w)| DenseLayer { weight, bias, input: w[0], output: w[1] })
            .collect();
        Self { layers }
    }

    pub fn input_dim(&self) -> usize {
        self.layers[0].input
    }

    pub fn output_dim(&self) -> usize {
        self.layers.last().map(|l| l.output).unwrap_or(0)
    }

    /// `input` is row-major `[batch, input_dim]`; returns `[batch, output_dim]`.
    pub fn forward(&self, input: &[f32]) -> Vec<f32> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked on the line above).
            return unsafe { self.forward_avx(input) };
        }
        self.forward_portable(input)
    }

    /// [`forward`](Self::forward) compiled for AVX's 8-lane registers (the default x86-64 target
    /// has only SSE2's 4). AVX alone, not FMA: every product is rounded before its sum, as on
    /// SSE2, so both give the same bits. Single-row forwards are most of an own-state replay's
    /// time, and AVX (with blocks of 64 outputs) makes them faster: docs/method.md, "Speed" (the
    /// rollout's plain-Rust forward), and the timings in the history it names.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn forward_avx(&self, input: &[f32]) -> Vec<f32> {
        self.forward_portable(input)
    }

    #[inline(always)]
    fn forward_portable(&self, input: &[f32]) -> Vec<f32> {
        let batch = input.len() / self.input_dim();
        assert_eq!(batch * self.input_dim(), input.len(), "input length is not a multiple of the input width");
        let mut current = input.to_vec();
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            let mut next = vec![0.0f32; batch * layer.output];
            for (row_in, row_out) in current.chunks_exact(layer.input).zip(next.chunks_exact_mut(layer.output)) {
                row_out.copy_from_slice(&layer.bias);
                row_times_matrix(row_in, &layer.weight, row_out);
            }
            if i < last {
                // One pass over the whole layer output, so the loop vectorises.
                next.iter_mut().for_each(|o| *o = fast_tanh(*o));
            }
            current = next;
        }
        current
    }
}

/// `out += input * weight` for one row (`weight` row-major `[input.len(), out.len()]`).
///
/// Outputs go in blocks of 64 (then 16, 4 and one) held in a local array, so the accumulators
/// stay in registers over the whole input row instead of being loaded and stored for every input:
/// about 5x faster than the plain axpy loop at width 64 (a 9-64-64-4 forward at batch 64 went
/// from 260 to 80 us in a standalone timing, with blocks of 16). A block of 64 is 8 AVX
/// registers, enough independent sums to hide the adds' latency (a block of 16 is 2, and waited on
/// them). Each output still sums its inputs in order, so the result is the same to the bit.
#[inline(always)]
fn row_times_matrix(input: &[f32], weight: &[f32], out: &mut [f32]) {
    let width = out.len();
    let mut start = 0;
    start = accumulate_blocks::<64>(input, weight, out, start);
    start = accumulate_blocks::<16>(input, weight, out, start);
    start = accumulate_blocks::<4>(input, weight, out, start);
    accumulate_blocks::<1>(input, weight, out, start);
    debug_assert_eq!(width, out.len());
}

/// Accumulates outputs `start..` in blocks of `B` while whole blocks fit; returns where it stopped.
#[inline(always)]
fn accumulate_blocks<const B: usize>(input: &[f32], weight: &[f32], out: &mut [f32], mut start: usize) -> usize {
    let width = out.len();
    while start + B <= width {
        let mut acc = [0.0f32; B];
        acc.copy_from_slice(&out[start..start + B]);
        for (k, x) in input.iter().enumerate() {
            let w = &weight[k * width + start..k * width + start + B];
            for j in 0..B {
                acc[j] += x * w[j];
            }
        }
        out[start..start + B].copy_from_slice(&acc);
        start += B;
    }
    start
}

#[cfg(test)]
mod tests {
    /// Every block path (64, 16, 4 and single outputs) against the textbook triple loop.
    #[test]
    fn row_times_matrix_matches_the_plain_product() {
        for (inputs, width) in [(9, 64), (10, 128), (5, 87), (5, 23), (3, 4), (7, 1), (2, 37)] {
            let input: Vec<f32> = (0..inputs).map(|i| (i as f32 * 0.7).sin()).collect();
            let weight: Vec<f32> = (0..inputs * width).map(|i| (i as f32 * 0.31).cos()).collect();
            let mut out: Vec<f32> = (0..width).map(|j| j as f32 * 0.01).collect();
            let mut expected = out.clone();
            for (j, e) in expected.iter_mut().enumerate() {
                for (k, x) in input.iter().enumerate() {
                    *e += x * weight[k * width + j];
                }
            }
            super::row_times_matrix(&input, &weight, &mut out);
            assert_eq!(out, expected, "{inputs} x {width}");
        }
    }

    /// The forward the CPU gets (AVX where it has it) gives the portable build's bits.
    #[test]
    fn the_dispatched_forward_is_the_portable_one_to_the_bit() {
        let widths = [10, 128, 128, 5];
        let layers = widths
            .windows(2)
            .enumerate()
            .map(|(l, w)| super::DenseLayer {
                weight: (0..w[0] * w[1]).map(|i| ((i * 7 + l) as f32 * 0.013).sin() * 0.3).collect(),
                bias: (0..w[1]).map(|j| (j as f32 * 0.17).cos() * 0.1).collect(),
                input: w[0],
                output: w[1],
            })
            .collect();
        let mlp = super::DenseMlp { layers };
        let input: Vec<f32> = (0..3 * widths[0]).map(|i| (i as f32 * 0.41).sin() * 2.0).collect();
        let out = mlp.forward(&input);
        assert_eq!(out.len(), 3 * widths[3]);
        assert_eq!(out, mlp.forward_portable(&input));
    }
}
