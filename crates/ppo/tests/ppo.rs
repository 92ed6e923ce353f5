//! The PPO loop end to end on Pendulum-v1: a quick run with a checkpoint round trip (including
//! Adam's state and its hash check), and the (ignored, minutes-long) learning check.

use std::time::Instant;

use tsl_envs::VecEnv;
use tsl_envs::pendulum::Pendulum;
use tsl_models::{DeviceKind, Mlp, MlpShape, Printed, Silent};
use tsl_ppo::{Ppo, PpoCheckpointMeta, PpoConfig, RunningNorm, Selection, best_point, evaluate};

fn device() -> burn::tensor::Device {
    DeviceKind::Flex.device().unwrap().autodiff()
}

/// Burn's device seed is process-wide: tests that seed it and draw weights hold this.
static SEEDING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A quick Pendulum run over 4 games: `updates` rollouts of 32 steps, 2 minibatches, 2 epochs.
fn quick(updates: usize) -> PpoConfig {
    PpoConfig {
        total_env_steps: 4 * 32 * updates,
        num_steps: 32,
        num_minibatches: 2,
        update_epochs: 2,
        ..Default::default()
    }
}

/// Four Pendulum observations to compare policies on.
fn probe() -> Vec<f32> {
    (0..12).map(|i| (i as f32 * 0.7).sin()).collect()
}

/// Minibatch steps on two threads (the actor's terms and the critic's on forked graphs) train
/// the policy exactly as one graph does: the same actions and value losses, bit for bit.
#[test]
fn two_threads_train_the_policy_as_one_bit_for_bit() {
    let train = |threads: usize| {
        let config = PpoConfig { threads, ..quick(3) };
        let mut env = Pendulum::new(4);
        // Training draws from the device's random stream too: hold the lock throughout.
        let _seeding = SEEDING.lock().unwrap_or_else(|e| e.into_inner());
        let mut ppo = Ppo::new(config, env.obs_dim(), env.action_dim(), 4, &device());
        ppo.train(&mut env, None, &mut Silent).unwrap();
        let obs = probe();
        let losses = |r: &tsl_ppo::UpdateRecord| [r.policy_loss, r.value_loss, r.entropy, r.approx_kl];
        (ppo.agent().act(&obs), ppo.history.iter().map(losses).collect::<Vec<_>>())
    };
    let (one, two) = (train(1), train(2));
    assert!(one.1.iter().flatten().all(|v| v.is_finite()) && one.1[0] != one.1[2], "training moved: {:?}", one.1);
    assert_eq!(one, two, "two threads train as one graph");
}

/// The critic's warm-up updates leave the actor and its log-std as they were (only the value
/// function learns), and the updates after them move the actor; `train_until` stops at the
/// update it is given.
#[test]
fn critic_warmup_updates_leave_the_actor_alone() {
    let config = PpoConfig { normalize_obs: false, critic_warmup_updates: 3, ..quick(6) };
    let mut env = Pendulum::new(4);
    let _seeding = SEEDING.lock().unwrap_or_else(|e| e.into_inner());
    let mut ppo = Ppo::new(config, env.obs_dim(), env.action_dim(), 4, &device());
    let obs = probe();
    let before = ppo.agent();
    ppo.train_until(&mut env, 3, None, &mut Silent).unwrap();
    assert_eq!(ppo.updates, 3);
    let warmed = ppo.agent();
    assert_eq!(warmed.policy.mean(&obs), before.policy.mean(&obs), "the actor moved during the warm-up");
    assert_eq!(warmed.policy.log_std, before.policy.log_std);
    assert_ne!(warmed.policy.values(&obs), before.policy.values(&obs), "the critic did not learn");
    ppo.train(&mut env, None, &mut Silent).unwrap();
    assert_eq!(ppo.updates, 6);
    assert_ne!(ppo.agent().policy.mean(&obs), before.policy.mean(&obs), "the actor never learned");
}

