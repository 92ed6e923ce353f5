//! The one feed-forward network every model here is built from: Linear layers with tanh between
//! them and a linear output, Xavier-initialised (Sect. 5.2 of the paper).

use burn::module::Module;
use burn::nn::{Initializer, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::activation::tanh;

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

    pub fn shape(&self) -> MlpShape {
        let mut widths = vec![self.layers[0].weight.dims()[0]];
        widths.extend(self.layers.iter().map(|l| l.weight.dims()[1]));
        MlpShape(widths)
    }

    /// Weights and biases of every layer as plain row-major f32 (`[in, out]`), for the
    /// plain-Rust forward in [`crate::DenseMlp`] and for checkpoints.
    pub fn export(&self) -> Vec<(Vec<f32>, Vec<f32>)> {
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
}
