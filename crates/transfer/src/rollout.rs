//! Running a decoder as a controller in plain Rust (the same z for every step, or a z per step
//! as a hand on a stick gives it), and spreading the work of building start pairs over the cores.

use tsl_models::DenseMlp;

use crate::motion::JointStep;

/// Rolls `starts` (row-major `[batch, dof]` joint angles, the decoder's whole state) forward
/// `steps` times under `decoder` with the codes `codes` (`[batch, latent]`, held for the whole
/// rollout), each step by `motion` (a [`JointMotion`](crate::JointMotion), or a reference to a
/// task's own [`JointStep`]). Returns every state, step 0 first: `steps + 1` row-major
/// `[batch, dof]` blocks.
pub fn decode_rollout(
    decoder: &DenseMlp,
    starts: &[f64],
    codes: &[f32],
    dof: usize,
    steps: usize,
    motion: impl JointStep + Copy,
) -> Vec<Vec<f64>> {
    decode_with(decoder, starts, dof, steps, motion, |_| codes)
}

/// [`decode_rollout`] with a code per step: `codes[t]` (`[batch, latent]`) drives step t, so
/// `codes.len()` steps are taken.
pub fn decode_steered(
    decoder: &DenseMlp,
    starts: &[f64],
    codes: &[Vec<f32>],
    dof: usize,
    motion: impl JointStep + Copy,
) -> Vec<Vec<f64>> {
    decode_with(decoder, starts, dof, codes.len(), motion, |t| &codes[t])
}

fn decode_with<'a>(
    decoder: &DenseMlp,
    starts: &[f64],
    dof: usize,
    steps: usize,
    motion: impl JointStep + Copy,
    code_at: impl Fn(usize) -> &'a [f32],
) -> Vec<Vec<f64>> {
    let batch = starts.len() / dof;
    let latent = decoder.input_dim() - dof;
    let mut states = vec![starts.to_vec()];
    let mut input = vec![0.0f32; batch * (latent + dof)];
    for t in 0..steps {
        let codes = code_at(t);
        assert_eq!(codes.len(), batch * latent, "one code per start");
        let current = states.last().expect("starts are there");
        for b in 0..batch {
            let row = &mut input[b * (latent + dof)..(b + 1) * (latent + dof)];
            row[..latent].copy_from_slice(&codes[b * latent..(b + 1) * latent]);
            for (x, q) in row[latent..].iter_mut().zip(&current[b * dof..(b + 1) * dof]) {
                *x = *q as f32;
            }
        }
        let actions = decoder.forward(&input);
        let mut next = current.clone();
        for (q, a) in next.chunks_exact_mut(dof).zip(actions.chunks_exact(dof)) {
            motion.step(q, a);
        }
        states.push(next);
    }
    states
}

/// [`decode_rollout`] split over the cores by rows.
pub fn parallel_rollout(
    decoder: &DenseMlp,
    starts: &[f64],
    codes: &[f32],
    dof: usize,
    latent: usize,
    steps: usize,
    motion: impl JointStep + Copy,
) -> Vec<Vec<f64>> {
    parallel_rows(starts, dof, steps, |a, b| {
        decode_rollout(decoder, &starts[a * dof..b * dof], &codes[a * latent..b * latent], dof, steps, motion)
    })
}

/// [`decode_steered`] split over the cores by rows.
pub fn parallel_steered(
    decoder: &DenseMlp,
    starts: &[f64],
    codes: &[Vec<f32>],
    dof: usize,
    latent: usize,
    motion: impl JointStep + Copy,
) -> Vec<Vec<f64>> {
    parallel_rows(starts, dof, codes.len(), |a, b| {
        let part: Vec<Vec<f32>> = codes.iter().map(|c| c[a * latent..b * latent].to_vec()).collect();
        decode_steered(decoder, &starts[a * dof..b * dof], &part, dof, motion)
    })
}

/// Runs `rollout(first_row, end_row)` on every core over consecutive rows of `starts` and joins
/// the `steps + 1` state blocks back in row order.
fn parallel_rows(
    starts: &[f64],
    dof: usize,
    steps: usize,
    rollout: impl Fn(usize, usize) -> Vec<Vec<f64>> + Sync,
) -> Vec<Vec<f64>> {
    let rows: Vec<usize> = (0..starts.len() / dof).collect();
    let workers = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).max(1);
    let chunk = rows.len().div_ceil(workers).max(1);
    let parts: Vec<&[usize]> = rows.chunks(chunk).collect();
    let pieces = parallel_map(&parts, |_, part| -> Result<Vec<Vec<f64>>, std::convert::Infallible> {
        Ok(rollout(part[0], part[part.len() - 1] + 1))
    })
    .unwrap_or_else(|never| match never {});
    (0..=steps).map(|t| pieces.iter().flat_map(|p| p[t].iter().copied()).collect()).collect()
}

/// Maps `f` over `items` on every core, keeping order; the first error wins.
pub fn parallel_map<T: Sync, R: Send, E: Send>(
    items: &[T],
    f: impl Fn(usize, &T) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E> {
    let workers = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).max(1);
    let chunk = items.len().div_ceil(workers).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .enumerate()
            .map(|(c, part)| {
                let f = &f;
                scope.spawn(move || {
                    part.iter().enumerate().map(|(i, t)| f(c * chunk + i, t)).collect::<Result<Vec<R>, E>>()
                })
            })
            .collect();
        let mut out = Vec::with_capacity(items.len());
        for h in handles {
            out.extend(h.join().expect("a pool worker panicked")?);
        }
        Ok(out)
    })
}
