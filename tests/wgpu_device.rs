//! The GPU path computed, not only compiled: small Circle and Tennis runs on `--device wgpu`
//! against the same runs on Flex, checkpoints moved between the two, the fused tanh's dispatch,
//! and the error of a machine without an adapter. CI runs them on Debian's software Vulkan
//! (lavapipe); they are built only with the feature:
//! `cargo test --release -p tsl-cli --features wgpu --test wgpu_device`.
//!
//! The two devices start from the same weights (`tsl_models::seeded` draws a GPU model's initial
//! weights on Flex) and the same data, so their runs differ only by floats: Flex's rational tanh
//! against wgpu's exp, other summation orders. The bounds below are those gaps as measured on
//! lavapipe (docs/results.md, "The GPU path"), with room for other drivers.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use burn::tensor::{Device, Tensor, TensorData};
use common::{config_with, copy_tree, read_json, root, scratch, stderr};
use tsl_models::{Decoder, DeviceKind, MlpShape};

/// Largest relative gap allowed between a Flex and a wgpu loss curve of the small runs.
const LOSS_TOLERANCE: f64 = 1e-3;
/// Largest relative gap allowed between the two devices' evaluated drift (p50, p99).
const DRIFT_TOLERANCE: f64 = 1e-3;

/// `tsl` with a private runtime folder for the Vulkan loader (without one it warns at start).
fn tsl_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    let runtime = std::env::temp_dir().join(format!("tsl-xdg-{}", std::process::id()));
    std::fs::create_dir_all(&runtime).unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_tsl"));
    command.args(args).current_dir(root()).env("XDG_RUNTIME_DIR", &runtime);
    command.envs(env.iter().copied()).output().expect("the tsl binary runs")
}

fn tsl_ok(args: &[&str]) {
    let out = tsl_with(args, &[]);
    assert!(out.status.success(), "tsl {args:?}: {}", stderr(&out));
}

fn numbers(value: &serde_json::Value) -> Vec<f64> {
    value.as_array().unwrap_or_else(|| panic!("an array: {value}")).iter().map(|v| v.as_f64().unwrap()).collect()
}

/// The largest gap between two curves, relative to the larger of each pair.
fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "curves of one length");
    assert!(!a.is_empty());
    a.iter().zip(b).map(|(x, y)| (x - y).abs() / x.abs().max(y.abs()).max(1e-9)).fold(0.0, f64::max)
}

fn assert_close(what: &str, a: &[f64], b: &[f64], tolerance: f64) {
    let gap = relative_gap(a, b);
    eprintln!("{what}: relative gap {gap:.3e} over {} values", a.len());
    assert!(gap <= tolerance, "{what}: flex and wgpu differ by {gap:.3e} (bound {tolerance:.0e})");
}

fn circle_curves(run: &Path) -> (Vec<f64>, Vec<f64>) {
    let teacher = read_json(&run.join("records/teacher.json"));
    let transfer = read_json(&run.join("records/transfer_4r.json"));
    (numbers(&teacher["epochs"]["reconstruction"]), numbers(&transfer["loss"]))
}

fn circle_drift(run: &Path) -> Vec<f64> {
    let drift = &read_json(&run.join("summary.json"))["students"]["4r"]["distance_ratio"];
    vec![drift["p50"].as_f64().unwrap(), drift["p99"].as_f64().unwrap()]
}

