//! Damaged files are refused, never a panic, an abort or an allocation blow-up: thousands of
//! randomly damaged checkpoint sidecars and weights, PPO checkpoints (sidecar, weights, Adam's
//! state), datasets and configs, each loaded the way the pipeline loads it.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use proptest::prelude::*;
use tsl_circle::env::{CircleExpert, CircleTask};
use tsl_envs::pendulum::Pendulum;
use tsl_envs::{Arm, Dataset, VecEnv};
use tsl_models::{
    Architecture, CheckpointMeta, Decoder, DeviceKind, Expectation, MlpShape, Silent, load_decoder, save_checkpoint,
};
use tsl_ppo::{Ppo, PpoConfig};

/// The intact files every case starts from.
struct Fixture {
    dir: PathBuf,
}

const LINKS: [f64; 4] = [0.25; 4];

fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("tsl-corruption-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let device = DeviceKind::Ndarray.device().unwrap();
        for (name, seed) in [("model", 1), ("other", 2)] {
            device.seed(seed);
            let shape = MlpShape::new(2 + 4, &[16, 16], 4);
            let decoder = Decoder::new(&shape, &device);
            let meta = CheckpointMeta {
                task: "circle".into(),
                robot: "4r".into(),
                links: LINKS.to_vec(),
                latent_dim: 2,
                architecture: Architecture::Decoder(shape),
                config_hash: "abc".into(),
                trained_by: "tsl".into(),
                weights_file: String::new(),
                weights_hash: String::new(),
            };
            save_checkpoint(&decoder, &dir.join(format!("{name}.json")), meta).unwrap();
        }
        let arm = Arm::new("4r", LINKS.to_vec(), None, 0.65, 1.0).unwrap();
        let expert = CircleExpert { trajectories: 3, steps_per_trajectory: 8, ..CircleExpert::default() };
        expert.dataset(&CircleTask::paper(), &arm, 3, "abc").unwrap().save(&dir.join("dataset.json")).unwrap();
        // Two PPO checkpoints after one update each (the data files named by update).
        for (name, seed) in [("policy", 1), ("otherpolicy", 2)] {
            let mut env = Pendulum::new(2);
            let config = PpoConfig {
                total_env_steps: 2 * 16,
                num_steps: 16,
                num_minibatches: 2,
                update_epochs: 1,
                hidden: vec![16, 16],
                seed,
                ..Default::default()
            };
            let mut ppo = Ppo::new(config, env.obs_dim(), env.action_dim(), 2, &device.clone().autodiff());
            ppo.train(&mut env, Some(&dir.join(format!("{name}.json"))), &mut Silent).unwrap();
        }
        let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/circle-small.toml");
        std::fs::copy(config, dir.join("config.toml")).unwrap();
        Fixture { dir }
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum File {
    Sidecar,
    Weights,
    Dataset,
    Config,
    PpoSidecar,
    PpoWeights,
    PpoOptimizer,
}

impl File {
    fn name(self) -> &'static str {
        match self {
            File::Sidecar => "model.json",
            File::Weights => "model.safetensors",
            File::Dataset => "dataset.json",
            File::Config => "config.toml",
            File::PpoSidecar => "policy.json",
            File::PpoWeights => "policy.u000001.safetensors",
            File::PpoOptimizer => "policy.u000001.optim.bpk",
        }
    }

    /// Data files whose hash the sidecar holds: every change is refused.
    fn hashed(self) -> bool {
        matches!(self, File::Weights | File::PpoWeights | File::PpoOptimizer)
    }

    fn sidecar(self) -> &'static str {
        if matches!(self, File::PpoSidecar | File::PpoWeights | File::PpoOptimizer) { "policy" } else { "model" }
    }
}

const FILES: [File; 7] =
    [File::Sidecar, File::Weights, File::Dataset, File::Config, File::PpoSidecar, File::PpoWeights, File::PpoOptimizer];

#[derive(Debug, Clone)]
enum Damage {
    /// Keep this share of the bytes.
    Truncate(f64),
    /// Flip bit `bit` of the byte at each share of the length.
    Flips(Vec<(f64, u8)>),
    /// Put these bytes at a share of the length.
    Insert(f64, Vec<u8>),
    /// The other model's weights behind this sidecar.
    SwapWeights,
    /// The first hidden width of the sidecar's network replaced by this.
    Width(usize),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        (0.0..1.0f64).prop_map(Damage::Truncate),
        prop::collection::vec((0.0..1.0f64, 0u8..8), 1..6).prop_map(Damage::Flips),
        (0.0..1.0f64, prop::collection::vec(any::<u8>(), 1..32)).prop_map(|(at, b)| Damage::Insert(at, b)),
        Just(Damage::SwapWeights),
        prop_oneof![Just(0usize), Just(17), Just(1 << 20), Just(usize::MAX), 1usize..100_000].prop_map(Damage::Width),
    ]
}

