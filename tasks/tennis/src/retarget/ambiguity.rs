//! Whether the retargeter's labels are a function of what the decoder sees (issue 40, the
//! diagnosis of the distilled 3R): a decoder can only fit the mean of the labels given its inputs,
//! so labels that differ at one input (two placement families for one state, a strike the inputs
//! cannot foresee) leave an error no width or round removes.
//!
//! The measure is a nearest-neighbour one. For each query row, the nearest row of *another* game
//! in standardised input space; then half the squared distance of their labels, summed over the
//! joints. For noise-free labels of a smooth function this falls with the rows' density, as the
//! same gap of any smooth function's outputs does (the `function` gap, given the fitted decoder);
//! for labels with a spread σ² at each input it stays near σ² a joint.

use super::distill::InputScale;

/// One game's rows: its decoder inputs and its labels, row-major.
#[derive(Debug, Clone, Copy)]
pub struct GameRows<'a> {
    pub inputs: &'a [f32],
    pub labels: &'a [f32],
}

/// The gaps over the query rows, each summed over the joints and halved.
#[derive(Debug, Clone, PartialEq)]
pub struct NeighbourGap {
    /// Of the labels of a row and of its nearest neighbour.
    pub labels: f64,
    /// Of `function`'s outputs on the same two rows: what nearness alone leaves.
    pub function: f64,
    /// The mean standardised distance to the neighbour.
    pub distance: f64,
    pub queries: usize,
}

/// The gaps of the query rows: every `stride`-th row of each game whose index in its game
/// `select` accepts, against every row of the other games. `output` labels a row.
pub fn neighbour_gap(
    games: &[GameRows],
    scale: &InputScale,
    output: usize,
    function: &dyn Fn(&[f32]) -> Vec<f32>,
    stride: usize,
    select: &dyn Fn(usize) -> bool,
) -> NeighbourGap {
    let width = scale.mean.len();
    let standard: Vec<Vec<f32>> = games
        .iter()
        .map(|g| {
            let mut x = g.inputs.to_vec();
            x.chunks_exact_mut(width).for_each(|row| scale.apply(row));
            x
        })
        .collect();
    let (mut labels, mut outputs, mut distance, mut queries) = (0.0, 0.0, 0.0, 0usize);
    for (g, game) in games.iter().enumerate() {
        let rows = game.inputs.len() / width;
        for r in (0..rows).step_by(stride.max(1)).filter(|&r| select(r)) {
            let query = row(&standard[g], r, width);
            let Some((h, s, d2)) = nearest_elsewhere(&standard, g, query) else { continue };
            labels += half_squared(row(game.labels, r, output), row(games[h].labels, s, output));
            outputs += half_squared(&function(row(game.inputs, r, width)), &function(row(games[h].inputs, s, width)));
            distance += d2.sqrt();
            queries += 1;
        }
    }
    let n = queries.max(1) as f64;
    NeighbourGap { labels: labels / n, function: outputs / n, distance: distance / n, queries }
}

/// The nearest row to `query` outside game `own`: its game, its row and the squared distance.
fn nearest_elsewhere(standard: &[Vec<f32>], own: usize, query: &[f32]) -> Option<(usize, usize, f64)> {
    let width = query.len();
    let mut best: Option<(usize, usize, f64)> = None;
    for (h, x) in standard.iter().enumerate().filter(|(h, _)| *h != own) {
        for (s, row) in x.chunks_exact(width).enumerate() {
            let d2: f64 = row.iter().zip(query).map(|(a, b)| f64::from(a - b).powi(2)).sum();
            if best.is_none_or(|(_, _, b)| d2 < b) {
                best = Some((h, s, d2));
            }
        }
    }
    best
}

/// Row `k` of the row-major `x`, `width` wide.
fn row(x: &[f32], k: usize, width: usize) -> &[f32] {
    &x[k * width..(k + 1) * width]
}

fn half_squared(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| f64::from(x - y).powi(2)).sum::<f64>() / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::distill::LabelledRows;
    use tsl_rng::Rng;

    /// Games of 1-D inputs on one interval, each its own jitter of the same grid.
    fn games(label: impl Fn(f32, &mut Rng) -> f32) -> Vec<(Vec<f32>, Vec<f32>)> {
        let (mut rng, mut labels_rng) = (Rng::seed_from(3), Rng::seed_from(4));
        (0..8)
            .map(|_| {
                let x: Vec<f32> = (0..200).map(|i| i as f32 / 200.0 + 0.001 * rng.normal() as f32).collect();
                let y = x.iter().map(|&x| label(x, &mut labels_rng)).collect();
                (x, y)
            })
            .collect()
    }

    fn gap(games: &[(Vec<f32>, Vec<f32>)]) -> NeighbourGap {
        let mut rows = LabelledRows { input: 1, output: 1, ..Default::default() };
        games.iter().for_each(|(x, y)| rows.push_round(x, y));
        let scale = InputScale::of(&rows);
        let views: Vec<GameRows> = games.iter().map(|(x, y)| GameRows { inputs: x, labels: y }).collect();
        neighbour_gap(&views, &scale, 1, &|x| vec![x[0].sin()], 5, &|_| true)
    }

    /// Labels that are a function of the inputs leave a gap as small as the function's own;
    /// labels from two modes at random (+-1) leave one near their spread, 1 a joint, though the
    /// nearest rows are as near.
    #[test]
    fn two_modes_at_one_input_leave_their_spread_and_a_function_leaves_nothing() {
        let function = gap(&games(|x, _| x.sin()));
        assert!(function.queries == 8 * 40, "{function:?}");
        assert!(function.labels < 1e-5 && (function.labels - function.function).abs() < 1e-6, "{function:?}");
        let modes = gap(&games(|_, rng| if rng.uniform(0.0, 1.0) < 0.5 { 1.0 } else { -1.0 }));
        assert!((modes.labels - 1.0).abs() < 0.25, "{modes:?}");
        assert!(modes.function < 1e-5 && (modes.distance - function.distance).abs() < 1e-6, "{modes:?}");
    }
}