/// The small Circle run, shortened (lavapipe runs a step in tens of milliseconds where Flex takes
/// one), on both devices: teacher and transfer losses and the drift agree; each device's
/// checkpoints evaluate on the other to the same numbers, and a transfer on Flex from the teacher
/// trained on wgpu follows the Flex run's.
#[test]
fn circle_on_wgpu_agrees_with_flex_and_its_checkpoints_move_between_them() {
    let dir = scratch("wgpu-circle");
    let edits = [
        ("epochs = 30", "epochs = 4"),
        ("steps = 60\n", "steps = 12\n"),
        ("enabled = true", "enabled = false"),
        ("steps = 20\n", "steps = 4\n"),
    ];
    let cfg = config_with(&dir, "configs/circle-small.toml", "config.toml", &edits);
    let (flex, wgpu) = (dir.join("flex"), dir.join("wgpu"));
    for (device, out) in [("flex", &flex), ("wgpu", &wgpu)] {
        tsl_ok(&["run", "--config", &cfg, "--device", device, "--out", out.to_str().unwrap()]);
        assert_eq!(read_json(&out.join("summary.json"))["device"], device);
    }
    let ((teacher_f, transfer_f), (teacher_w, transfer_w)) = (circle_curves(&flex), circle_curves(&wgpu));
    assert_close("circle teacher reconstruction by epoch", &teacher_f, &teacher_w, LOSS_TOLERANCE);
    assert_close("circle 4r transfer loss by step", &transfer_f, &transfer_w, LOSS_TOLERANCE);
    assert_close("circle 4r drift p50, p99", &circle_drift(&flex), &circle_drift(&wgpu), DRIFT_TOLERANCE);

    // Each run's files evaluated on the other device: the same drift to the last digit (the
    // evaluation itself runs in plain Rust from the loaded weights).
    for (run, other) in [(&flex, "wgpu"), (&wgpu, "flex")] {
        let moved = dir.join(format!("{}-on-{other}", run.file_name().unwrap().to_string_lossy()));
        copy_tree(run, &moved);
        tsl_ok(&["eval", "--config", &cfg, "--device", other, "--out", moved.to_str().unwrap()]);
        assert_eq!(circle_drift(&moved), circle_drift(run), "{} evaluated on {other}", run.display());
    }
    // The wgpu teacher's checkpoint trains a student on Flex as the Flex teacher does.
    let mixed = dir.join("wgpu-teacher-flex-student");
    copy_tree(&wgpu, &mixed);
    tsl_ok(&["transfer", "--student", "4r", "--config", &cfg, "--device", "flex", "--out", mixed.to_str().unwrap()]);
    assert_close(
        "circle 4r transfer on flex from the wgpu teacher",
        &transfer_f,
        &circle_curves(&mixed).1,
        LOSS_TOLERANCE,
    );
}

/// The small Tennis teachers and a student's transfer on both devices, from one expert and
/// dataset made on Flex (PPO is the CPU's work: its rollouts run in plain Rust).
#[test]
fn tennis_teacher_and_transfer_on_wgpu_agree_with_flex() {
    let dir = scratch("wgpu-tennis");
    let cfg = config_with(&dir, "configs/tennis-small.toml", "config.toml", &[]);
    let expert = dir.join("expert");
    for stage in ["train-expert", "gen-expert"] {
        tsl_ok(&[stage, "--config", &cfg, "--device", "flex", "--out", expert.to_str().unwrap()]);
    }
    let mut curves = Vec::new();
    for device in ["flex", "wgpu"] {
        let out = dir.join(device);
        copy_tree(&expert, &out);
        for stage in [&["train-teacher"][..], &["transfer", "--student", "3r"]] {
            let mut args = stage.to_vec();
            args.extend(["--config", &cfg, "--device", device, "--out", out.to_str().unwrap()]);
            tsl_ok(&args);
        }
        let teacher = read_json(&out.join("records/teacher_aim.json"));
        let transfer = read_json(&out.join("records/transfer_aim_3r.json"));
        curves.push((numbers(&teacher["epochs"]["reconstruction"]), numbers(&transfer["loss"])));
    }
    assert_close("tennis aim teacher reconstruction by epoch", &curves[0].0, &curves[1].0, LOSS_TOLERANCE);
    assert_close("tennis aim 3r transfer loss by step", &curves[0].1, &curves[1].1, LOSS_TOLERANCE);
}

fn flex_and_wgpu() -> (Device, Device) {
    (DeviceKind::Flex.device().unwrap(), DeviceKind::Wgpu.device().expect("a wgpu adapter (CI: lavapipe)"))
}

fn values(t: Tensor<1>) -> Vec<f32> {
    t.into_data().try_into_vec::<f32>().unwrap()
}

/// tanh and its gradient on wgpu (Burn's ops) against Flex's fused kernel, over the range the
/// networks see and past the saturation.
#[test]
fn tanh_and_its_gradient_on_wgpu_match_the_fused_cpu_kernel() {
    let (flex, wgpu) = flex_and_wgpu();
    let x: Vec<f32> = (0..=400).map(|i| -10.0 + 0.05 * i as f32).collect();
    let run = |device: &Device| {
        let ad = device.clone().autodiff();
        let input = Tensor::<1>::from_data(TensorData::new(x.clone(), [x.len()]), &ad).require_grad();
        let y = tsl_models::tanh(input.clone());
        let grads = (y.clone() * y.clone()).sum().backward();
        (values(y.without_autodiff()), values(input.grad(&grads).unwrap()))
    };
    let ((y_flex, g_flex), (y_wgpu, g_wgpu)) = (run(&flex), run(&wgpu));
    for i in 0..x.len() {
        assert!((y_flex[i] - y_wgpu[i]).abs() <= 1e-5, "tanh({}) flex {} wgpu {}", x[i], y_flex[i], y_wgpu[i]);
        assert!((g_flex[i] - g_wgpu[i]).abs() <= 1e-5, "gradient at {}: flex {} wgpu {}", x[i], g_flex[i], g_wgpu[i]);
    }
}

