//! End to end on the tabletop task: `tsl run` on the small config writes the output contract for
//! both students, beats random students, takes `[own_states]` for the student it names, and is
//! byte-reproducible.

mod common;

use common::{read_json, scratch, stderr, tsl};

const CONFIG: &str = "configs/tabletop-small.toml";

fn run_into(name: &str) -> std::path::PathBuf {
    let dir = scratch(name);
    let out = tsl(&["run", "--config", CONFIG, "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "tsl run failed: {}", stderr(&out));
    dir
}

#[test]
fn tabletop_run_writes_the_contract_and_is_reproducible() {
    let dir = run_into("tabletop-a");
    let summary = read_json(&dir.join("summary.json"));
    assert_eq!(summary["task"], "tabletop");
    assert!(summary["teacher"]["reach_m"].as_f64().unwrap() > 0.5);
    for student in ["ur5e", "gen3"] {
        let s = &summary["students"][student];
        for block in [s, &s["random_init"], &s["direct_vae"]] {
            for key in ["position_mm", "position_ratio", "orientation_deg"] {
                for p in ["p50", "p90", "p99", "max"] {
                    assert!(block[key][p].as_f64().is_some_and(f64::is_finite), "{student}: {key}.{p} in {block}");
                }
            }
            assert!(block["limit_violations"].as_u64().is_some(), "{student}: limit_violations");
        }
        let steering = &s["steering"];
        assert!(steering["all_position_ratio_final"]["p50"].as_f64().is_some(), "{student}: steering");
        // The limit events' shares: over every steered joint step of the student, and over the
        // in-region paths' (whose events are part of all paths').
        let dof = if student == "ur5e" { 6.0 } else { 7.0 };
        let steps = steering["samples"].as_f64().unwrap() * steering["steps"].as_f64().unwrap() * dof;
        let (share, events) =
            (steering["all_limit_event_share"].as_f64().unwrap(), steering["limit_violations"].as_f64().unwrap());
        assert!((share - events / steps).abs() < 1e-12, "{student}: share {share}, {events} of {steps}");
        let inside = &steering["limit_events"];
        let inside_events = inside["velocity"].as_f64().unwrap() + inside["position"].as_f64().unwrap();
        let inside_steps = steps * steering["in_region_share"].as_f64().unwrap();
        let inside_share = steering["limit_event_share"].as_f64().unwrap();
        assert!(inside_events <= events, "{student}: {inside_events} in region of {events}");
        assert!((inside_share - inside_events / inside_steps.max(1.0)).abs() < 1e-9, "{student}: {inside_share}");
        let (ours, random) =
            (s["position_mm"]["p50"].as_f64().unwrap(), s["random_init"]["position_mm"]["p50"].as_f64().unwrap());
        assert!(ours * 3.0 < random, "{student}: TSL p50 {ours} mm vs random init {random} mm");
    }
    assert!(dir.join("report.html").exists());
    // [own_states] names the Gen3 only: its record holds the round, its curve the round's steps.
    let (gen3, ur5e) =
        (read_json(&dir.join("records/transfer_gen3.json")), read_json(&dir.join("records/transfer_ur5e.json")));
    let rounds = gen3["own_state_rounds"].as_array().expect("the Gen3's own-state rounds");
    assert!(rounds.len() == 1 && rounds[0]["pairs"].as_u64().unwrap() > 0, "{rounds:?}");
    assert_eq!(gen3["loss"].as_array().unwrap().len(), 150 + 50);
    assert!(ur5e.get("own_state_rounds").is_none() && ur5e["loss"].as_array().unwrap().len() == 150);
    let again = run_into("tabletop-b");
    for file in
        ["students/ur5e/student.safetensors", "students/gen3/student.safetensors", "teacher/teacher.safetensors"]
    {
        let (a, b) = (std::fs::read(dir.join(file)).unwrap(), std::fs::read(again.join(file)).unwrap());
        assert!(a == b, "{file} differs between two runs of the same config");
    }
}

/// An arm nobody tuned, from a ROS-style URDF (xacro's output, with transmissions, gazebo and
/// ros2_control tags, package:// meshes and a gripper of mimic joints), given only its four keys:
/// the stage finds its ready posture and records it, and its student beats its random init.
#[test]
fn an_arm_given_only_its_four_keys_runs_end_to_end_and_beats_random_init_and_standing_still() {
    let dir = scratch("tabletop-untuned");
    let text = std::fs::read_to_string(common::root().join(CONFIG)).unwrap();
    let (start, end) = (text.find("[students.ur5e]").unwrap(), text.find("[steering]").unwrap());
    let urdf = common::root().join("crates/kinematics/fixtures/ros_arm.urdf");
    let table = format!(
        "[students.rosarm]\nurdf = {:?}\nbase_link = \"base_link\"\ntip_link = \"tool0\"\ntool_xyz = [0.0, 0.0, 0.15]\n\n",
        urdf.to_str().unwrap()
    );
    let robots = format!("\"{}/", common::root().join("robots").to_str().unwrap());
    let text = format!("{}{table}{}", &text[..start], &text[end..])
        .replace(r#"students = ["gen3"]"#, "students = []")
        .replace("\"../robots/", &robots);
    let config = dir.join("untuned.toml");
    std::fs::write(&config, text).unwrap();
    let out_dir = dir.join("run");
    let out = tsl(&["run", "--config", config.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "tsl run failed: {}", stderr(&out));
    let record = read_json(&out_dir.join("records/transfer_rosarm.json"));
    let ready = record["ready"].as_array().unwrap();
    assert_eq!(ready.len(), 6, "the arm's six joints, none of the gripper's");
    assert_eq!(&record["found_ready"]["q"], &record["ready"]);
    assert!(record["own_state_rounds"].as_array().is_some_and(|r| r.len() == 1), "{record}");
    let s = &read_json(&out_dir.join("summary.json"))["students"]["rosarm"];
    let (ours, random) =
        (s["position_mm"]["p50"].as_f64().unwrap(), s["random_init"]["position_mm"]["p50"].as_f64().unwrap());
    assert!(ours * 20.0 < random, "TSL p50 {ours} mm vs random init {random} mm");
    let still = s["never_moving"]["position_mm"]["p50"].as_f64().unwrap();
    assert!(ours * 5.0 < still, "TSL p50 {ours} mm vs a student that never moves {still} mm");
    assert_eq!(s["limit_violations"].as_u64(), Some(0), "{s}");
}
