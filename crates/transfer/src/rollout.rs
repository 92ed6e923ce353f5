//! Running a decoder as a controller in plain Rust: the same z for every step, s' = s + dt * a.

use tsl_models::DenseMlp;

/// Rolls `starts` (row-major `[batch, dof]`) forward `steps` times under `decoder` with the codes
/// `codes` (`[batch, latent]`, held for the whole rollout). Returns every state, step 0 first:
/// `steps + 1` row-major `[batch, dof]` blocks.
pub fn decode_rollout(
    decoder: &DenseMlp,
    starts: &[f64],
    codes: &[f32],
    dof: usize,
    steps: usize,
    dt: f64,
) -> Vec<Vec<f64>> {
    let batch = starts.len() / dof;
    let latent = decoder.input_dim() - dof;
    assert_eq!(codes.len(), batch * latent, "one code per start");
    let mut states = vec![starts.to_vec()];
    let mut input = vec![0.0f32; batch * (latent + dof)];
    for _ in 0..steps {
        let current = states.last().expect("starts are there");
        for b in 0..batch {
            let row = &mut input[b * (latent + dof)..(b + 1) * (latent + dof)];
            row[..latent].copy_from_slice(&codes[b * latent..(b + 1) * latent]);
            for (x, q) in row[latent..].iter_mut().zip(&current[b * dof..(b + 1) * dof]) {
                *x = *q as f32;
            }
        }
        let actions = decoder.forward(&input);
        let next = current.iter().zip(&actions).map(|(q, a)| q + dt * f64::from(*a)).collect();
        states.push(next);
    }
    states
}