/// A seed gives the same initial weights on wgpu as on Flex (the premise of the comparisons).
#[test]
fn a_seed_draws_the_same_weights_on_wgpu_as_on_flex() {
    let (flex, wgpu) = flex_and_wgpu();
    let shape = MlpShape::new(7, &[16, 16], 4);
    let weights = |device: &Device| {
        let decoder = tsl_models::seeded(&device.clone().autodiff(), 5, |d| Decoder::new(&shape, d));
        decoder.mlp().export().into_iter().flat_map(|(w, b)| w.into_iter().chain(b)).collect::<Vec<f32>>()
    };
    assert_eq!(weights(&flex), weights(&wgpu));
}

/// No adapter (the Vulkan loader and EGL, wgpu's fallback, pointed at no driver): one line that
/// names wgpu, no panic, and the stages done before the device was needed keep their files.
#[test]
fn a_machine_without_an_adapter_gets_one_line() {
    let dir = scratch("wgpu-no-adapter");
    let out = dir.join("run");
    let missing = dir.join("no-driver.json");
    let missing = missing.to_str().unwrap();
    let no_driver =
        [("VK_ICD_FILENAMES", missing), ("VK_DRIVER_FILES", missing), ("__EGL_VENDOR_LIBRARY_FILENAMES", missing)];
    let run = tsl_with(
        &["run", "--config", "configs/circle-small.toml", "--device", "wgpu", "--out", out.to_str().unwrap()],
        &no_driver,
    );
    let error = stderr(&run);
    assert!(!run.status.success(), "{error}");
    assert!(!error.contains("panicked"), "{error}");
    let last = error.lines().last().unwrap();
    assert!(last.starts_with("error: ") && last.contains("wgpu"), "{error}");
    assert!(out.join("expert/5r_dataset.json").is_file(), "the expert's dataset stays");
    let bench = tsl_with(&["bench", "--device", "wgpu", "--steps", "1"], &no_driver);
    assert!(!bench.status.success() && !stderr(&bench).contains("panicked"), "{}", stderr(&bench));
}

/// The tabletop's batched spatial FK of the Panda and its gradient on wgpu against Flex.
#[test]
fn the_spatial_fk_and_its_gradient_on_wgpu_match_flex() {
    use tsl_kinematics::spatial::{SpatialChain, TensorSpatialChain};
    let (flex, wgpu) = flex_and_wgpu();
    let chain =
        SpatialChain::from_urdf_file(root().join("robots/panda.urdf"), "panda_link0", "panda_hand_tcp").unwrap();
    let batch = 64;
    let mut rng = tsl_rng::Rng::seed_from(3);
    let limits = chain.position_limits();
    let q: Vec<f32> = (0..batch)
        .flat_map(|_| limits.iter().map(|&(lo, hi)| rng.uniform(lo, hi) as f32).collect::<Vec<_>>())
        .collect();
    let run = |device: &Device| {
        let ad = device.clone().autodiff();
        let fk = TensorSpatialChain::new(&chain, &ad);
        let input = Tensor::<2>::from_data(TensorData::new(q.clone(), [batch, chain.dof()]), &ad).require_grad();
        let (position, rotation) = fk.pose_rows(input.clone());
        let grads = (position.clone().sum() + rotation.clone().sum()).backward();
        let flat = |t: Tensor<2>| t.without_autodiff().into_data().try_into_vec::<f32>().unwrap();
        let gradient = input.grad(&grads).unwrap().into_data().try_into_vec::<f32>().unwrap();
        (flat(position).into_iter().chain(flat(rotation)).collect::<Vec<_>>(), gradient)
    };
    let ((pose_flex, grad_flex), (pose_wgpu, grad_wgpu)) = (run(&flex), run(&wgpu));
    let worst = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    let (pose_gap, grad_gap) = (worst(&pose_flex, &pose_wgpu), worst(&grad_flex, &grad_wgpu));
    eprintln!("panda fk: pose gap {pose_gap:.2e}, gradient gap {grad_gap:.2e}");
    assert!(pose_gap <= 1e-5 && grad_gap <= 1e-4, "pose gap {pose_gap:e}, gradient gap {grad_gap:e}");
}
