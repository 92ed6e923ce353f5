//! End-to-end tests of the `tsl` binary on the small Tennis config: the expert's training,
//! resume, evaluation contract and dataset, and the refusals of wrong inputs.

mod common;

use std::path::Path;

use common::{edited_config, read_json, root, scratch, stderr, tsl};

fn small_config() -> String {
    root().join("configs/tennis-small.toml").to_string_lossy().into_owned()
}

/// The small config's expert cannot learn in its budget (it checks the plumbing); this test
/// checks the learning: the real Tennis config for 1M env steps (about 20 s on 2 cores) more than
/// doubles the training return. Measured when written: 0.38 over the first five updates, 0.96 over
/// the last five; with the advantage sign flipped, 0.38 to 0.30.
/// The shipped expert's race keeps a policy that has learned the rally, and the policy it keeps is
/// the best one scored: four runs of 6M env steps each (733 updates, the cull at 720), scored
/// every 40 updates at their worst target. A run left in the plateau (one return of the serve)
/// scores 1-6 however long it trains (seeds 0-4 of the shipped config, 16M each); at 4M a run
/// that takes off reaches only 10.7 here, too close to tell. Here the finalists reach 39.3 and
/// 13.9, the others 2.4 and 4.9. Ranking the runs at the cull the wrong way round fails it.
#[test]
fn the_tennis_expert_race_keeps_a_run_that_learned_the_rally() {
    let dir = scratch("tennis-learns");
    let real = root().join("configs/tennis.toml").to_string_lossy().into_owned();
    let cfg = edited_config(&dir, &real, "total_env_steps = 16_000_000", "total_env_steps = 6_000_000");
    let out = dir.join("run");
    let o = tsl(&["train-expert", "--config", &cfg, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let record = read_json(&out.join("records/expert_training.json"));
    let runs = record["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    let best_of = |run: &serde_json::Value| {
        let best = run["best"].as_u64().unwrap() as usize;
        let curve = run["curve"].as_array().unwrap();
        if run["finalist"] == true {
            assert_eq!(curve.len(), 19, "scored every 40 updates to the cull (720), and at the last (733)");
        }
        (curve[best]["score"].as_f64().unwrap(), curve[best]["update"].as_u64().unwrap())
    };
    let kept = record["kept_run"].as_u64().unwrap() as usize;
    let (score, update) = best_of(&runs[kept]);
    assert!(runs.iter().all(|r| best_of(r).0 <= score), "the kept run is not the best: {runs:?}");
    assert!(score >= 20.0, "no run learned the rally: the best scored {score} per game");
    let meta = read_json(&out.join("expert/policy.json"));
    assert_eq!(meta["updates"].as_u64().unwrap(), update, "the expert is not the best policy scored");
    assert_eq!(record["updates"].as_u64().unwrap(), update);
}

/// The race on the small config: two runs to update 2, one finalist on to update 4. The runs
/// train on two threads, and the same config gives the same files twice; the expert is the
/// finalist's best policy, the other run stops at the cull, and a larger budget resumes the
/// finalist alone. Keeping every run fails it (the small runs score alike at the cull, so the
/// ranking's direction is the test above's to check).
#[test]
fn the_expert_race_is_deterministic_culls_and_resumes() {
    let dir = scratch("tennis-race");
    let race = "[expert_training.selection]\nruns = 2\nevery = 1\ngames = 4\ncull_at = 2\nkeep = 1\n\n[expert_eval]";
    let cfg = edited_config(&dir, &small_config(), "[expert_eval]", race);
    let (out, again) = (dir.join("run"), dir.join("again"));
    for o in [&out, &again] {
        let o = tsl(&["train-expert", "--config", &cfg, "--out", o.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let files = common::files_under(&out);
    assert!(files.iter().any(|f| f.starts_with("expert/runs/r1/") && f.ends_with(".safetensors")), "{files:?}");
    for f in files.iter().filter(|f| !common::holds_timings(f)) {
        common::assert_same_file(f, &out, &again);
    }
    let record = read_json(&out.join("records/expert_training.json"));
    let runs = record["runs"].as_array().unwrap();
    let best = |r: &serde_json::Value| {
        let curve = r["curve"].as_array().unwrap();
        curve.iter().map(|p| p["score"].as_f64().unwrap()).fold(f64::NEG_INFINITY, f64::max)
    };
    let finalist = runs.iter().position(|r| r["finalist"] == true).unwrap();
    let other = 1 - finalist;
    assert_eq!(runs[other]["finalist"], false);
    let at_cull = |r: &serde_json::Value| r["curve"][1]["score"].as_f64().unwrap();
    assert!(at_cull(&runs[finalist]) >= at_cull(&runs[other]), "the weaker run went on: {runs:?}");
    assert_eq!((runs[finalist]["updates"].as_u64(), runs[other]["updates"].as_u64()), (Some(4), Some(2)));
    let kept = record["kept_run"].as_u64().unwrap() as usize;
    assert!(runs.iter().all(|r| best(r) <= best(&runs[kept])));
    let kept_best = &runs[kept]["curve"][runs[kept]["best"].as_u64().unwrap() as usize];
    let meta = read_json(&out.join("expert/policy.json"));
    assert_eq!(meta["updates"], kept_best["update"], "the expert is not the kept run's best policy");

    let longer = edited_config(&dir, &cfg, "total_env_steps = 1024", "total_env_steps = 1536");
    let o = tsl(&["train-expert", "--config", &longer, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let record = read_json(&out.join("records/expert_training.json"));
    let updates: Vec<u64> = record["runs"].as_array().unwrap().iter().map(|r| r["updates"].as_u64().unwrap()).collect();
    let mut expected = vec![2, 2];
    expected[finalist] = 6;
    assert_eq!(updates, expected, "only the finalist trains on");
}

/// A real expert and aim teacher (`tests/fixtures/tennis-aim`, trained once from an earlier
/// shipped config: 600 dataset games, 40 epochs): a cheap 5R transfer from that teacher plays the
/// games far better than a random decoder of its shape, PPO from it (boost) ends above PPO from scratch, both runs learn
/// (their policies move) and scratch's reward rises. Summed over every player (20 games each)
/// when written: teacher 24.4 contacts per game, the student 21.5, its random init 1.0; boost
/// 6.45 -> 2.65 contacts, scratch 0.0 -> 0.8 (paper reward 0.30 -> 0.96 per game). Boost's dip
/// is real at this budget, from this weak student (results.md, "Tennis: boost"), so the test does
/// not ask it to keep its start. With the transfer's training left out (the student its random
/// init), boost's actor drawn at random, or PPO's learning rate 0, the test fails.
#[test]
fn a_transferred_tennis_student_plays_and_its_boost_beats_scratch() {
    let dir = scratch("tennis-fixture");
    let fixture = root().join("tests/fixtures/tennis-aim");
    let out = dir.join("run");
    common::copy_tree(&fixture.join("run"), &out);
    let (cfg, out_s) = (fixture.join("config.toml").to_string_lossy().into_owned(), out.to_str().unwrap());
    for command in [&["transfer", "--student", "5r"][..], &["boost", "--student", "5r"], &["eval"]] {
        let mut args = command.to_vec();
        args.extend(["--config", &cfg, "--out", out_s]);
        let o = tsl(&args);
        assert!(o.status.success(), "{command:?}: {}", stderr(&o));
    }
    let summary = read_json(&out.join("summary.json"));
    let teacher = &summary["teachers"]["aim"];
    let student = &teacher["students"]["5r"];
    let total = |row: &serde_json::Value| row.as_object().unwrap().values().map(|v| v.as_f64().unwrap()).sum::<f64>();
    let players = teacher["mean_bounces"].as_object().unwrap().len();
    assert_eq!(players, 7, "the three scripted players and the four hands");
    let (t, s, r) =
        (total(&teacher["mean_bounces"]), total(&student["mean_bounces"]), total(&student["random_init_mean_bounces"]));
    assert!(t >= 10.0, "the fixture's teacher really strikes: {t} contacts per game over {players} players");
    assert!(r <= 0.2 * t, "a random 5R decoder plays as the teacher: {r} against {t}");
    assert!(s >= 0.4 * t && s >= 3.0 * r, "the student keeps {s} of the teacher's {t} contacts (random init {r})");
    let boost = &summary["boost"]["5r"];
    let (start, end, scratch) = (
        boost["initial_mean_bounces"]["boost"].as_f64().unwrap(),
        boost["final_mean_bounces"]["boost"].as_f64().unwrap(),
        boost["final_mean_bounces"]["scratch"].as_f64().unwrap(),
    );
    assert!(start >= 1.0, "boost starts from the student's play: {start} contacts per game");
    assert!(end >= scratch + 1.0, "boost ends at {end} contacts per game, scratch at {scratch}");
    let record = read_json(&out.join("records/boost_5r.json"));
    for run in record["runs"].as_array().unwrap() {
        let curve: Vec<(f64, f64)> = run["curve"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p["mean_bounces"].as_f64().unwrap(), p["mean_reward"].as_f64().unwrap()))
            .collect();
        let (first, last) = (curve[0], curve[curve.len() - 1]);
        assert!(curve.iter().any(|p| p != &first), "{} did not change its play: {curve:?}", run["mode"]);
        if run["mode"] == "scratch" {
            assert!(last.1 >= first.1 + 0.2, "scratch did not learn: reward {} -> {} per game", first.1, last.1);
        }
    }
}

#[test]
fn tennis_run_writes_the_expert_contract_and_a_balanced_dataset() {
    let dir = scratch("tennis-run");
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let o = tsl(&["run", "--config", &small_config(), "--out", out_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    // `tsl run` runs CoachGAN beside every student; this barely trained expert gives it no
    // contact to learn from, which the run says and goes on.
    let line = "warning: coachgan 3r: [coachgan]: the expert made no bat contact after the ball crossed";
    assert!(stderr(&o).contains(line), "{}", stderr(&o));

    // The same run again: the same models and datasets, byte for byte.
    let again = dir.join("again");
    let o = tsl(&["run", "--config", &small_config(), "--out", again.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let files = common::files_under(&out);
    assert!(files.iter().any(|f| f.ends_with("teachers/aim/teacher.safetensors")));
    assert!(files.iter().any(|f| f.ends_with(".optim.bpk")), "Adam's state is compared too");
    for f in files.iter().filter(|f| !common::holds_timings(f)) {
        common::assert_same_file(f, &out, &again);
    }

    check_expert_report(&out);
    check_datasets(&out);
    let summary = read_json(&out.join("summary.json"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    check_teachers(&out, &summary, &html);
    check_students(&out, &summary, &html);
    check_boost(&out, &summary, &html);

    // Training again with a larger budget resumes from the checkpoint and extends its curve.
    let longer = edited_config(&dir, &small_config(), "total_env_steps = 1024", "total_env_steps = 1536");
    let o = tsl(&["train-expert", "--config", &longer, "--out", out_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("resuming"), "{}", stderr(&o));
    let meta = read_json(&out.join("expert/policy.json"));
    assert_eq!((meta["env_steps"].as_u64(), meta["history"].as_array().unwrap().len()), (Some(1536), 6));
}

/// The expert's evaluation contract (`expert.json`) and its figures.
fn check_expert_report(out: &Path) {
    let report = read_json(&out.join("expert.json"));
    assert_eq!(report["task"], "tennis");
    assert_eq!(report["robot"], "4r");
    assert_eq!(report["env_steps"], 1024);
    assert!(report["train_s"].as_f64().unwrap() > 0.0);
    assert!(report["env_steps_per_s"].as_f64().unwrap() > 0.0);
    // The paper's reward pays alpha every step the ball is up: every game earns some.
    assert!(report["mean_reward"].as_f64().unwrap() > 0.0);
    assert!(report["median_bounces"].as_f64().unwrap() >= 1.0);
    let (p50, p90) = (report["impact_error"]["p50"].as_f64().unwrap(), report["impact_error"]["p90"].as_f64().unwrap());
    assert!(0.0 <= p50 && p50 <= p90, "impact error {p50} {p90}");
    let targets = report["per_target"].as_array().unwrap();
    assert_eq!(targets.iter().map(|t| t["target"].as_f64().unwrap()).collect::<Vec<_>>(), [1.0, 1.3]);
    for t in targets {
        assert_eq!(t["games"], 4);
        for key in ["mean_bounces", "impact_mean", "impact_std"] {
            assert!(t[key].as_f64().is_some(), "per_target.{key}: {t}");
        }
    }
    assert_eq!(report["games"], 8);
    // The small config serves at the wall, so every game has at least its first impact.
    assert!(report["mean_bounces"].as_f64().unwrap() >= 1.0);
    for plot in ["expert_return", "expert_impacts", "expert_game"] {
        let svg = std::fs::read_to_string(out.join(format!("plots/{plot}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") || svg.contains("<svg"), "{plot}");
    }
}

/// The dataset: one segment per shot, as many shots in each impact-height bin; and the DART one.
fn check_datasets(out: &Path) {
    let data = read_json(&out.join("expert/4r_dataset.json"));
    let meta = &data["meta"];
    assert_eq!(
        (meta["task"].as_str(), meta["state_dim"].as_u64(), meta["action_dim"].as_u64()),
        (Some("tennis"), Some(9), Some(4))
    );
    let segments: Vec<u64> = meta["segments"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let labels: Vec<f64> = meta["segment_labels"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(segments.len(), labels.len());
    assert_eq!(data["states"].as_array().unwrap().len() as u64, 9 * segments.iter().sum::<u64>());
    let low = labels.iter().filter(|&&y| y < 1.2).count();
    assert!(low > 0 && 2 * low == labels.len(), "balanced over [0.9, 1.2) and [1.2, 1.5]: {labels:?}");
    let record = read_json(&out.join("records/expert.json"));
    assert_eq!(record["clean"]["kept_per_bin"].as_u64().unwrap() as usize, low);
    // The DART dataset: the same games count, played with actuator noise.
    let dart = read_json(&out.join("expert/4r_dart_dataset.json"));
    assert_eq!(dart["meta"]["state_dim"].as_u64(), Some(9));
    assert_eq!(record["dart"]["games"], record["clean"]["games"]);
    assert_ne!(dart["states"], data["states"], "the noise changed the games");
}

/// The teachers and the assistive games: the summary.json contract and the report's figures.
fn check_teachers(out: &Path, summary: &serde_json::Value, html: &str) {
    assert_eq!(summary["task"], "tennis");
    let t = &summary["timings_s"];
    for key in ["expert_training", "dataset", "eval"] {
        assert!(t[key].as_f64().unwrap() > 0.0, "timings_s.{key}");
    }
    assert!(summary["expert"]["mean_bounces"].as_f64().unwrap() >= 1.0, "the small config serves at the wall");
    for kind in ["paper", "aim"] {
        assert!(t["teacher"][kind].as_f64().unwrap() > 0.0, "timings_s.teacher.{kind}");
        let row = &summary["teachers"][kind];
        assert!(row["final_reconstruction_loss"].as_f64().unwrap() > 0.0, "{kind}");
        assert!(row["final_kl"].as_f64().unwrap().is_finite(), "{kind}");
        // Every player's row is there (what the agents do with them is checked on a real
        // teacher, in a_transferred_tennis_student_plays_and_its_boost_beats_scratch).
        for player in ["const", "tremor", "lookahead", "sweep", "jumps", "hold", "hands"] {
            assert!(row["mean_bounces"][player].as_f64().is_some(), "{kind} {player}");
            assert!(row["random_init_mean_bounces"][player].as_f64().is_some(), "{kind} {player}");
        }
        // The range is that of the z curve's mean impact heights.
        let heights: Vec<f64> =
            row["z_curve"].as_array().unwrap().iter().filter_map(|p| p["mean_impact"].as_f64()).collect();
        let spread = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - heights.iter().copied().fold(f64::INFINITY, f64::min);
        let range = row["z_impact_range_m"].as_f64().unwrap();
        assert!((range - spread).abs() < 1e-12, "{kind}: range {range}, the curve spans {spread}");
        let noise = row["noise_tolerance"].as_array().unwrap();
        assert_eq!(noise.len(), 2);
        assert_eq!(noise[0]["tip_noise_cm"].as_f64(), Some(0.0));
        // 0.5 rad/s on each joint moves a 1 m arm's tip by millimetres per 20 ms step.
        let tip = noise[1]["tip_noise_cm"].as_f64().unwrap();
        assert!(tip > 0.1 && tip < 3.0, "{kind}: tip noise {tip} cm");
        assert_eq!(row["z_curve"].as_array().unwrap().len(), 3);
    }
    for plot in ["teacher_loss_paper", "teacher_latent_aim", "assist_bounces", "assist_impact_vs_z", "assist_noise"] {
        assert!(out.join(format!("plots/{plot}.svg")).exists(), "{plot}");
        assert!(html.contains(&format!("plots/{plot}.svg")), "report.html shows {plot}");
    }
}

/// Every teacher's 3R student, distilled and playing the same games.
fn check_students(out: &Path, summary: &serde_json::Value, html: &str) {
    let t = &summary["timings_s"];
    assert!(t["transfer"]["aim/3r"].as_f64().unwrap() > 0.0);
    for kind in ["paper", "aim"] {
        let s = &summary["teachers"][kind]["students"]["3r"];
        for player in ["const", "tremor", "lookahead"] {
            let (m, r) = (s["mean_bounces"][player].as_f64().unwrap(), s["retention"][player].as_f64().unwrap());
            let teacher = summary["teachers"][kind]["mean_bounces"][player].as_f64().unwrap();
            assert!((r - m / teacher).abs() < 1e-12, "{kind} {player}: retention {r} = {m} / {teacher}");
            assert!(s["random_init_mean_bounces"][player].as_f64().is_some());
        }
        assert_eq!(s["max_joint_speed"].as_f64(), Some(10.0));
        assert_eq!(s["unreachable_pairs"].as_u64(), Some(0), "the ready pose and play stay within a 3R's reach");
        assert!(s["tip_distance"]["after_10"].as_f64().is_some(), "{kind}: tip_distance.after_10");
        let student = read_json(&out.join(format!("teachers/{kind}/students/3r/student.json")));
        assert_eq!((student["robot"].as_str(), student["links"].as_array().unwrap().len()), (Some("3r"), 3));
        // One round of pairs at the student's own replayed states: replayed before and after it.
        assert_eq!(s["own_state_rounds"].as_u64(), Some(1));
        let replays = read_json(&out.join(format!("records/transfer_{kind}_3r.json")))["replays"].clone();
        assert_eq!(replays.as_array().unwrap().len(), 2, "{replays}");
        assert!(s["replay_gap"].as_f64().is_some(), "{kind}: replay_gap");
    }
    assert!(html.contains("The TSL students") && html.contains("student aim/3r"), "report.html lists the students");
}

/// Boost (`[boost]` enabled, so `tsl run` did it): two seeds of each kind, their curves from
/// update 0 on the same serves, the summary's contract computed from them; a finished boost
/// resumes from its checkpoints and changes nothing.
fn check_boost(out: &Path, summary: &serde_json::Value, html: &str) {
    let out_s = out.to_str().unwrap();
    let b = &summary["boost"]["3r"];
    assert_eq!(b["seeds"].as_u64(), Some(2), "{b}");
    assert_eq!(b["budget_env_steps"].as_u64(), Some(1024));
    let boost = read_json(&out.join("records/boost_3r.json"));
    let runs = boost["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for (i, run) in runs.iter().enumerate() {
        let mode = if i % 2 == 0 { "boost" } else { "scratch" };
        assert_eq!(run["mode"].as_str(), Some(mode));
        let curve = run["curve"].as_array().unwrap();
        let updates: Vec<u64> = curve.iter().map(|p| p["updates"].as_u64().unwrap()).collect();
        assert_eq!(updates, [0, 2, 4], "{mode}: a point every 2 updates and at the end");
        // The boost run's calibration (8 steps of 8 games) counts in its env steps.
        let first = if mode == "boost" { 64 } else { 0 };
        assert_eq!(curve[0]["env_steps"].as_u64(), Some(first), "{mode}");
        let steps_to_10 = &b["steps_to_10"][mode][i / 2];
        let reached =
            curve.iter().find(|p| p["mean_bounces"].as_f64().unwrap() >= 10.0).map(|p| p["env_steps"].clone());
        assert_eq!(steps_to_10, &reached.unwrap_or(serde_json::Value::Null), "{mode} seed {}", i / 2);
        assert!(out.join(format!("boost/3r/{mode}-{}/policy.json", i / 2)).exists());
    }
    assert_eq!(runs[0]["seed"], runs[1]["seed"], "boost and scratch share each seed");
    assert_ne!(runs[0]["seed"], runs[2]["seed"]);
    let finals: Vec<f64> =
        [&runs[1], &runs[3]].iter().map(|r| r["curve"][2]["mean_bounces"].as_f64().unwrap()).collect();
    assert!((b["final_mean_bounces"]["scratch"].as_f64().unwrap() - (finals[0] + finals[1]) / 2.0).abs() < 1e-12);
    assert!(html.contains("Boost: PPO from the transferred students") && html.contains("plots/boost_curves.svg"));
    let o = tsl(&["boost", "--student", "3r", "--config", &small_config(), "--out", out_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read_json(&out.join("records/boost_3r.json"))["runs"][0]["curve"], runs[0]["curve"]);
    let teacher = read_json(&out.join("teachers/aim/teacher.json"));
    assert_eq!((teacher["task"].as_str(), teacher["latent_dim"].as_u64()), (Some("tennis"), Some(1)));
}

#[test]
fn tennis_refuses_wrong_inputs_in_one_line() {
    let dir = scratch("tennis-refuse");
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let cfg = small_config();

    // No expert yet: the evaluation names the file and the command to run.
    let err = stderr(&tsl(&["eval", "--expert", "--config", &cfg, "--out", out_s]));
    assert!(err.contains("policy.json") && err.contains("tsl train-expert"), "{err}");

    let o = tsl(&["train-expert", "--config", &cfg, "--out", out_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(out.join("expert/policy.json")).unwrap();

    // CoachGAN: the small config's barely trained expert never meets the ball after the line,
    // and says so in one line; its settings are checked; a task without it says so.
    let err = stderr(&tsl(&["coachgan", "--student", "3r", "--config", &cfg, "--out", out_s]));
    assert!(err.contains("[coachgan]: the expert made no bat contact after the ball crossed line_x = 1"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    let behind = edited_config(&dir, &cfg, "line_x = 1.0", "line_x = -1.0");
    let err = stderr(&tsl(&["coachgan", "--student", "3r", "--config", &behind, "--out", out_s]));
    assert!(err.contains("edited.toml") && err.contains("[coachgan]: line_x must be > 0"), "{err}");
    let circle = root().join("configs/circle-small.toml").to_string_lossy().into_owned();
    let err = stderr(&tsl(&["coachgan", "--student", "4r", "--config", &circle]));
    assert!(err.contains("circle-small.toml: field `task`: the circle task has no `tsl coachgan`"), "{err}");

    // A 3R teacher's config does not take the 4R expert.
    let three = edited_config(&dir, &cfg, "links = [0.25, 0.25, 0.25, 0.25]", "links = [0.4, 0.3, 0.3]");
    let o = tsl(&["eval", "--expert", "--config", &three, "--out", out_s]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("policy.json") && err.contains("`action_dim`"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    // Other training settings do not resume it either, and the checkpoint is left as it was.
    let other = edited_config(&dir, &cfg, "lr = 3e-4", "lr = 1e-3");
    let err = stderr(&tsl(&["train-expert", "--config", &other, "--out", out_s]));
    assert!(err.contains("policy.json") && err.contains("`label`") && err.contains("--restart"), "{err}");
    assert_eq!(std::fs::read(out.join("expert/policy.json")).unwrap(), before);

    refuses_config_mistakes_and_missing_inputs(&dir, &cfg, out_s);
}

/// Config mistakes name the file, the line and the key; missing inputs name the command that
/// makes them.
fn refuses_config_mistakes_and_missing_inputs(dir: &Path, cfg: &str, out_s: &str) {
    // Config mistakes name the file, the line and the key.
    let typo = edited_config(&dir, &cfg, "gravity = 9.81", "gravty = 9.81");
    let err = stderr(&tsl(&["train-expert", "--config", &typo, "--out", out_s]));
    assert!(err.contains("edited.toml:") && err.contains("gravty") && err.contains("tennis"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    let bad = edited_config(&dir, &cfg, "bat_restitution = 0.8", "bat_restitution = 1.8");
    let err = stderr(&tsl(&["train-expert", "--config", &bad, "--out", out_s]));
    assert!(err.contains("edited.toml") && err.contains("bat_restitution"), "{err}");
    let unknown = edited_config(&dir, &cfg, "task = \"tennis\"", "task = \"squash\"");
    let err = stderr(&tsl(&["train-expert", "--config", &unknown]));
    assert!(err.contains("edited.toml") && err.contains("`task`") && err.contains("squash"), "{err}");

    // Missing inputs name the command that makes them.
    let err = stderr(&tsl(&["train-teacher", "--config", &cfg, "--out", out_s]));
    assert!(err.contains("4r_dataset.json") && err.contains("tsl gen-expert"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    let err = stderr(&tsl(&["eval", "--config", &cfg, "--out", out_s]));
    assert!(err.contains("teacher.json") && err.contains("tsl train-teacher"), "{err}");
    let no_noise = edited_config(&dir, &cfg, "code_std = 0.1", "");
    let err = stderr(&tsl(&["train-teacher", "--config", &no_noise, "--out", out_s]));
    assert!(err.contains("edited.toml") && err.contains("[teachers.aim] `code_std`"), "{err}");

    // Boost needs an aim teacher, the expert's evaluation and the student's decoder.
    let paper = edited_config(&dir, &cfg, "teacher = \"aim\"", "teacher = \"paper\"");
    let err = stderr(&tsl(&["boost", "--student", "3r", "--config", &paper, "--out", out_s]));
    assert!(err.contains("edited.toml") && err.contains("[boost] `teacher`: `paper` is not an aim teacher"), "{err}");
    let err = stderr(&tsl(&["boost", "--student", "3r", "--config", &cfg, "--out", out_s]));
    assert!(err.contains("expert.json") && err.contains("tsl eval --expert"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");

    // A transfer needs its teacher, and a student the config names.
    let err = stderr(&tsl(&["transfer", "--student", "3r", "--config", &cfg, "--out", out_s]));
    assert!(err.contains("teacher.json") && err.contains("tsl train-teacher"), "{err}");
    let err = stderr(&tsl(&["transfer", "--student", "9r", "--config", &cfg, "--out", out_s]));
    assert!(err.contains("no student `9r`") && err.contains("3r"), "{err}");
    let slow = edited_config(&dir, &cfg, "max_joint_speed = 10.0", "max_joint_speed = -1.0");
    let err = stderr(&tsl(&["transfer", "--student", "3r", "--config", &slow, "--out", out_s]));
    assert!(err.contains("[students.3r] `max_joint_speed`"), "{err}");
    let wild = edited_config(&dir, &cfg, "rho = 0.95 }", "rho = 1.5 }");
    let err = stderr(&tsl(&["transfer", "--student", "3r", "--config", &wild, "--out", out_s]));
    assert!(err.contains("[pool] `walk`") && err.contains("rho 1.5"), "{err}");
    let more = edited_config(&dir, &cfg, "max_gap = 0.1", "max_gap = 0.1\ngames = 9");
    let err = stderr(&tsl(&["transfer", "--student", "3r", "--config", &more, "--out", out_s]));
    assert!(err.contains("[own_states] `games`: 9 replayed games, but [pool] plays only 4"), "{err}");

    // A command of another task is refused, naming the config and its task.
    let circle = root().join("configs/circle-small.toml");
    let err = stderr(&tsl(&["train-expert", "--config", circle.to_str().unwrap(), "--out", out_s]));
    assert!(err.contains("circle-small.toml: field `task`: the circle task has no `tsl train-expert`"), "{err}");
}
