//! Helpers for the tests of every task's transfer (hidden from the docs).

use tsl_models::OptimConfig;

use crate::{GradientKind, TransferConfig};

/// Burn's device seed is one per process and the tests run in parallel: every test of a crate
/// that seeds the device and draws weights (a decoder made, or `train_student`) holds this lock
/// meanwhile, so that another test cannot draw from the stream in between.
pub fn device_rng() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A quick TSL run for the tests of every task: 150 steps of 256, horizon 2.
pub fn small_transfer() -> TransferConfig {
    TransferConfig {
        steps: 150,
        batch: 256,
        horizon: 2,
        alpha_task: 10.0,
        hidden: vec![32, 32],
        optim: OptimConfig { lr: 5e-3, weight_decay: 0.0, lr_final_ratio: 0.1, grad_clip_norm: None, threads: 1 },
        gradient: GradientKind::Autodiff,
    }
}