/// Frozen observation statistics normalise but never move; unfrozen ones follow the games.
#[test]
fn frozen_observation_statistics_stay_as_given() {
    let train = |freeze: bool| {
        let config = PpoConfig { update_epochs: 1, freeze_obs_norm: freeze, ..quick(2) };
        let mut env = Pendulum::new(4);
        let _seeding = SEEDING.lock().unwrap_or_else(|e| e.into_inner());
        let device = device();
        let given = RunningNorm { mean: vec![0.5, -0.5, 1.0], var: vec![2.0, 3.0, 4.0], count: 10.0 };
        let actor = Mlp::new(&MlpShape::new(env.obs_dim(), &[16], env.action_dim()), &device);
        let mut ppo = Ppo::from_actor(config, actor, Some(given.clone()), 4, &device);
        ppo.train(&mut env, None, &mut Silent).unwrap();
        (ppo.agent().obs_norm.unwrap(), given)
    };
    let (frozen, given) = train(true);
    assert_eq!(frozen, given);
    let (moved, given) = train(false);
    assert_ne!(moved.mean, given.mean);
    assert!(moved.count > given.count);
}

#[test]
fn a_short_run_checkpoints_and_resumes_with_identical_actions() {
    let dir = std::env::temp_dir().join(format!("tsl-ppo-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("policy.json");
    let config = PpoConfig { num_minibatches: 4, ..quick(2) };
    let mut env = Pendulum::new(4);
    let device = device();
    let _seeding = SEEDING.lock().unwrap_or_else(|e| e.into_inner());
    let mut ppo = Ppo::new(config.clone(), env.obs_dim(), env.action_dim(), 4, &device);
    let before = ppo.agent();
    let summary = ppo.train(&mut env, Some(&path), &mut Silent).unwrap();
    assert_eq!((summary.env_steps, summary.updates), (256, 2));
    let after = ppo.agent();
    let obs = probe();
    assert_ne!(before.act(&obs), after.act(&obs), "training changed nothing");

    let resumed = Ppo::resume(&path, &device).unwrap();
    assert_eq!((resumed.env_steps, resumed.updates), (256, 2));
    assert_eq!(resumed.config, config);
    let agent = resumed.agent();
    // JSON keeps the statistics to the last bit or so (serde_json's default float parser).
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs().max(1.0);
    let (a, b) = (agent.obs_norm.as_ref().unwrap(), after.obs_norm.as_ref().unwrap());
    for (&x, &y) in a.mean.iter().chain(&a.var).zip(b.mean.iter().chain(&b.var)) {
        assert!(close(x, y), "{x} vs {y}");
    }
    assert_eq!(agent.act(&obs), after.act(&obs));
    assert_eq!(agent.policy, after.policy);
    // The learning curve and the training time survive the checkpoint, the curve's floats to the
    // last bit or so too: on an AVX2 machine a policy loss came back one digit off in the 17th.
    assert_eq!(resumed.history.len(), ppo.history.len());
    for (a, b) in resumed.history.iter().zip(&ppo.history) {
        assert_eq!(
            (a.update, a.env_steps, a.mean_return.is_some(), a.mean_length.is_some()),
            (b.update, b.env_steps, b.mean_return.is_some(), b.mean_length.is_some())
        );
        let floats = |r: &tsl_ppo::UpdateRecord| {
            [
                r.seconds,
                r.mean_return.unwrap_or(0.0),
                r.mean_length.unwrap_or(0.0),
                r.policy_loss,
                r.value_loss,
                r.entropy,
                r.approx_kl,
            ]
        };
        assert!(floats(a).iter().zip(floats(b)).all(|(&x, y)| close(x, y)), "{a:?} vs {b:?}");
    }
    assert_eq!(ppo.history.iter().map(|r| (r.update, r.env_steps)).collect::<Vec<_>>(), [(1, 128), (2, 256)]);
    assert!(resumed.train_seconds > 0.0 && resumed.train_seconds == ppo.train_seconds);
    // A resumed run continues to the new total, extending the curve and the clock.
    let mut resumed = resumed;
    resumed.config.total_env_steps = 384;
    assert_eq!(resumed.train(&mut env, None, &mut Silent).unwrap().updates, 3);
    assert_eq!(resumed.history.len(), 3);
    assert!(resumed.train_seconds > ppo.train_seconds);

    // Adam's state sits beside the policy, and a damaged one is refused by its hash.
    let meta: PpoCheckpointMeta = tsl_artifacts::read_json(&path).unwrap();
    assert!(!meta.optimizer_file.is_empty() && !meta.optimizer_hash.is_empty());
    assert!(meta.optimizer_by_place && meta.param_ids.is_empty());
    let optimizer_file = dir.join(&meta.optimizer_file);
    let mut bytes = std::fs::read(&optimizer_file).expect("the optimiser state file exists");
    // Its entries are named by the parameters' places: two MLPs of 3 layers (weight, bias) and
    // the log-std, 13 in all; none by one of Burn's ids.
    let text = String::from_utf8_lossy(&bytes);
    assert!((0..13).all(|k| text.contains(&format!("{k}.momentum"))), "state not keyed by place");
    assert!(!text.contains("13.momentum"));
    for id in tsl_models::param_ids(ppo.policy()) {
        assert!(!text.contains(&id.to_string()), "{id} in {text}");
    }
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x5a;
    std::fs::write(&optimizer_file, bytes).unwrap();
    let error = Ppo::resume(&path, &device).err().expect("a corrupted optimiser state resumed").to_string();
    assert!(error.contains("optimizer_hash"), "{error}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A save killed after its data files but before its sidecar leaves the previous checkpoint
/// whole: each save names its data files by update, and the next complete save removes the
/// orphans and the files it replaced.
#[test]
fn a_save_killed_before_its_sidecar_leaves_the_previous_checkpoint_whole() {
    let dir = std::env::temp_dir().join(format!("tsl-ppo-kill-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("policy.json");
    let config = PpoConfig { update_epochs: 1, ..quick(2) };
    let listing = || {
        let mut names: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names
    };
    let mut env = Pendulum::new(4);
    let device = device();
    let _seeding = SEEDING.lock().unwrap_or_else(|e| e.into_inner());
    let mut ppo = Ppo::new(config, env.obs_dim(), env.action_dim(), 4, &device);
    ppo.train(&mut env, Some(&path), &mut Silent).unwrap();
    let saved = ["policy.json", "policy.u000002.optim.bpk", "policy.u000002.safetensors"];
    assert_eq!(listing(), saved, "the first update's files were not removed");
    // The kill: the next update's data files are on disk (here damaged ones), its sidecar is not.
    for name in ["policy.u000003.optim.bpk", "policy.u000003.safetensors"] {
        std::fs::write(dir.join(name), b"half a save").unwrap();
    }
    let mut resumed = Ppo::resume(&path, &device).expect("the previous checkpoint resumes");
    assert_eq!(resumed.updates, 2);
    resumed.config.total_env_steps = 4 * 32 * 3;
    resumed.train(&mut env, Some(&path), &mut Silent).unwrap();
    assert_eq!(listing(), ["policy.json", "policy.u000003.optim.bpk", "policy.u000003.safetensors"]);
    assert_eq!(Ppo::resume(&path, &device).unwrap().updates, 3);
    std::fs::remove_dir_all(&dir).ok();
}

/// PPO's Pendulum-v1 settings for `steps` env steps.
fn pendulum_config(steps: usize) -> PpoConfig {
    PpoConfig {
        total_env_steps: steps,
        num_steps: 128,
        lr: 1e-3,
        gamma: 0.95,
        gae_lambda: 0.95,
        update_epochs: 10,
        num_minibatches: 8,
        seed: 3,
        ..Default::default()
    }
}

/// The mean return of 40 evaluation episodes of the agent after `steps` env steps of PPO on
/// Pendulum-v1 (32 games), and before any.
fn pendulum_returns(steps: usize) -> (f64, f64) {
    let num_envs = 32;
    let config = pendulum_config(steps);
    let mut env = Pendulum::new(num_envs);
    let _seeding = SEEDING.lock().unwrap_or_else(|e| e.into_inner());
    let mut ppo = Ppo::new(config, env.obs_dim(), env.action_dim(), num_envs, &device());
    let mean = |ppo: &Ppo| {
        let returns = evaluate(&ppo.agent(), &mut Pendulum::new(20), 40, 12345);
        returns.iter().sum::<f64>() / returns.len() as f64
    };
    let before = mean(&ppo);
    ppo.train(&mut env, None, &mut Silent).unwrap();
    (before, mean(&ppo))
}

/// PPO learns, at a size CI runs: a broken PPO (the advantage's sign flipped, say) misses the bar.
#[test]
fn ppo_learns_pendulum_in_ci() {
    let start = Instant::now();
    let (before, after) = pendulum_returns(PENDULUM_CI_STEPS);
    println!(
        "pendulum {PENDULUM_CI_STEPS} steps: mean return {before:.1} -> {after:.1} in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    assert!(after >= PENDULUM_CI_BAR, "mean return {before:.1} -> {after:.1}, bar {PENDULUM_CI_BAR}");
}

const PENDULUM_CI_STEPS: usize = 32 * 128 * 40;
const PENDULUM_CI_BAR: f64 = -400.0;

#[test]
#[ignore = "trains for minutes; run with --ignored --nocapture"]
fn ppo_learns_pendulum() {
    let num_envs = 32;
    let config = pendulum_config(1_000_000);
    let mut env = Pendulum::new(num_envs);
    let mut ppo = Ppo::new(config, env.obs_dim(), env.action_dim(), num_envs, &device());
    let start = Instant::now();
    let summary = ppo.train(&mut env, None, &mut Printed).unwrap();
    let seconds = start.elapsed().as_secs_f64();
    let returns = evaluate(&ppo.agent(), &mut Pendulum::new(20), 100, 12345);
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    println!(
        "pendulum: {} env steps in {seconds:.1} s = {:.0} env steps/s; training return {:.1}; \
         eval mean return over {} episodes {mean:.1}",
        summary.env_steps,
        summary.env_steps as f64 / seconds,
        summary.mean_return,
        returns.len()
    );
    assert!(mean >= -400.0, "mean return {mean}");
}

/// A run trained with a selection keeps the policy of its best score, not its last: scores
/// scripted as 1, 5, 2 at updates 2, 4 and 6 leave `best.json` at update 4, acting as the policy
/// acted then and not as the last one; a target of 5 stops the run at update 4, and resumed from
/// there it trains no more.
#[test]
fn a_selection_keeps_the_best_policy_not_the_last_and_stops_at_its_target() {
    let dir = std::env::temp_dir().join(format!("tsl-ppo-selection-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (best_path, last_path) = (dir.join("best.json"), dir.join("last.json"));
    let mut env = Pendulum::new(4);
    let device = device();
    let _seeding = SEEDING.lock().unwrap_or_else(|e| e.into_inner());
    let run = |target: Option<f64>, env: &mut Pendulum| {
        let mut ppo = Ppo::new(quick(6), env.obs_dim(), env.action_dim(), 4, &device);
        let mut acted = Vec::new();
        let scripted = [1.0, 5.0, 2.0];
        let score = |agent: &tsl_ppo::Agent| {
            acted.push(agent.act(&probe()));
            scripted[acted.len() - 1]
        };
        let mut selection = Selection { every: 2, target, best_path: best_path.clone(), score: Box::new(score) };
        ppo.train_selecting(env, usize::MAX, Some(&last_path), Some(&mut selection), &mut Silent).unwrap();
        drop(selection);
        (ppo, acted)
    };
    let (ppo, acted) = run(None, &mut env);
    let updates: Vec<usize> = ppo.evaluations.iter().map(|p| p.update).collect();
    assert_eq!(updates, [2, 4, 6]);
    assert_eq!(best_point(&ppo.evaluations), Some(1));
    let best = Ppo::resume(&best_path, &device).unwrap();
    assert_eq!(best.updates, 4);
    assert_ne!(acted[1], acted[2], "the policy did not move between the scores");
    assert_eq!(best.agent().act(&probe()), acted[1], "best.json is not the policy scored best");
    assert_eq!(ppo.agent().act(&probe()), acted[2]);

    let (stopped, acted) = run(Some(5.0), &mut env);
    assert_eq!((stopped.updates, acted.len()), (4, 2), "the run went on past its target");
    let mut resumed = Ppo::resume(&last_path, &device).unwrap();
    assert_eq!(resumed.updates, 4);
    let mut selection = Selection { every: 2, target: Some(5.0), best_path, score: Box::new(|_| f64::NAN) };
    resumed.train_selecting(&mut env, usize::MAX, None, Some(&mut selection), &mut Silent).unwrap();
    assert_eq!(resumed.updates, 4, "a resumed run that had reached its target trained on");
    std::fs::remove_dir_all(&dir).ok();
}
