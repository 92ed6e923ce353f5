//! The one feed-forward network every model here is built from: Linear layers with tanh between
//! them and a linear output, Xavier-initialised (Sect. 5.2 of the paper).

use burn::module::{Module, Param};
use burn::nn::{Initializer, Linear, LinearConfig};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::activation::tanh;

/// One layer's weight (`[in, out]` row-major) and bias, as [`Mlp::export`] gives them.
pub type LayerWeights = (Vec<f32>, Vec<f32>);

/// Layer widths from input to output, e.g. `[7, 64, 64, 5]`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MlpShape(pub Vec<usize>);

impl MlpShape {
    pub fn new(input: usize, hidden: &[usize], output: usize) -> Self {
        let mut widths = vec![input];
        widths.extend_from_slice(hidden);
        widths.push(output);
        Self(widths)
    }
    pub fn input(&self) -> usize {
        self.0[0]
    }
    pub fn output(&self) -> usize {
        *self.0.last().expect("an MLP shape has at least two widths")
    }
}

#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Linear>,
}

impl Mlp {
    /// Xavier-uniform weights; the random stream is the device's (seed it with `device.seed`).
    pub fn new(shape: &MlpShape, device: &Device) -> Self {
        assert!(shape.0.len() >= 2, "an MLP needs an input and an output width");
        let layers = shape
            .0
            .windows(2)
            .map(|w| {
                LinearConfig::new(w[0], w[1]).with_initializer(Initializer::XavierUniform { gain: 1.0 }).init(device)
            })
            .collect();
        Self { layers }
    }

    /// An MLP with these weights and biases, each layer's weight `[in, out]` row-major as
    /// [`Mlp::export`] gives them; widths that do not chain are an error naming the layer.
    pub fn from_layers(layers: &[LayerWeights], device: &Device) -> Result<Self, String> {
        if layers.is_empty() {
            return Err("an MLP needs at least one layer".into());
        }
        let mut previous: Option<usize> = None;
        let mut built = Vec::with_capacity(layers.len());
        for (i, (weight, bias)) in layers.iter().enumerate() {
            let out = bias.len();
            if out == 0 || weight.len() % out != 0 {
                return Err(format!("layer {i}: {} weights do not fit {out} outputs", weight.len()));
            }
            let input = weight.len() / out;
            if previous.is_some_and(|p| p != input) {
                return Err(format!("layer {i} takes {input} inputs, the layer before gives {}", previous.unwrap()));
            }
            previous = Some(out);
            built.push(Linear {
                weight: Param::from_tensor(Tensor::from_data(TensorData::new(weight.clone(), [input, out]), device)),
                bias: Some(Param::from_tensor(Tensor::from_data(TensorData::new(bias.clone(), [out]), device))),
            });
        }
        Ok(Self { layers: built })
    }

    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i < last {
                x = tanh(x);
            }
        }
        x
    }

    /// Draws every parameter not drawn yet, in the order a forward pass reads them (each layer's
    /// weight, then its bias). Burn draws a new module's parameters lazily, at their first read
    /// from the process's random stream: a model first read by something other than a forward
    /// ([`shape`](Self::shape) reads the weights alone, [`export`](Self::export) layer by layer)
    /// would get other values from the same seed. Call it inside [`seeded`](crate::seeded).
    pub fn initialize_now(&self) {
        for layer in &self.layers {
            let _ = layer.weight.val();
            if let Some(bias) = &layer.bias {
                let _ = bias.val();
            }
        }
    }

    pub fn shape(&self) -> MlpShape {
        let mut widths = vec![self.layers[0].weight.dims()[0]];
        widths.extend(self.layers.iter().map(|l| l.weight.dims()[1]));
        MlpShape(widths)
    }

    /// Weights and biases of every layer as plain row-major f32 (`[in, out]`), for the
    /// plain-Rust forward in [`crate::DenseMlp`] and for checkpoints.
    pub fn export(&self) -> Vec<LayerWeights> {
        self.layers
            .iter()
            .map(|l| {
                let w = l.weight.val().into_data().try_into_vec::<f32>().expect("f32 weights");
                let b = match &l.bias {
                    Some(b) => b.val().into_data().try_into_vec::<f32>().expect("f32 bias"),
                    None => vec![0.0; l.weight.dims()[1]],
                };
                (w, b)
            })
            .collect()
    }
    /// `layers` (each layer's weight `[in, out]` and bias gradient, as
    /// [`DenseMlp::backward`](crate::DenseMlp::backward) gives them) as the gradients of this
    /// network's parameters, for Burn's optimiser.
    pub fn gradients(&self, layers: &[LayerWeights]) -> GradientsParams {
        assert_eq!(layers.len(), self.layers.len(), "one gradient per layer");
        let mut grads = GradientsParams::new();
        for (layer, (weight, bias)) in self.layers.iter().zip(layers) {
            let device = layer.weight.val().device();
            let dims = layer.weight.dims();
            // On the parameters' device without its autodiff, where Burn's own gradients live.
            let tensor = Tensor::<2>::from_data(TensorData::new(weight.clone(), dims), &device).inner();
            grads.register(layer.weight.id, tensor);
            if let Some(b) = &layer.bias {
                grads.register(b.id, Tensor::<1>::from_data(TensorData::new(bias.clone(), [dims[1]]), &device).inner());
            }
        }
        grads
    }

    /// Every layer's weight and bias gradient in `grads` (absent ones as zeros), the inverse of
    /// [`gradients`](Self::gradients).
    #[cfg(test)]
    pub(crate) fn gradient_layers(&self, grads: &GradientsParams) -> Vec<LayerWeights> {
        let read = |t: Option<Tensor<1>>, len: usize| match t {
            Some(t) => t.into_data().try_into_vec::<f32>().expect("f32 gradients"),
            None => vec![0.0; len],
        };
        self.layers
            .iter()
            .map(|l| {
                let [input, output] = l.weight.dims();
                let weight = read(grads.get::<2>(l.weight.id).map(|t| t.reshape([input * output])), input * output);
                let bias = read(l.bias.as_ref().and_then(|b| grads.get::<1>(b.id)), output);
                (weight, bias)
            })
            .collect()
    }
}

