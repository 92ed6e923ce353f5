//! (e) The batched differentiable spatial FK of the Panda (`robots/panda.urdf`, `panda_link0` to
//! `panda_hand_tcp`, 7 dof) forward and backward at batch 4096: `TensorSpatialChain::pose_rows`
//! of random joint values within the limits, the loss `sum(p) + sum(R)`, its gradient in `q`
//! read back to the host. `scripts/bench_torch.py` does the same with `pytorch-kinematics`.
//!
//! With `threads > 1` the batch is cut into that many equal parts, each lost and
//! back-propagated on its own thread and autodiff graph (as the training steps do, see
//! `tsl_models::batch_gradients`): Burn's CPU backends run an elementwise operation on one core.
//!
//! [`check`] gives the pose and gradient of a few fixed configurations, which the PyTorch side
//! computes too, so `scripts/bench.sh` can show that both do the same work.

use std::time::Instant;

use anyhow::Result;
use burn::tensor::{Device, Tensor, TensorData};
use serde::Serialize;
use tsl_kinematics::{SpatialChain, TensorSpatialChain};

use super::WARMUP;

/// The Panda's URDF, built into the binary so `tsl bench` runs from any folder.
const PANDA_URDF: &str = include_str!("../../../robots/panda.urdf");
/// The batch of the FK timing.
const FK_BATCH: usize = 4096;
/// Rows of the agreement check.
const CHECK_ROWS: usize = 4;

/// The pose rows (position then row-major rotation) and the gradient of `sum(p) + sum(R)` in
/// `q` for the check configurations: joint `j` of row `k` at fraction
/// `(0.13 + 0.37 k + 0.61 j) mod 1` of its limits' span.
#[derive(Debug, Clone, Serialize)]
pub struct FkCheck {
    pub q: Vec<Vec<f64>>,
    pub pose: Vec<Vec<f64>>,
    pub grad: Vec<Vec<f64>>,
}

fn panda() -> Result<SpatialChain> {
    Ok(SpatialChain::from_urdf_str(PANDA_URDF, "panda.urdf", "panda_link0", "panda_hand_tcp")?)
}

/// The values `[p | R]` `[rows, 12]` and the gradient of `sum(p) + sum(R)` in `q` (`[rows, dof]`,
/// row-major) for the rows of `q` on the autodiff device `ad`.
fn forward_backward(chain: &TensorSpatialChain, q: Vec<f32>, rows: usize, ad: &Device) -> (Tensor<2>, Vec<f32>) {
    let q = Tensor::<2>::from_data(TensorData::new(q, [rows, chain.dof()]), ad).require_grad();
    let (p, r) = chain.pose_rows(q.clone());
    let pose = Tensor::cat(vec![p.clone(), r.clone()], 1).detach();
    let grads = (p.sum() + r.sum()).backward();
    let grad = q.grad(&grads).expect("q takes part in the loss");
    (pose, grad.into_data().try_into_vec::<f32>().expect("an f32 gradient"))
}

/// The median time (ms) of one forward and backward of the Panda FK at batch 4096 over
/// `steps` repetitions after the warm-up, on `threads` parts of the batch.
pub fn fk_step(ad: &Device, steps: usize, threads: usize) -> Result<f64> {
    let spatial = panda()?;
    let chain = TensorSpatialChain::new(&spatial, ad);
    let mut rng = tsl_rng::Rng::seed_from(11);
    let limits = spatial.position_limits();
    let q: Vec<f32> = (0..FK_BATCH)
        .flat_map(|_| limits.iter().map(|&(lo, hi)| rng.uniform(lo, hi) as f32).collect::<Vec<_>>())
        .collect();
    let parts = threads.clamp(1, FK_BATCH);
    let n = chain.dof();
    let bounds: Vec<(usize, usize)> = (0..parts).map(|i| (i * FK_BATCH / parts, (i + 1) * FK_BATCH / parts)).collect();
    let mut ms = Vec::new();
    for i in 0..(WARMUP + steps) {
        let start = Instant::now();
        let grad: Vec<f32> = if parts == 1 {
            forward_backward(&chain, q.clone(), FK_BATCH, ad).1
        } else {
            std::thread::scope(|scope| {
                let jobs: Vec<_> = bounds
                    .iter()
                    .map(|&(a, b)| {
                        let (chain, rows) = (&chain, q[a * n..b * n].to_vec());
                        scope.spawn(move || forward_backward(chain, rows, b - a, ad).1)
                    })
                    .collect();
                jobs.into_iter().flat_map(|job| job.join().expect("an FK part")).collect()
            })
        };
        std::hint::black_box(&grad);
        if i >= WARMUP {
            ms.push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(tsl_report::median(&ms))
}

/// The pose and gradient of the [`FkCheck`] configurations on `ad`.
pub fn check(ad: &Device) -> Result<FkCheck> {
    let spatial = panda()?;
    let chain = TensorSpatialChain::new(&spatial, ad);
    let limits = spatial.position_limits();
    let q: Vec<Vec<f64>> = (0..CHECK_ROWS)
        .map(|k| {
            let at = |j: usize| (0.13 + 0.37 * k as f64 + 0.61 * j as f64).fract();
            limits.iter().enumerate().map(|(j, &(lo, hi))| f64::from((lo + (hi - lo) * at(j)) as f32)).collect()
        })
        .collect();
    let flat: Vec<f32> = q.iter().flatten().map(|&v| v as f32).collect();
    let (pose, grad) = forward_backward(&chain, flat, CHECK_ROWS, ad);
    let pose = pose.into_data().try_into_vec::<f32>().expect("an f32 pose");
    let rows = |values: &[f32], width: usize| -> Vec<Vec<f64>> {
        values.chunks(width).map(|row| row.iter().map(|&v| f64::from(v)).collect()).collect()
    };
    Ok(FkCheck { pose: rows(&pose, 12), grad: rows(&grad, chain.dof()), q })
}
