//! The loss of one training step, on the device ([`StepLoss`]) and read back ([`StepValues`]):
//! what a caller's loss gives the training loop and what the loop records.

use burn::tensor::Tensor;

use crate::ModelError;

/// The loss of one step: the total to minimise and named parts to record (all scalars, `[1]`).
pub struct StepLoss {
    pub total: Tensor<1>,
    pub parts: Vec<(&'static str, Tensor<1>)>,
}

/// The values of one step's loss, read back from the device in one transfer.
#[derive(Debug, Clone, PartialEq)]
pub struct StepValues {
    pub total: f64,
    pub parts: Vec<(&'static str, f64)>,
}

impl StepValues {
    pub(crate) fn read(loss: &StepLoss) -> Result<Self, ModelError> {
        let mut scalars = vec![loss.total.clone().detach()];
        scalars.extend(loss.parts.iter().map(|(_, p)| p.clone().detach()));
        let values: Vec<f64> = Tensor::cat(scalars, 0)
            .into_data()
            .try_into_vec::<f32>()
            .map_err(|e| ModelError::Tensor(format!("{e:?}")))?
            .into_iter()
            .map(f64::from)
            .collect();
        let (total, parts) = values.split_first().expect("the total is read back");
        Ok(Self { total: *total, parts: loss.parts.iter().map(|(name, _)| *name).zip(parts.iter().copied()).collect() })
    }

    pub(crate) fn scaled(&self, factor: f64) -> Self {
        Self { total: self.total * factor, parts: self.parts.iter().map(|(n, v)| (*n, v * factor)).collect() }
    }

    pub(crate) fn plus(&self, other: &Self) -> Self {
        let parts = self.parts.iter().zip(&other.parts).map(|((n, a), (_, b))| (*n, a + b)).collect();
        Self { total: self.total + other.total, parts }
    }
}
