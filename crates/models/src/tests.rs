use burn::tensor::{Device, Tensor};

use super::*;

fn cpu() -> Device {
    DeviceKind::Ndarray.device().unwrap()
}

fn lcg_values(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = tsl_rng::Rng::seed_from(seed);
    (0..n).map(|_| rng.uniform(-1.0, 1.0) as f32).collect()
}

#[test]
fn dense_forward_matches_burn() {
    let device = cpu();
    device.seed(1);
    let mlp = Mlp::new(&MlpShape::new(9, &[64, 64], 4), &device);
    let input = lcg_values(9 * 37, 2);
    let burn_out = to_vec(mlp.forward(matrix(input.clone(), 37, 9, &device)));
    let dense_out = DenseMlp::from_mlp(&mlp).forward(&input);
    assert_eq!(burn_out.len(), dense_out.len());
    for (a, b) in burn_out.iter().zip(&dense_out) {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }
}

/// `compose_affine_input` rebuilds the first layer so that g(x) = f(A x + c) exactly, and
/// `Mlp::from_layers` builds the network back from exported layers.
#[test]
fn an_affine_input_folds_into_the_first_layer() {
    let device = cpu();
    device.seed(3);
    let f = Mlp::new(&MlpShape::new(4, &[16, 8], 3), &device);
    let (x_dim, rows) = (5, 11);
    let a: Vec<f64> = lcg_values(4 * x_dim, 4).iter().map(|&v| f64::from(v)).collect();
    let c: Vec<f64> = lcg_values(4, 5).iter().map(|&v| f64::from(v) * 2.0).collect();
    let g = Mlp::from_layers(&compose_affine_input(&f.export(), &a, &c, x_dim).unwrap(), &device).unwrap();
    assert_eq!(g.shape(), MlpShape(vec![5, 16, 8, 3]));
    let x = lcg_values(rows * x_dim, 6);
    let u: Vec<f32> = x
        .chunks_exact(x_dim)
        .flat_map(|row| {
            (0..4).map(|i| (c[i] + (0..x_dim).map(|j| a[i * x_dim + j] * f64::from(row[j])).sum::<f64>()) as f32)
        })
        .collect();
    let want = DenseMlp::from_mlp(&f).forward(&u);
    let got = to_vec(g.forward(matrix(x, rows, x_dim, &device)));
    for (w, v) in want.iter().zip(&got) {
        assert!((w - v).abs() < 1e-5, "{w} vs {v}");
    }
    assert!(compose_affine_input(&f.export(), &a[1..], &c, x_dim).is_err());
    let mut broken = f.export();
    broken[1].0.pop();
    assert!(Mlp::from_layers(&broken, &device).is_err());
}

#[test]
fn vae_loss_matches_hand_computed_values() {
    let device = cpu();
    // Two samples, 2-D action, 1-D code.
    let out = CvaeOutput {
        action: matrix(vec![1.0, 2.0, 0.0, 0.0], 2, 2, &device),
        mean: matrix(vec![0.0, 1.0], 2, 1, &device),
        log_std: matrix(vec![0.0, (2.0f32).ln()], 2, 1, &device),
    };
    let target = matrix(vec![4.0, 6.0, 0.0, 0.0], 2, 2, &device);
    let loss = vae_loss(&out, target, 0.5);
    // ||(-3, -4)|| = 5 and 0 -> mean 2.5.
    let rec = to_vec(loss.reconstruction)[0];
    assert!((rec - 2.5).abs() < 1e-5, "{rec}");
    // KL: sample 1 -> 0; sample 2: 0.5 * (4 + 1 - 1 - ln 4) = 2 - ln 2; mean (2 - ln 2) / 2.
    let kl = to_vec(loss.kl)[0];
    let expected = (2.0 - 2.0f32.ln()) / 2.0;
    assert!((kl - expected).abs() < 1e-5, "{kl} vs {expected}");
    let total = to_vec(loss.total)[0];
    assert!((total - (2.5 + 0.5 * expected)).abs() < 1e-5);
}

