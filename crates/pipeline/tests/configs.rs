//! The shipped configs and the code's defaults say the same thing.

use std::path::Path;

use tsl_envs::tennis::TennisConfig;
use tsl_pipeline::AnyConfig;

#[test]
fn the_tennis_config_sets_the_tasks_defaults() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/tennis.toml");
    let AnyConfig::Tennis(loaded) = AnyConfig::load(&path).unwrap() else { panic!("a Tennis config") };
    let mut from_file = loaded.config.tennis.clone();
    let default = TennisConfig::default();
    // The file leaves the start posture to the arm's ready pose, which the default spells out.
    if from_file.start_posture.is_empty() {
        from_file.start_posture = default.start_posture.clone();
    }
    assert_eq!(from_file, default, "TennisConfig::default() is the setting the expert learned with");
}
