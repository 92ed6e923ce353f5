//! One training step over parts of its batch or of its loss, each on its own thread and
//! autodiff graph.
//!
//! Burn 0.22's CPU backends run every elementwise operation of a 4096-row batch on one core (only
//! the matrix products use both), so a step leaves the second core mostly idle. Here each part is
//! lost and back-propagated on a fork of the model (`Module::fork`: a copy with the same
//! parameter ids and a fresh graph) on its own thread, and the gradients are summed before one
//! optimiser step. Two ways to part a step:
//! - [`batch_gradients`]: parts of the batch. Each part's loss is divided by the number of parts,
//!   so for equal parts of a mean loss the summed gradient is the whole batch's. The sums run in
//!   another order than one whole-batch pass, so the numbers differ from one part in the last
//!   bits; the same count gives the same numbers run after run.
//! - [`term_gradients`]: terms of the loss (PPO's actor and critic terms). Where no parameter is
//!   in two terms, the gradients are one graph's bit for bit.
//!
//! The parts run on rayon's pool, whose threads outlive a step: with a new thread per part and
//! step, each thread's allocator heap started empty and faulted fresh zeroed pages in, which cost
//! a PPO run a tenth of its time (docs/method.md, "Threads that outlive a step").

use std::ops::Range;

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;
use rayon::prelude::*;

use crate::ModelError;
use crate::step_loss::{StepLoss, StepValues};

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
    let share = 1.0 / count as f64;
    let results = on_forks(model, count, Some(count as f64), &|forked: &M, index| {
        loss(forked, batch, BatchPart { index, count })
    });
    merge(model, results, |sum, values| sum.plus(&values.scaled(share)), |first| first.scaled(share))
}

/// The loss values and gradients of one step whose loss is the sum of `terms`, each lost and
/// back-propagated on its own thread and fork of `model`: the totals and gradients are summed,
/// the parts listed in the terms' order.
///
/// When no parameter takes gradient from two terms (PPO's actor and critic terms), each
/// parameter's gradient is made by one thread's backward with the operations of one graph of the
/// summed loss, so it is that graph's gradient bit for bit (tested in `tsl-ppo`); only the
/// reported total is summed in another order.
pub fn term_gradients<M>(
    model: &M,
    terms: &[&(dyn Fn(&M) -> StepLoss + Sync)],
) -> Result<(StepValues, GradientsParams), ModelError>
where
    M: Module + Sync,
{
    let results = on_forks(model, terms.len(), None, &|forked: &M, index| terms[index](forked));
    merge(
        model,
        results,
        |sum, values| StepValues {
            total: sum.total + values.total,
            parts: sum.parts.iter().chain(&values.parts).cloned().collect(),
        },
        StepValues::clone,
    )
}

/// Runs `job(fork, index)` for `index` in `0..count`, each on its own thread and fork of `model`,
/// and back-propagates each job's total (divided by `divisor`, if any) on its fork.
fn on_forks<M, J>(
    model: &M,
    count: usize,
    divisor: Option<f64>,
    job: &J,
) -> Vec<Result<(StepValues, GradientsParams), ModelError>>
where
    M: Module + Sync,
    J: Fn(&M, usize) -> StepLoss + Sync,
{
    let device = model.devices().into_iter().next().expect("a model with parameters has a device");
    (0..count)
        .into_par_iter()
        .map(|index| {
            let forked = model.clone().fork(&device);
            let part = job(&forked, index);
            let values = StepValues::read(&part)?;
            let total = match divisor {
                Some(d) => part.total.div_scalar(d),
                None => part.total,
            };
            Ok((values, GradientsParams::from_grads(total.backward(), &forked)))
        })
        .collect()
}

/// Sums the gradients of `results` in order, and folds their values: `first` maps the first
/// one's, `add` each later one's into the running value.
fn merge<M: Module>(
    model: &M,
    results: Vec<Result<(StepValues, GradientsParams), ModelError>>,
    add: impl Fn(&StepValues, &StepValues) -> StepValues,
    first: impl Fn(&StepValues) -> StepValues,
) -> Result<(StepValues, GradientsParams), ModelError> {
    let mut merged: Option<(StepValues, GradientsParams)> = None;
    for result in results {
        let (values, mut grads) = result?;
        merged = Some(match merged {
            None => (first(&values), grads),
            Some((sum, mut into)) => {
                model.visit(&mut AddGradients { into: &mut into, from: &mut grads });
                (add(&sum, &values), into)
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
