//! Tests of the batched tensor FK: `f64` values against the `k` crate on the robot files and the
//! test arm (to 1e-9), and autodiff gradients against central differences of the `f64` chain.

use std::path::Path;

use burn::tensor::{DType, Device, Tensor, TensorData};
use tsl_rng::Rng;

use super::tensor::pose_row;
use super::tests::{ARM, k_tip_in_base, random_q};
use super::{SpatialChain, TensorSpatialChain};

#[allow(deprecated)] // ndarray is the project's default CPU backend for tests
fn device() -> Device {
    Device::ndarray()
}

pub(super) fn rows_f64(chain: &SpatialChain, rng: &mut Rng, batch: usize) -> Vec<f64> {
    (0..batch).flat_map(|_| random_q(chain, rng)).collect()
}

/// The tensor FK in `f64` of `batch` random configurations: `[batch][12]` position and rotation.
pub(super) fn tensor_poses(chain: &SpatialChain, q: &[f64], batch: usize) -> Vec<Vec<f64>> {
    let device = device();
    let tensor = TensorSpatialChain::with_dtype(chain, &device, DType::F64);
    let qt = Tensor::<2>::from_data(TensorData::new(q.to_vec(), [batch, chain.dof()]), (&device, DType::F64));
    let (p, r) = tensor.pose_rows(qt);
    let p = p.into_data().try_to_vec::<f64>().unwrap();
    let r = r.into_data().try_to_vec::<f64>().unwrap();
    (0..batch).map(|b| p[3 * b..3 * b + 3].iter().chain(&r[9 * b..9 * b + 9]).copied().collect()).collect()
}

fn assert_rows_close(ours: &[f64], theirs: &[f64; 12], tol: f64, what: &str) {
    let worst = ours.iter().zip(theirs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < tol, "{what}: {ours:?} vs {theirs:?} (worst {worst:e})");
}

/// The tensor FK agrees with `k` on the same URDF text, and with the `f64` chain when a base
/// pose and a tool offset are set (which `k` has no notion of).
fn check_against_k(text: &str, file: &str, base: &str, tip: &str, seed: u64) {
    let chain = SpatialChain::from_urdf_str(text, file, base, tip).unwrap();
    let kchain = k::Chain::<f64>::from(urdf_rs::read_from_string(text).unwrap());
    let mut rng = Rng::seed_from(seed);
    let batch = 64;
    let q = rows_f64(&chain, &mut rng, batch);
    for (b, row) in tensor_poses(&chain, &q, batch).iter().enumerate() {
        let qb = &q[b * chain.dof()..(b + 1) * chain.dof()];
        let theirs = pose_row(&k_tip_in_base(&kchain, &chain, qb, base, tip));
        assert_rows_close(row, &theirs, 1e-9, &format!("{file} row {b}"));
    }
    let placed = chain.with_base([0.3, -0.1, 0.05], [0.0, 0.0, 0.7]).with_tool([0.0, 0.01, 0.12], [0.1, 0.0, -0.3]);
    for (b, row) in tensor_poses(&placed, &q, batch).iter().enumerate() {
        let plain = pose_row(&placed.fk(&q[b * placed.dof()..(b + 1) * placed.dof()]).unwrap());
        assert_rows_close(row, &plain, 1e-12, &format!("{file} with base and tool, row {b}"));
    }
}

#[test]
fn tensor_fk_matches_k_on_the_robot_files_and_the_test_arm() {
    check_against_k(ARM, "test_arm.urdf", "base", "flange", 21);
    check_against_k(ARM, "test_arm.urdf", "world", "l5", 22);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let cases = [
        ("panda.urdf", "panda_link0", "panda_hand_tcp"),
        ("ur5e.urdf", "base_link", "tool0"),
        ("ur10e.urdf", "base_link", "tool0"),
    ];
    for (seed, (file, base, tip)) in
        cases.into_iter().chain([("gen3.urdf", "base_link", "end_effector_link")]).enumerate()
    {
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        check_against_k(&text, file, base, tip, 30 + seed as u64);
    }
}

/// d/dq of sum(w . p) + sum(V : R) by autodiff against central differences of `SpatialChain::fk`.
#[test]
fn tensor_fk_gradient_matches_finite_differences() {
    let chain = SpatialChain::from_urdf_str(ARM, "test_arm.urdf", "base", "flange")
        .unwrap()
        .with_base([0.1, 0.0, 0.2], [0.0, 0.3, 0.0])
        .with_tool([0.0, 0.05, 0.1], [0.2, 0.0, 0.0]);
    assert_gradient_matches_finite_differences(&chain, 5);
}

pub(super) fn assert_gradient_matches_finite_differences(chain: &SpatialChain, seed: u64) {
    let device = device().autodiff();
    let (batch, n) = (8, chain.dof());
    let mut rng = Rng::seed_from(seed);
    let q = rows_f64(chain, &mut rng, batch);
    let weights: Vec<f64> = (0..batch * 12).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let objective =
        |qb: &[f64], wb: &[f64]| -> f64 { pose_row(&chain.fk(qb).unwrap()).iter().zip(wb).map(|(x, w)| x * w).sum() };
    let tensor = TensorSpatialChain::with_dtype(chain, &device, DType::F64);
    let qt = Tensor::<2>::from_data(TensorData::new(q.clone(), [batch, n]), (&device, DType::F64)).require_grad();
    let w = |cols: std::ops::Range<usize>| -> Tensor<2> {
        let values: Vec<f64> = (0..batch).flat_map(|b| weights[b * 12..b * 12 + 12][cols.clone()].to_vec()).collect();
        Tensor::from_data(TensorData::new(values, [batch, cols.len()]), (&device, DType::F64))
    };
    let (p, r) = tensor.pose_rows(qt.clone());
    let loss = (p * w(0..3)).sum() + (r * w(3..12)).sum();
    let grads = loss.backward();
    let grad = qt.grad(&grads).unwrap().into_data().try_to_vec::<f64>().unwrap();
    let h = 1e-6;
    for b in 0..batch {
        let wb = &weights[b * 12..b * 12 + 12];
        for j in 0..n {
            let (mut plus, mut minus) = (q[b * n..(b + 1) * n].to_vec(), q[b * n..(b + 1) * n].to_vec());
            plus[j] += h;
            minus[j] -= h;
            let fd = (objective(&plus, wb) - objective(&minus, wb)) / (2.0 * h);
            let ad = grad[b * n + j];
            assert!((fd - ad).abs() < 1e-6, "row {b} joint {j}: autodiff {ad} vs finite difference {fd}");
        }
    }
}

/// The `f32` chain (the training type) stays within float rounding of the `f64` one.
#[test]
fn tensor_fk_in_f32_is_close_to_f64() {
    let device = device();
    let chain = SpatialChain::from_urdf_str(ARM, "test_arm.urdf", "base", "flange").unwrap();
    let mut rng = Rng::seed_from(6);
    let q = rows_f64(&chain, &mut rng, 16);
    let tensor = TensorSpatialChain::new(&chain, &device);
    let qt = Tensor::<2>::from_data(TensorData::new(q.iter().map(|&v| v as f32).collect(), [16, 6]), &device);
    let (p, _) = tensor.pose_rows(qt);
    let p = p.into_data().try_to_vec::<f32>().unwrap();
    for b in 0..16 {
        let plain = chain.fk(&q[b * 6..b * 6 + 6]).unwrap().position;
        for i in 0..3 {
            assert!((f64::from(p[3 * b + i]) - plain[i]).abs() < 1e-5, "row {b}");
        }
    }
}
