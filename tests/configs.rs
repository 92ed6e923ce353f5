//! The shipped configs and the code's defaults say the same thing.

use std::path::Path;

use tsl_pipeline::{Loaded, Overrides};
use tsl_tennis::TennisRun;
use tsl_tennis::env::TennisConfig;

#[test]
fn the_tennis_config_sets_the_tasks_defaults() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/tennis.toml");
    let loaded = Loaded::<TennisRun>::load(&path).unwrap();
    let mut from_file = loaded.config.tennis.clone();
    let default = TennisConfig::default();
    // The file leaves the start posture to the arm's ready pose, which the default spells out.
    if from_file.start_posture.is_empty() {
        from_file.start_posture = default.start_posture.clone();
    }
    assert_eq!(from_file, default, "TennisConfig::default() is the setting the expert learned with");
}

/// Each edit `(from, to, expected)` of the shipped config `name` is refused in one line that
/// contains `expected`.
fn assert_edits_refused(name: &str, edits: &[(&str, &str, &str)]) {
    let base = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs").join(name)).unwrap();
    // One folder per call: tests run side by side, and two may edit the same config.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("tsl-configs-{}-{call}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for &(from, to, expected) in edits {
        assert!(base.contains(from), "{name} has `{from}`");
        let path = dir.join("broken.toml");
        std::fs::write(&path, base.replacen(from, to, 1)).unwrap();
        let error = format!(
            "{:#}",
            tsl_cli::open(&path, Overrides::default()).err().unwrap_or_else(|| panic!("`{to}` was accepted"))
        );
        assert!(error.contains(expected) && !error.contains('\n'), "`{to}`: {error}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A broken steering table is refused in one line naming the table and the field.
#[test]
fn broken_steering_tables_are_refused_naming_the_field() {
    assert_edits_refused(
        "circle-small.toml",
        &[
            ("samples = 100\nsteps = 30", "samples = 0\nsteps = 30", "[steering]: samples and steps"),
            ("steps = 30\n", "steps = 30\nhand = { max_speed = -1.0 }\n", "max_speed"),
            ("steps = 30\n", "steps = 30\nhand = { speed = 1.0 }\n", "speed"),
            ("horizon = 5\n", "horizon = 0\n", "[steering_training]"),
            ("pool_size = 512\n", "pool_size = 512\nheld_share = 2.0\n", "held_share"),
        ],
    );
}

/// A planar config's own tables (the region, the pool, the arms) are refused in one line naming
/// the table, as the planar skeleton checks them for every planar task.
#[test]
fn broken_planar_tables_are_refused_naming_the_table() {
    assert_edits_refused(
        "circle-small.toml",
        &[
            ("inner_radius = 0.5", "inner_radius = 0.9", "[circle]: inner_radius and outer_radius"),
            ("dt = 0.05 ", "dt = -0.05 ", "[circle]: dt must be a positive number"),
            ("dt = 0.05 ", "dt = 0.05\nradius = 1.0 ", "unknown field `radius`"),
            ("speed = 0.3 ", "speed = -0.3 ", "[expert]"),
            ("size = 2048", "size = 0", "[pool]: size must be at least 1"),
            ("links = [0.25, 0.25, 0.25, 0.25]", "links = []", "[students.4r] `links`"),
            ("links = [0.2, 0.2, 0.2, 0.2, 0.2]", "links = [0.2, -0.2]", "[teacher] `links`"),
        ],
    );
}

/// Tabletop's `[steering_training]` is the table Circle's is, checked alike; its pairs start
/// within the pool's burn-in, so Circle's `max_steps` is refused. The expert's walk is checked
/// as Circle's.
#[test]
fn a_tabletop_steering_phase_and_expert_walk_are_checked_as_circles() {
    let phase = |keys: &str| {
        format!("[steering_training]\nsteps = 10\nbatch = 64\n{keys}\noptim = {{ lr = 1e-3 }}\n\n[steering]")
    };
    let (no_horizon, wide_share, max_steps) = (
        phase("horizon = 0\npool_size = 64"),
        phase("horizon = 5\npool_size = 64\nheld_share = 2.0"),
        phase("horizon = 5\npool_size = 64\nmax_steps = 3"),
    );
    assert_edits_refused(
        "tabletop-small.toml",
        &[
            ("[steering]", &no_horizon, "[steering_training] steps, batch, horizon and pool_size"),
            ("[steering]", &wide_share, "[steering_training] `held_share`"),
            ("[steering]", &max_steps, "[steering_training] `max_steps`"),
            ("pure_fraction = 0.5 ", "pure_fraction = 1.5 ", "[expert]: pure_fraction"),
            ("speed_margin = 0.5 ", "speed_margin = 0.0 ", "[expert]: speed_margin"),
        ],
    );
}

/// The walk keys both IK experts declare once (`ik_expert_settings!`) are checked alike, each
/// error naming the task's speed unit.
#[test]
fn both_experts_walk_keys_are_checked_in_their_units() {
    assert_edits_refused(
        "circle-small.toml",
        &[
            ("\nspeed = 0.3 ", "\nspeed = 0.0 ", "[expert]: speed must be a positive number of L/s"),
            ("segment_steps = [10, 40]", "segment_steps = [0, 40]", "[expert]: segment_steps"),
        ],
    );
    assert_edits_refused(
        "tabletop-small.toml",
        &[("\nspeed = 0.1 ", "\nspeed = nan ", "[expert]: speed must be a positive number of m/s")],
    );
}

/// PPO's minibatch threads change only the speed, so the Tennis config's hash (under which its
/// models and people's games are kept) does not see them; a setting that moves numbers does.
#[test]
fn the_tennis_hash_ignores_ppo_threads_only() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/tennis.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let hash_of = |text: &str| Loaded::<TennisRun>::parse(text, &path).unwrap().hash;
    let threads = "\nthreads = 2 ";
    assert!(text.contains(threads), "configs/tennis.toml sets PPO's threads");
    let one_thread = text.replacen(threads, "\nthreads = 1 ", 1);
    assert_eq!(hash_of(&text), hash_of(&one_thread));
    let other_lr = text.replacen("\nlr = 3e-4", "\nlr = 4e-4", 1);
    assert_ne!(other_lr, text);
    assert_ne!(hash_of(&text), hash_of(&other_lr));
}

/// The hand players' table and the pool's hand are refused in one line naming the field.
#[test]
fn broken_hand_tables_of_a_tennis_config_are_refused_naming_the_field() {
    let hand = "hand = { hold_steps = [25, 100], jump_share = 0.5 }";
    let hands = |table: &str| format!("[eval.hands]\n{table}\n\n[eval.lookahead]");
    let (slow, backwards, unknown) =
        (hands("sweep_speed = [0.0, 2.0]"), hands("hold_s = [3.0, 1.0]"), hands("speed = 1.0"));
    assert_edits_refused(
        "tennis-small.toml",
        &[
            ("[eval.lookahead]", &slow, "[eval.hands] sweep_speed"),
            ("[eval.lookahead]", &backwards, "[eval.hands] hold_s"),
            ("[eval.lookahead]", &unknown, "speed"),
            (hand, "hand = { hold_steps = [25, 100], jump_share = 1.5 }", "[pool.hand] jump_share"),
            ("hand_share = 0.5 ", "hand_share = 1.5 ", "[pool] `hand_share`"),
            (hand, "", "[pool] `hand_share`"),
        ],
    );
}

/// The ball terms refuse a negative weight, the analytic gradient (which does not cover them) and
/// reattached own-state labels (whose teacher paths have no recorded strikes); Eq. 13's weights
/// and the pairs' noise are checked by the config itself.
#[test]
fn broken_ball_terms_are_refused_naming_the_field() {
    let weights = "ball_velocity = 0.1\n";
    assert_edits_refused(
        "tennis-small.toml",
        &[
            (weights, "ball_velocity = -0.1\n", "[loss] `ball_contact`, `ball_velocity`"),
            ("horizon = 2\n", "horizon = 1\ngradient = \"analytic\"\n", "gradient = \"autodiff\""),
            ("max_gap = 0.1\n", "max_gap = 0.1\nlabel = \"reattached\"\n", "label = \"recorded\""),
            ("[loss]\nposition = 1.0", "[loss]\nposition = -1.0", "[loss]: the term weights"),
            ("posture_noise = 0.1", "posture_noise = -0.1", "[pool.pairs]: posture_noise"),
        ],
    );
}

/// A student's own `bat_point` replaces `[loss] bat_point` for that student alone (the shipped
/// 3R matches the tips, the 5R the config's wrists), moves the config's hash, and an unknown
/// point is refused.
#[test]
fn a_students_own_bat_point_is_its_alone() {
    use tsl_tennis::transfer::BatPoint;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/tennis.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let parse = |text: &str| Loaded::<TennisRun>::parse(text, &path).unwrap();
    let own = "\nbat_point = \"tip\" ";
    assert!(text.contains(own), "configs/tennis.toml's 3R matches the tips");
    let (shipped, without) = (parse(&text), parse(&text.replacen(own, "\n", 1)));
    let point = |run: &Loaded<TennisRun>, name: &str| run.config.transfer_task(name).unwrap().weights.bat_point;
    assert_eq!(shipped.config.loss.bat_point, BatPoint::Wrist);
    assert_eq!((point(&shipped, "3r"), point(&shipped, "5r")), (BatPoint::Tip, BatPoint::Wrist));
    assert_eq!((point(&without, "3r"), point(&without, "5r")), (BatPoint::Wrist, BatPoint::Wrist));
    assert_ne!(shipped.hash, without.hash);
    let bad = text.replacen(own, "\nbat_point = \"middle\" ", 1);
    let Err(error) = Loaded::<TennisRun>::parse(&bad, &path) else { panic!("an unknown point was accepted") };
    let error = format!("{error:#}");
    assert!(error.contains("middle") && error.contains("tennis.toml") && !error.contains('\n'), "{error}");
}

/// A broken expert selection is refused in one line naming the table and the field.
#[test]
fn broken_expert_selections_are_refused_naming_the_field() {
    assert_edits_refused(
        "tennis.toml",
        &[
            ("runs = 4 ", "runs = 0 ", "[expert_training.selection]: runs, every, games and keep"),
            ("keep = 2 ", "keep = 0 ", "[expert_training.selection]: runs, every, games and keep"),
            ("keep = 2 ", "keep = 2\nbest = 1 ", "unknown field `best`"),
            ("every = 40 ", "every = 0 ", "[expert_training.selection]"),
        ],
    );
}