#[test]
fn fit_learns_a_regression_and_stops_on_nan() {
    let device = cpu().autodiff();
    device.seed(3);
    let xs = lcg_values(256, 4);
    let ys: Vec<f32> = xs.iter().map(|x| (2.0 * x).sin()).collect();
    let x = matrix(xs, 256, 1, &device);
    let y = matrix(ys, 256, 1, &device);
    let model = Mlp::new(&MlpShape::new(1, &[16], 1), &device);
    let optim = OptimConfig { lr: 1e-2, weight_decay: 0.0, lr_final_ratio: 1.0, grad_clip_norm: None, threads: 1 };
    let mse = |m: &Mlp, _: &usize, _: BatchPart| {
        let err = (m.forward(x.clone()) - y.clone()).square().mean();
        StepLoss { total: err.clone(), parts: vec![("mse", err)] }
    };
    let (_, history) = fit(model, 300, &optim, "regression", |step| step, mse, &mut Silent).unwrap();
    let first = history[0].loss;
    let last = history.last().unwrap().loss;
    assert!(last < first * 0.05, "loss {first} -> {last}");
    assert_eq!(history[10].parts.names().collect::<Vec<_>>(), ["mse"]);
    assert!((history[10].part("mse") - history[10].loss).abs() < 1e-12);

    let model = Mlp::new(&MlpShape::new(1, &[4], 1), &device);
    let nan_at_5 = |m: &Mlp, step: &usize, _: BatchPart| {
        let out = m.forward(x.clone()).mean();
        let total = if *step == 5 { out.clone().div_scalar(0.0).mul_scalar(0.0) } else { out };
        StepLoss { total, parts: vec![] }
    };
    let err = fit(model, 10, &optim, "diverging", |step| step, nan_at_5, &mut Silent).unwrap_err().to_string();
    assert!(err.contains("diverging") && err.contains("step 5"), "{err}");
}

/// Parts keep their names and the loss's order, in the record, in JSON and in the NaN error.
#[test]
fn loss_parts_are_named_in_records_and_errors() {
    let device = cpu().autodiff();
    device.seed(4);
    let x = matrix(lcg_values(32, 5), 32, 1, &device);
    let optim = OptimConfig { lr: 1e-3, weight_decay: 0.0, lr_final_ratio: 1.0, grad_clip_norm: None, threads: 1 };
    let loss_at = |m: &Mlp, step: &usize, _: BatchPart| {
        let out = m.forward(x.clone()).square().mean();
        let zeta = if *step == 2 { out.clone().div_scalar(0.0) } else { out.clone().mul_scalar(2.0) };
        StepLoss { total: out.clone(), parts: vec![("zeta", zeta), ("alpha", out.mul_scalar(3.0))] }
    };
    let model = Mlp::new(&MlpShape::new(1, &[4], 1), &device);
    let (_, history) = fit(model.clone(), 2, &optim, "named", |step| step, loss_at, &mut Silent).unwrap();
    let r = &history[1];
    assert!((r.part("zeta") - 2.0 * r.loss).abs() < 1e-6 && (r.part("alpha") - 3.0 * r.loss).abs() < 1e-6);
    assert_eq!(r.parts.get("beta"), None);
    let json = serde_json::to_string(&r.parts).unwrap();
    assert!(json.starts_with("{\"zeta\":") && json.contains(",\"alpha\":"), "{json}");
    let err = fit(model, 3, &optim, "named", |step| step, loss_at, &mut Silent).unwrap_err().to_string();
    assert!(err.contains("step 2") && err.contains("loss part `zeta`"), "{err}");
}

#[test]
fn lr_schedule_is_cosine_to_the_final_ratio() {
    let o = OptimConfig { lr: 1.0, weight_decay: 0.0, lr_final_ratio: 0.1, grad_clip_norm: None, threads: 1 };
    assert!((o.lr_at(0, 101) - 1.0).abs() < 1e-12);
    assert!((o.lr_at(50, 101) - 0.55).abs() < 1e-12);
    assert!((o.lr_at(100, 101) - 0.1).abs() < 1e-12);
}

fn meta(robot: &str, shape: CvaeShape) -> CheckpointMeta {
    CheckpointMeta {
        task: "reach".into(),
        robot: robot.into(),
        links: vec![0.2; 5],
        latent_dim: shape.latent_dim,
        architecture: Architecture::Cvae(shape),
        config_hash: "abc".into(),
        trained_by: "teacher".into(),
        weights_file: String::new(),
        weights_hash: String::new(),
    }
}

