//! A student decoder D(z, joints, ball) fitted to the retargeter's labels (issue 40, step 3):
//! the mean squared gap between its action and the label, in the project's one training loop.

use burn::tensor::Device;
use tsl_models::{
    BatchPart, DenseMlp, Mlp, MlpShape, ModelError, OptimConfig, Progress, StepLoss, fit, gather_rows, matrix,
};
use tsl_rng::Rng;

/// The labelled rows: decoder inputs (`input` wide) and actions (`output` wide), row-major, in
/// rounds (`rounds[r]`: the first row of round r); a batch draws as many rows from each round.
#[derive(Debug, Default, Clone)]
pub struct LabelledRows {
    pub inputs: Vec<f32>,
    pub actions: Vec<f32>,
    pub input: usize,
    pub output: usize,
    pub rounds: Vec<usize>,
}

impl LabelledRows {
    /// Adds a round's rows.
    pub fn push_round(&mut self, inputs: &[f32], actions: &[f32]) {
        self.rounds.push(self.len());
        self.inputs.extend_from_slice(inputs);
        self.actions.extend_from_slice(actions);
    }

    /// Row `k` of a batch: from round `k mod rounds`, uniformly within it (rounds without rows
    /// give their draw to the whole).
    fn draw(&self, k: usize, rng: &mut Rng) -> usize {
        let r = k % self.rounds.len().max(1);
        let from = self.rounds.get(r).copied().unwrap_or(0);
        let to = self.rounds.get(r + 1).copied().unwrap_or(self.len());
        if to > from { from + rng.below(to - from) } else { rng.below(self.len()) }
    }