fn file() -> impl Strategy<Value = File> {
    prop::sample::select(FILES.to_vec())
}

fn at(len: usize, share: f64) -> usize {
    ((len as f64 * share) as usize).min(len.saturating_sub(1))
}

/// Copies the fixture into `case` and damages `file` there. Returns whether the damage must be
/// refused (a file that is still valid after, say, a flipped bit in a digit may load).
fn damaged(case: &Path, file: File, damage: &Damage) -> bool {
    let src = &fixture().dir;
    let _ = std::fs::remove_dir_all(case);
    std::fs::create_dir_all(case).unwrap();
    for name in FILES.map(File::name).into_iter().chain(["other.safetensors", "otherpolicy.u000001.safetensors"]) {
        std::fs::copy(src.join(name), case.join(name)).unwrap();
    }
    let path = case.join(file.name());
    let mut bytes = std::fs::read(&path).unwrap();
    let before = bytes.clone();
    match damage {
        Damage::Truncate(share) => bytes.truncate(at(bytes.len(), *share)),
        Damage::Flips(flips) => {
            for (share, bit) in flips {
                let i = at(bytes.len(), *share);
                bytes[i] ^= 1 << bit;
            }
        }
        Damage::Insert(share, extra) => {
            let i = at(bytes.len(), *share);
            bytes.splice(i..i, extra.iter().copied());
        }
        Damage::SwapWeights => {
            let (this, other) = match file.sidecar() {
                "policy" => (File::PpoWeights.name(), "otherpolicy.u000001.safetensors"),
                _ => (File::Weights.name(), "other.safetensors"),
            };
            std::fs::copy(case.join(other), case.join(this)).unwrap();
            return true;
        }
        Damage::Width(w) => {
            // The first width after the sidecar's first `[` or `"hidden"`: a hidden layer's.
            let sidecar = case.join(format!("{}.json", file.sidecar()));
            let text = std::fs::read_to_string(&sidecar).unwrap();
            let from = text.find("\"hidden\"").unwrap_or(0);
            let i = from + text[from..].find("16").expect("a width of 16");
            std::fs::write(&sidecar, format!("{}{w}{}", &text[..i], &text[i + 2..])).unwrap();
            return *w != 16;
        }
    }
    std::fs::write(&path, &bytes).unwrap();
    // The weights are protected by their hash; a JSON file cut before its last non-blank byte is
    // never whole (a TOML file cut in its last comment still is).
    let cut_json = matches!(damage, Damage::Truncate(_))
        && matches!(file, File::Sidecar | File::Dataset | File::PpoSidecar)
        && before[bytes.len()..].iter().any(|b| !b.is_ascii_whitespace());
    bytes != before && (file.hashed() || cut_json)
}

/// Loads every file of `case` as the pipeline does; Err if any is refused.
fn load(case: &Path) -> Result<(), String> {
    let device = DeviceKind::Ndarray.device().unwrap();
    let expect = Expectation { task: Some("circle"), robot: Some("4r"), links: Some(&LINKS) };
    load_decoder(&case.join("model.json"), &expect, &device).map_err(|e| e.to_string())?;
    Dataset::load(&case.join("dataset.json"), "4r", &LINKS).map_err(|e| e.to_string())?;
    tsl_cli::open(&case.join("config.toml"), tsl_pipeline::Overrides::default()).map_err(|e| e.to_string())?;
    // As `train-expert` resumes, then acting as the evaluation does.
    let ppo = Ppo::resume(&case.join("policy.json"), &device.clone().autodiff()).map_err(|e| e.to_string())?;
    let obs = vec![0.5f32; ppo.policy().obs_dim()];
    ppo.agent().act(&obs);
    Ok(())
}

proptest! {
    // A fixed seed: the same 2000 cases on every run (50,000 cases over 25 random seeds passed
    // when this was written).
    #![proptest_config(ProptestConfig {
        cases: 2000,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(12),
        ..ProptestConfig::default()
    })]

    #[test]
    fn damaged_files_are_refused_without_a_panic(file in file(), damage in damage()) {
        let case = fixture().dir.join("case");
        let must_fail = damaged(&case, file, &damage);
        let outcome = catch_unwind(AssertUnwindSafe(|| load(&case)));
        prop_assert!(outcome.is_ok(), "loading panicked after {damage:?} of {file:?}");
        let result = outcome.unwrap();
        if must_fail {
            prop_assert!(result.is_err(), "{damage:?} of {file:?} was accepted");
        }
        if let Err(e) = &result {
            prop_assert!(!e.contains('\n'), "one line: {e}");
        }
    }
}

#[test]
fn the_intact_files_load() {
    let case = fixture().dir.join("intact");
    assert!(!damaged(&case, File::Config, &Damage::Flips(vec![])));
    load(&case).unwrap();
}