#[test]
fn checkpoint_round_trip_and_checks() {
    let device = cpu();
    device.seed(5);
    let dir = std::env::temp_dir().join(format!("tsl-models-ckpt-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let path = dir.join("teacher.json");
    let shape = CvaeShape::paper(5, 5, 2);
    let vae = ConditionalVae::new(&shape, &device);
    save_checkpoint(&vae, &path, meta("5r", shape)).unwrap();

    let z = matrix(lcg_values(2 * 8, 6), 8, 2, &device);
    let s = matrix(lcg_values(5 * 8, 7), 8, 5, &device);
    let before = to_vec(vae.decoder().forward(z.clone(), s.clone()));
    let expect = Expectation { task: Some("reach"), robot: Some("5r"), links: Some(&[0.2; 5]) };
    let (decoder, loaded_meta) = load_decoder(&path, &expect, &device).unwrap();
    assert_eq!(loaded_meta.robot, "5r");
    assert_eq!(to_vec(decoder.forward(z.clone(), s.clone())), before);
    let (vae2, _) = load_cvae(&path, &expect, &device).unwrap();
    assert_eq!(to_vec(vae2.decoder().forward(z, s)), before);

    let wrong = Expectation { robot: Some("4r"), ..Default::default() };
    let err = load_decoder(&path, &wrong, &device).unwrap_err().to_string();
    assert!(err.contains("teacher.json") && err.contains("`robot`"), "{err}");

    // Weights swapped behind the metadata's back are refused.
    let other = ConditionalVae::new(&CvaeShape::paper(5, 5, 2), &device);
    save_checkpoint(&other, &dir.join("other.json"), meta("5r", CvaeShape::paper(5, 5, 2))).unwrap();
    std::fs::copy(dir.join("other.safetensors"), dir.join("teacher.safetensors")).unwrap();
    let err = load_decoder(&path, &expect, &device).unwrap_err().to_string();
    assert!(err.contains("weights_hash"), "{err}");
}

#[test]
fn the_same_model_saves_to_the_same_bytes() {
    let device = cpu();
    device.seed(8);
    let dir = std::env::temp_dir().join(format!("tsl-models-bytes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let shape = CvaeShape::paper(5, 5, 2);
    let vae = ConditionalVae::new(&shape, &device);
    // Each save builds its header maps afresh; their hash order differed from save to save.
    let files: Vec<Vec<u8>> = (0..8)
        .map(|i| {
            let path = dir.join(format!("m{i}.json"));
            save_checkpoint(&vae, &path, meta("5r", shape.clone())).unwrap();
            std::fs::read(dir.join(format!("m{i}.safetensors"))).unwrap()
        })
        .collect();
    assert!(files.iter().all(|f| f == &files[0]), "byte-identical weight files");
    let sidecar = |i: usize| std::fs::read_to_string(dir.join(format!("m{i}.json"))).unwrap();
    assert_eq!(sidecar(0).replace("m0.", "m7."), sidecar(7), "the same weights hash");
    let header =
        |b: &[u8]| String::from_utf8(b[8..8 + u64::from_le_bytes(b[..8].try_into().unwrap()) as usize].to_vec());
    let text = header(&files[0]).unwrap();
    let (format, producer) = (text.find("\"format\"").unwrap(), text.find("\"producer\"").unwrap());
    assert!(format < producer, "metadata keys in sorted order: {text}");

    // The canonical form of a file is itself, and a header whose length runs past the end is refused.
    assert_eq!(canonical_safetensors(&files[0]).unwrap(), files[0]);
    let mut broken = files[0].clone();
    broken[..8].copy_from_slice(&u64::MAX.to_le_bytes());
    assert!(canonical_safetensors(&broken).unwrap_err().contains("past the end"));
}

#[test]
fn device_names_parse() {
    assert_eq!("flex".parse::<DeviceKind>().unwrap(), DeviceKind::Flex);
    assert!("tpu".parse::<DeviceKind>().unwrap_err().contains("ndarray"));
    let _ = Tensor::<1>::zeros([1], &DeviceKind::Flex.device().unwrap());
}

/// A decoder with given codes learns to use them: the action is 0.5 z + s.
#[test]
fn labelled_decoder_learns_to_follow_its_code() {
    let device = cpu().autodiff();
    let mut rng = tsl_rng::Rng::seed_from(4);
    let n = 2048;
    let states: Vec<f32> = (0..n).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
    let codes: Vec<f32> = (0..n).map(|_| rng.uniform(-1.5, 1.5) as f32).collect();
    let actions: Vec<f32> = states.iter().zip(&codes).map(|(s, z)| 0.5 * z + s).collect();
    let data = PairData { states: &states, actions: &actions, state_dim: 1, action_dim: 1 };
    let shape = CvaeShape {
        state_dim: 1,
        action_dim: 1,
        latent_dim: 1,
        encoder_hidden: 8,
        head_hidden: 8,
        decoder_hidden: vec![32],
    };
    let optim = OptimConfig { lr: 1e-2, weight_decay: 0.0, lr_final_ratio: 1.0, grad_clip_norm: None, threads: 1 };
    let config = VaeTrainingConfig { epochs: 60, batch: 256, kl_weight: 0.0, latent_dim: 1, optim };
    let (decoder, losses) = train_labelled_decoder(
        &data,
        (&codes, 0.05),
        &shape,
        VaeFit { config: &config, device: &device, seed: 1, label: "labelled" },
        &mut Silent,
    )
    .unwrap();
    let (first, last) = (losses.reconstruction[0], *losses.reconstruction.last().unwrap());
    assert!(last < 0.2 * first && last < 0.06, "reconstruction {first} -> {last}");
    // The fixed posterior N(z, 0.05^2) has a KL that depends on the codes only.
    let expected_kl: f64 =
        codes.iter().map(|&z| 0.5 * (0.05f64.powi(2) + (z as f64).powi(2) - 1.0 - 0.05f64.powi(2).ln())).sum::<f64>()
            / n as f64;
    assert!((losses.kl[0] - expected_kl).abs() < 0.05 * expected_kl, "{} vs {expected_kl}", losses.kl[0]);
    // Moving z from -1 to 1 moves the action by about 1.
    let dense = DenseMlp::from_mlp(decoder.mlp());
    let out = dense.forward(&[-1.0, 0.2, 1.0, 0.2]);
    assert!((out[1] - out[0] - 1.0).abs() < 0.15, "{out:?}");
    // Codes of the wrong length are refused.
    assert!(
        train_labelled_decoder(
            &data,
            (&codes[1..], 0.05),
            &shape,
            VaeFit { config: &config, device: &device, seed: 1, label: "x" },
            &mut Silent
        )
        .is_err()
    );
}

/// A step on two threads (two halves of the batch on forked graphs) moves the weights as one
/// whole-batch step does, up to the order of the sums, and the same way every time.
#[test]
fn two_threads_train_as_one_up_to_rounding() {
    let device = cpu().autodiff();
    let (xs, n) = (lcg_values(512, 7), 512);
    let ys: Vec<f32> = xs.iter().map(|x| (3.0 * x).cos()).collect();
    let model = Mlp::new(&MlpShape::new(1, &[16, 16], 1), &device);
    let loss = |m: &Mlp, _: &usize, part: BatchPart| {
        let rows = part.rows(n);
        let x = matrix(xs[rows.clone()].to_vec(), rows.len(), 1, &device);
        let y = matrix(ys[rows.clone()].to_vec(), rows.len(), 1, &device);
        let err = (m.forward(x) - y).square().mean();
        StepLoss { total: err.clone(), parts: vec![("mse", err)] }
    };
    let train = |threads: usize| {
        let optim = OptimConfig { lr: 1e-2, threads, ..OptimConfig::default() };
        let (trained, history) = fit(model.clone(), 20, &optim, "split", |step| step, loss, &mut Silent).unwrap();
        (trained.export(), history)
    };
    let ((one, h1), (two, h2), (again, _)) = (train(1), train(2), train(2));
    assert_eq!(two, again, "two threads give the same weights run after run");
    let worst = one
        .iter()
        .zip(&two)
        .flat_map(|((w1, b1), (w2, b2))| w1.iter().zip(w2).chain(b1.iter().zip(b2)))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "weights apart by {worst}");
    assert!(one.iter().zip(&train(1).0).all(|(a, b)| a == b), "one thread is bit for bit the same each time");
    for (a, b) in h1.iter().zip(&h2) {
        assert!((a.loss - b.loss).abs() < 1e-5 * a.loss.max(1e-3), "step {}: {} vs {}", a.step, a.loss, b.loss);
        assert!((a.part("mse") - b.part("mse")).abs() < 1e-5 * a.loss.max(1e-3));
    }
    assert!(h1.last().unwrap().loss < h1[0].loss, "it learns");
}