/// The layers of an MLP `f` (as [`Mlp::export`] gives them) rewritten as `g(x) = f(A x + c)`,
/// where `A` is `[f's inputs][x_dim]` row-major and `c` has f's input width: only the first
/// layer changes (its weight becomes `A^T W`, its bias `b + c W`), so `g` is exact, not fitted.
/// This is how a controller whose input is a fixed affine function of another input (a code made
/// from an observation, a normalised observation) becomes a network on that input.
pub fn compose_affine_input(
    layers: &[LayerWeights],
    a: &[f64],
    c: &[f64],
    x_dim: usize,
) -> Result<Vec<LayerWeights>, String> {
    let Some((weight, bias)) = layers.first() else { return Err("an MLP needs at least one layer".into()) };
    let (u_dim, out) = (c.len(), bias.len());
    if weight.len() != u_dim * out || a.len() != u_dim * x_dim {
        return Err(format!(
            "the first layer has {} weights for {out} outputs; A has {} entries and c {u_dim} for {x_dim} inputs",
            weight.len(),
            a.len()
        ));
    }
    let mut new_weight = vec![0.0f64; x_dim * out];
    let mut new_bias: Vec<f64> = bias.iter().map(|&b| f64::from(b)).collect();
    for u in 0..u_dim {
        let row = &weight[u * out..(u + 1) * out];
        for (nb, &w) in new_bias.iter_mut().zip(row) {
            *nb += c[u] * f64::from(w);
        }
        for x in 0..x_dim {
            let coef = a[u * x_dim + x];
            if coef != 0.0 {
                for (nw, &w) in new_weight[x * out..(x + 1) * out].iter_mut().zip(row) {
                    *nw += coef * f64::from(w);
                }
            }
        }
    }
    let mut composed =
        vec![(new_weight.into_iter().map(|v| v as f32).collect(), new_bias.into_iter().map(|v| v as f32).collect())];
    composed.extend_from_slice(&layers[1..]);
    Ok(composed)
}