    pub fn len(&self) -> usize {
        self.actions.len() / self.output.max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Each input's mean and standard deviation over the rows: the fit sees standardised inputs, and
/// the decoder it gives takes raw ones (the standardisation folded into its first layer).
#[derive(Debug, Clone, PartialEq)]
pub struct InputScale {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
}

impl InputScale {
    pub fn of(rows: &LabelledRows) -> Self {
        let (w, n) = (rows.input, rows.len().max(1) as f64);
        let mut mean = vec![0.0; w];
        rows.inputs.chunks_exact(w).for_each(|r| r.iter().zip(&mut mean).for_each(|(x, m)| *m += f64::from(*x) / n));
        let mut var = vec![0.0; w];
        rows.inputs.chunks_exact(w).for_each(|r| {
            r.iter().zip(&mean).zip(&mut var).for_each(|((x, m), v)| *v += (f64::from(*x) - m).powi(2) / n)
        });
        Self { mean, std: var.iter().map(|v| v.sqrt().max(1e-6)).collect() }
    }

    pub(crate) fn apply(&self, row: &mut [f32]) {
        row.iter_mut()
            .zip(self.mean.iter().zip(&self.std))
            .for_each(|(x, (m, s))| *x = ((f64::from(*x) - m) / s) as f32);
    }

    /// The decoder on raw inputs of the network `mlp` on standardised ones.
    fn fold(&self, mlp: &Mlp) -> Result<DenseMlp, ModelError> {
        let w = self.mean.len();
        let mut a = vec![0.0; w * w];
        (0..w).for_each(|i| a[i * w + i] = 1.0 / self.std[i]);
        let c: Vec<f64> = self.mean.iter().zip(&self.std).map(|(m, s)| -m / s).collect();
        let layers = tsl_models::compose_affine_input(&mlp.export(), &a, &c, w).map_err(ModelError::Tensor)?;
        let host = Mlp::from_layers(&layers, &Device::flex()).map_err(ModelError::Tensor)?;
        Ok(DenseMlp::from_mlp(&host))
    }
}

/// Fits a decoder of `hidden` widths (from `seed`, or on from `start`) to `rows` for `steps`
/// batches of `batch` rows drawn with replacement; also gives the mean loss of the last 100 steps.
#[allow(clippy::too_many_arguments)]
pub fn fit_labels(
    rows: &LabelledRows,
    hidden: &[usize],
    start: Option<&Mlp>,
    scale: &InputScale,
    steps: usize,
    batch: usize,
    optim: &OptimConfig,
    device: &Device,
    seed: u64,
    progress: &mut dyn Progress,
) -> Result<(Mlp, DenseMlp, f64), ModelError> {
    if rows.is_empty() {
        return Err(ModelError::Tensor("the retargeter labelled no rows".into()));
    }
    let shape = MlpShape::new(rows.input, hidden, rows.output);
    let model = match start {
        Some(mlp) => mlp.clone(),
        None => tsl_models::seeded(device, seed, |device| Mlp::new(&shape, device)),
    };
    let mut rng = Rng::seed_from(seed ^ 0x4449_5354);
    let prepare = |_: usize| (0..batch).map(|k| rows.draw(k, &mut rng)).collect::<Vec<usize>>();
    let loss = |model: &Mlp, picked: &Vec<usize>, part: BatchPart| {
        let picked = &picked[part.rows(picked.len())];
        let mut x = gather_rows(&rows.inputs, rows.input, picked);
        x.chunks_exact_mut(rows.input).for_each(|row| scale.apply(row));
        let x = matrix(x, picked.len(), rows.input, device);
        let y = matrix(gather_rows(&rows.actions, rows.output, picked), picked.len(), rows.output, device);
        let gap = model.forward(x) - y;
        let total = (gap.clone() * gap).sum_dim(1).mean();
        StepLoss { total: total.clone(), parts: vec![("action", total)] }
    };
    let (model, history) = fit(model, steps, optim, "distil the retargeter", prepare, loss, progress)?;
    let tail = &history[history.len().saturating_sub(100)..];
    let final_loss = tail.iter().map(|r| r.loss).sum::<f64>() / tail.len().max(1) as f64;
    let dense = scale.fold(&model)?;
    Ok((model, dense, final_loss))
}

#[cfg(test)]
mod tests {
    use super::*;
    use tsl_models::DeviceKind;

    fn rows(rounds: &[usize]) -> LabelledRows {
        let mut rows = LabelledRows { input: 3, output: 1, ..Default::default() };
        let mut rng = Rng::seed_from(7);
        for (r, &n) in rounds.iter().enumerate() {
            let inputs: Vec<f32> =
                (0..n * 3).map(|i| (rng.normal() * (1.0 + i as f64 % 3.0) + r as f64) as f32).collect();
            rows.push_round(&inputs, &vec![r as f32; n]);
        }
        rows
    }

    /// A batch takes as many rows from a small round as from a large one, each from its own round.
    #[test]
    fn a_batch_draws_alike_from_every_round() {
        let rows = rows(&[1000, 10, 100]);
        let mut rng = Rng::seed_from(1);
        let mut per_round = [0usize; 3];
        for k in 0..3000 {
            let row = rows.draw(k, &mut rng);
            let round = rows.actions[row] as usize;
            assert_eq!(round, k % 3, "draw {k} took row {row}");
            per_round[round] += 1;
        }
        assert_eq!(per_round, [1000; 3]);
    }

    /// The decoder `fold` gives, on raw inputs, is the network on standardised inputs, exactly
    /// up to rounding; and the standardised inputs have mean 0 and deviation 1.
    #[test]
    fn the_folded_decoder_on_raw_inputs_is_the_network_on_standardised_ones() {
        let rows = rows(&[200]);
        let scale = InputScale::of(&rows);
        let mut standard = rows.inputs.clone();
        standard.chunks_exact_mut(3).for_each(|row| scale.apply(row));
        for col in 0..3 {
            let values: Vec<f64> = standard.iter().skip(col).step_by(3).map(|v| f64::from(*v)).collect();
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64;
            assert!(mean.abs() < 1e-5 && (var - 1.0).abs() < 1e-4, "column {col}: {mean} {var}");
        }
        let device = DeviceKind::Ndarray.device().unwrap();
        let mlp = tsl_models::seeded(&device, 3, |d| Mlp::new(&MlpShape::new(3, &[8], 2), d));
        let (folded, plain) = (scale.fold(&mlp).unwrap(), DenseMlp::from_mlp(&mlp));
        for r in 0..20 {
            let (raw, std) = (&rows.inputs[r * 3..r * 3 + 3], &standard[r * 3..r * 3 + 3]);
            let (a, b) = (folded.forward(raw), plain.forward(std));
            assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-4), "{a:?} against {b:?}");
        }
    }
}
