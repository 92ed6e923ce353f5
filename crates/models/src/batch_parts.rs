//! One training step over the parts of its batch, each on its own thread and autodiff graph.
//!
//! Burn 0.22's CPU backends run every elementwise operation of a 4096-row batch on one core (only
//! the matrix products use both), so a step leaves the second core mostly idle. Here each part of
//! the batch is lost and back-propagated on a fork of the model (`Module::fork`: a copy with the
//! same parameter ids and a fresh graph) in its own thread, and the gradients are summed before
//! one optimiser step. Each part's loss is divided by the number of parts, so for equal parts of
//! a mean loss the summed gradient is the whole batch's. The sums run in another order than one
//! whole-batch pass, so the numbers differ from `threads = 1` in the last bits; the same
//! `threads` gives the same numbers run after run.

use std::ops::Range;

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

use crate::ModelError;
use crate::train::{StepLoss, StepValues};

/// The rows of a step's batch that one loss call covers: part `index` of `count` equal parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BatchPart {
    pub index: usize,
    pub count: usize,
}

impl BatchPart {
    /// The whole batch.
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// This part's rows of a batch of `rows` (the first parts take one more when it does not
    /// split evenly).
    pub fn rows(&self, rows: usize) -> Range<usize> {
        let (base, extra) = (rows / self.count, rows % self.count);
        let start = self.index * base + self.index.min(extra);
        start..start + base + usize::from(self.index < extra)
    }
}

/// The loss values and gradients of one step on `batch`: one pass over the whole batch for
/// `count <= 1`, else the parts' means and summed gradients of `count` parts, each on its own
/// thread and fork of `model`.
pub fn batch_gradients<M, B, L>(
    model: &M,
    batch: &B,
    loss: &L,
    count: usize,
) -> Result<(StepValues, GradientsParams), ModelError>
where
    M: Module + Sync,
    B: Sync,
    L: Fn(&M, &B, BatchPart) -> StepLoss + Sync,
{
    if count <= 1 {
        let whole = loss(model, batch, BatchPart::WHOLE);
        let values = StepValues::read(&whole)?;
        return Ok((values, GradientsParams::from_grads(whole.total.backward(), model)));
    }
    let device = model.devices().into_iter().next().expect("a model with parameters has a device");
    let results: Vec<Result<(StepValues, GradientsParams), ModelError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..count)
            .map(|index| {
                let device = device.clone();
                scope.spawn(move || {
                    let forked = model.clone().fork(&device);
                    let part = loss(&forked, batch, BatchPart { index, count });
                    let values = StepValues::read(&part)?;
                    let grads = GradientsParams::from_grads(part.total.div_scalar(count as f64).backward(), &forked);
                    Ok((values, grads))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("a training thread panicked")).collect()
    });
    let mut merged: Option<(StepValues, GradientsParams)> = None;
    for result in results {
        let (values, mut grads) = result?;
        merged = Some(match merged {
            None => (values.scaled(1.0 / count as f64), grads),
            Some((sum, mut into)) => {
                model.visit(&mut AddGradients { into: &mut into, from: &mut grads });
                (sum.plus(&values.scaled(1.0 / count as f64)), into)
            }
        });
    }
    Ok(merged.expect("at least one part"))
}

/// Adds every gradient of `from` into `into`.
struct AddGradients<'a> {
    into: &'a mut GradientsParams,
    from: &'a mut GradientsParams,
}

impl ModuleVisitor for AddGradients<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(grad) = self.from.remove::<D>(param.id) {
            let sum = match self.into.remove::<D>(param.id) {
                Some(existing) => existing + grad,
                None => grad,
            };
            self.into.register(param.id, sum);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_cover_the_rows_once_in_order() {
        for (rows, count) in [(4096, 2), (7, 2), (10, 3), (3, 1)] {
            let ranges: Vec<Range<usize>> = (0..count).map(|index| BatchPart { index, count }.rows(rows)).collect();
            assert_eq!(ranges[0].start, 0);
            assert_eq!(ranges.last().unwrap().end, rows);
            assert!(ranges.windows(2).all(|w| w[0].end == w[1].start), "{ranges:?}");
            let sizes: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{sizes:?}");
        }
        assert_eq!(BatchPart::WHOLE.rows(5), 0..5);
    }
}
