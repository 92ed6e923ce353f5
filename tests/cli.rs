//! End-to-end tests of the `tsl` binary on the small Circle config.

mod common;

use common::{edited_config, read_json, root, scratch, stderr, tsl};

fn small_config() -> String {
    root().join("configs/circle-small.toml").to_string_lossy().into_owned()
}

#[test]
fn run_writes_the_contract_and_is_reproducible() {
    let dir = scratch("run");
    let (a, b) = (dir.join("a"), dir.join("b"));
    for out in [&a, &b] {
        let o = tsl(&["run", "--config", &small_config(), "--out", out.to_str().unwrap(), "--seed", "3"]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let summary = read_json(&a.join("summary.json"));
    assert_eq!(summary["task"], "circle");
    assert_eq!(summary["seed"], 3);
    for key in ["expert", "teacher", "eval"] {
        assert!(summary["timings_s"][key].as_f64().unwrap() > 0.0, "timings_s.{key}");
    }
    assert!(summary["timings_s"]["transfer"]["4r"].as_f64().is_some());
    assert!(summary["teacher"]["final_reconstruction_loss"].as_f64().unwrap().is_finite());
    let s = &summary["students"]["4r"];
    for key in ["distance_ratio", "random_init_distance_ratio", "direct_vae_distance_ratio"] {
        // Distances of different arms are never all zero, and percentiles rise.
        let q: Vec<f64> = ["p50", "p90", "p99", "max"].iter().map(|p| s[key][p].as_f64().unwrap()).collect();
        assert!(q[0] > 0.0 && q.windows(2).all(|w| w[0] <= w[1]) && q[3].is_finite(), "{key}: {q:?}");
    }
    assert!(s["direct_vae_train_s"].as_f64().unwrap() > 0.0);
    assert!(s["mean_travel_ratio"].as_f64().unwrap() > 0.0);
    // Even a tiny transfer beats an untrained decoder by far.
    assert!(
        s["distance_ratio"]["p50"].as_f64().unwrap() < 0.5 * s["random_init_distance_ratio"]["p50"].as_f64().unwrap()
    );

    // Steering for seconds: the contract, and the steering phase beats an untrained decoder too.
    let st = &s["steering"];
    assert_eq!((st["steps"].as_u64(), st["samples"].as_u64()), (Some(30), Some(100)));
    let share = st["in_region_share"].as_f64().unwrap();
    assert!(share > 0.0 && share <= 1.0, "in-region share {share}");
    let p50 = st["distance_ratio_final"]["p50"].as_f64().unwrap();
    assert!(p50 > 0.0 && p50 < 0.5 * st["random_init_distance_ratio_final"]["p50"].as_f64().unwrap(), "{st}");
    assert!(st["in_region_distance_ratio_final"]["p99"].as_f64().is_some());
    for arm in ["teacher", "student"] {
        let n = st["null_space_share"][arm].as_f64().unwrap();
        assert!(n > 0.0 && n < 1.0, "null-space share of the {arm}: {n}");
    }
    assert_eq!(st["in_region_by_step"]["p50"].as_array().unwrap().len(), 30);
    let record = read_json(&a.join("records/transfer_4r.json"));
    assert_eq!(record["steering_phase"], serde_json::json!([20, 5]));
    assert_eq!(record["loss"].as_array().unwrap().len(), 60 + 20, "both phases' steps are recorded");

    let html = std::fs::read_to_string(a.join("report.html")).unwrap();
    for plot in
        ["teacher_loss", "teacher_latent", "tsl_loss_4r", "distance_4r", "baselines_4r", "arms_4r", "steering_4r"]
    {
        let svg = a.join(format!("plots/{plot}.svg"));
        assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"), "{}", svg.display());
        assert!(html.contains(&format!("plots/{plot}.svg")), "report shows {plot}");
    }
    // Same seed, same device: the same accuracy numbers (timings aside).
    let mut other = read_json(&b.join("summary.json"));
    let mut students = summary["students"].clone();
    for s in [&mut students, &mut other["students"]] {
        s["4r"].as_object_mut().unwrap().remove("direct_vae_train_s");
    }
    assert_eq!(students, other["students"]);
    assert_eq!(summary["teacher"], other["teacher"]);
    // Every model, sidecar, dataset and figure is byte for byte the same; only the files that
    // hold wall-clock times (records, the summary, the report) differ.
    let files = common::files_under(&a);
    assert!(files.iter().any(|f| f.ends_with("students/4r/student.safetensors")));
    for f in files.iter().filter(|f| !common::holds_timings(f)) {
        common::assert_same_file(f, &a, &b);
    }
}

/// The children of process `parent` (from each process's `/proc/PID/stat`).
fn children_of(parent: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else { continue };
        // Field 4 (the parent), counted from after the command name in parentheses.
        let ppid = stat.rfind(')').and_then(|i| stat[i + 2..].split_whitespace().nth(1)?.parse::<u32>().ok());
        if ppid == Some(parent) {
            out.push(pid);
        }
    }
    out
}

/// Whether process `pid` still runs (not gone, not a zombie waiting to be reaped).
fn running(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .is_ok_and(|stat| stat.rfind(')').is_some_and(|i| !stat[i + 2..].starts_with('Z')))
}

#[test]
fn students_trained_side_by_side_match_those_trained_alone_and_end_with_their_run() {
    // `tsl run` trains the students at once, each in a child `tsl transfer`: each must come out
    // as `tsl transfer` makes it alone, byte for byte, and none may train on after its run is
    // killed.
    let dir = scratch("side-by-side");
    let base = std::fs::read_to_string(small_config()).unwrap();
    let long_transfer = "[transfer]                  # the TSL (Eq. 5-10, 12)\nsteps = 60\n";
    assert!(base.contains(long_transfer));
    let text = base.replacen(long_transfer, &long_transfer.replace("60", "300"), 1).replacen(
        "[students.4r]",
        "[students.3r]\nlinks = [0.4, 0.35, 0.25]\n\n[students.4r]",
        1,
    );
    let cfg = dir.join("two-students.toml");
    std::fs::write(&cfg, text).unwrap();
    let cfg = cfg.to_str().unwrap();
    let (both, alone) = (dir.join("both"), dir.join("alone"));
    let both_s = both.to_str().unwrap();

    let mut run = std::process::Command::new(env!("CARGO_BIN_EXE_tsl"))
        .args(["run", "--config", cfg, "--out", both_s, "--jobs", "2"])
        .current_dir(root())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let students = loop {
        let children = children_of(run.id());
        if children.len() == 2 {
            break children;
        }
        assert!(start.elapsed().as_secs() < 120 && run.try_wait().unwrap().is_none(), "no two students started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    run.kill().unwrap();
    run.wait().unwrap();
    assert!(!both.join("students/3r/student.safetensors").exists(), "killed before the students ended");
    let start = std::time::Instant::now();
    while students.iter().any(|&pid| running(pid)) {
        assert!(start.elapsed().as_secs() < 10, "a student trains on after its run was killed");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }

    let o = tsl(&["run", "--config", cfg, "--out", both_s, "--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("[3r] transfer 3r: final TSL loss"), "the students' lines are relayed");
    for args in [
        ["gen-expert", "", ""],
        ["train-teacher", "", ""],
        ["transfer", "--student", "3r"],
        ["transfer", "--student", "4r"],
    ] {
        let mut full: Vec<&str> = args.iter().copied().filter(|a| !a.is_empty()).collect();
        full.extend(["--config", cfg, "--out", alone.to_str().unwrap()]);
        let o = tsl(&full);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    for name in ["3r", "4r"] {
        common::assert_same_file(&format!("students/{name}/student.safetensors"), &both, &alone);
    }
    assert!(!both.join(".tsl.lock").exists());
}

#[test]
fn stages_run_one_by_one_and_refuse_wrong_inputs() {
    let dir = scratch("stages");
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let cfg = small_config();

    let o = tsl(&["transfer", "--student", "4r", "--config", &cfg, "--out", out_s]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("teacher.json") && err.contains("train-teacher"), "{err}");

    for args in [
        vec!["gen-expert"],
        vec!["train-teacher"],
        vec!["transfer", "--student", "4r"],
        vec!["eval", "--student", "4r"],
    ] {
        let mut full = args.clone();
        full.extend(["--config", &cfg, "--out", out_s]);
        let o = tsl(&full);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    let summary_before = std::fs::read(out.join("summary.json")).unwrap();
    assert!(!out.join("direct").exists(), "eval alone does not train the direct VAE");

    // An unknown student name is named.
    let o = tsl(&["transfer", "--student", "7r", "--config", &cfg, "--out", out_s]);
    assert!(stderr(&o).contains("no student `7r`"), "{}", stderr(&o));

    // The 4r student's checkpoint no longer fits a config whose 4r has other links.
    let edited =
        edited_config(&dir, &small_config(), "links = [0.25, 0.25, 0.25, 0.25]", "links = [0.4, 0.2, 0.2, 0.2]");
    let o = tsl(&["eval", "--config", &edited, "--out", out_s]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("student.json") && err.contains("`links`"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    // ... and the failed evaluation left the earlier summary as it was.
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), summary_before);
}

#[test]
fn config_errors_name_the_file_and_the_key() {
    let dir = scratch("config");
    let unknown = edited_config(&dir, &small_config(), "horizon = 3", "horizon = 3\nhorizn = 2");
    let o = tsl(&["gen-expert", "--config", &unknown, "--out", dir.join("x").to_str().unwrap()]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("edited.toml") && err.contains("horizn"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");

    let ill_typed = edited_config(&dir, &small_config(), "alpha_task = 10.0", "alpha_task = \"ten\"");
    let err = stderr(&tsl(&["gen-expert", "--config", &ill_typed]));
    assert!(err.contains("edited.toml") && err.contains("transfer.alpha_task"), "{err}");

    let bad_value = edited_config(&dir, &small_config(), "inner_radius = 0.5", "inner_radius = 0.9");
    let err = stderr(&tsl(&["gen-expert", "--config", &bad_value]));
    assert!(err.contains("edited.toml") && err.contains("inner_radius"), "{err}");

    // The analytic gradient is the Tennis loss's: a Circle config that asks for it is refused.
    let analytic = edited_config(&dir, &small_config(), "horizon = 3", "horizon = 3\ngradient = \"analytic\"");
    let err = stderr(&tsl(&["gen-expert", "--config", &analytic]));
    assert!(err.contains("edited.toml") && err.contains("gradient"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");

    let err = stderr(&tsl(&["gen-expert", "--config", "/nonexistent/c.toml"]));
    assert!(err.contains("/nonexistent/c.toml"), "{err}");

    let err = stderr(&tsl(&["run", "--config", &small_config(), "--device", "tpu"]));
    assert!(err.contains("tpu") && err.contains("ndarray"), "{err}");
}

/// A GPU backend this build was made without: one line naming the cargo feature that brings it,
/// no panic, for a training run and for the bench; the expert made before the device was needed
/// stays.
#[test]
fn a_device_outside_the_build_names_its_feature() {
    let dir = scratch("device-feature");
    let absent: Vec<&str> = [("wgpu", cfg!(feature = "wgpu")), ("cuda", cfg!(feature = "cuda"))]
        .iter()
        .filter(|k| !k.1)
        .map(|k| k.0)
        .collect();
    assert!(!absent.is_empty());
    for kind in absent {
        let out = dir.join(kind);
        let run = tsl(&["run", "--config", &small_config(), "--device", kind, "--out", out.to_str().unwrap()]);
        let bench = tsl(&["bench", "--device", kind, "--steps", "1"]);
        for o in [run, bench] {
            let err = stderr(&o);
            assert!(!o.status.success(), "{err}");
            assert!(!err.contains("panicked"), "{err}");
            assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
            assert!(err.contains(&format!("--features {kind}")), "{err}");
        }
        assert!(out.join("expert/5r_dataset.json").is_file());
    }
}

/// The start time of process `pid` as the lock file records it (field 22 of /proc/PID/stat).
fn start_time(pid: u32) -> String {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    stat[stat.rfind(')').unwrap() + 2..].split_whitespace().nth(19).unwrap().to_string()
}

#[test]
fn one_writer_per_run_folder() {
    let dir = scratch("lock");
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let cfg = small_config();
    // Two runs started together on one folder: one of them is told the folder is busy.
    let spawn = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_tsl"))
            .args(["run", "--config", &cfg, "--out", out_s])
            .current_dir(root())
            .stderr(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let outputs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
    let busy: Vec<&std::process::Output> =
        outputs.iter().filter(|o| String::from_utf8_lossy(&o.stderr).contains("the folder is busy")).collect();
    // The run takes seconds and the lock is the first thing each takes, so they overlap.
    assert_eq!((outputs.iter().filter(|o| o.status.success()).count(), busy.len()), (1, 1));
    let err = String::from_utf8_lossy(&busy[0].stderr).into_owned();
    assert!(err.contains("runs `tsl run --config"), "names the holder's command: {err}");
    assert!(!out.join(".tsl.lock").exists(), "the lock goes with its holder");

    // A lock held by a live process names it; reading commands still work; a dead holder's
    // lock is taken over.
    let mut holder = std::process::Command::new("sleep").arg("30").spawn().unwrap();
    let lock = out.join(".tsl.lock");
    std::fs::write(&lock, format!("{} {} transfer --student 4r", holder.id(), start_time(holder.id()))).unwrap();
    let o = tsl(&["eval", "--config", &cfg, "--out", out_s]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(
        err.contains(".tsl.lock") && err.contains(&format!("process {} runs `tsl transfer --student 4r`", holder.id())),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    let script = dir.join("z.txt");
    std::fs::write(&script, "5 0.1 0.2\n").unwrap();
    let o = tsl(&["play", "--config", &cfg, "--out", out_s, "--agent", "4r", "--script", script.to_str().unwrap()]);
    assert!(o.status.success(), "play only reads: {}", stderr(&o));
    holder.kill().unwrap();
    holder.wait().unwrap();
    let o = tsl(&["eval", "--config", &cfg, "--out", out_s]);
    assert!(o.status.success(), "the dead holder's lock is taken over: {}", stderr(&o));
    assert!(!lock.exists());
}

#[test]
fn help_lists_by_task_the_commands_only_some_tasks_have_and_another_task_refuses_them() {
    let o = tsl(&["--help"]);
    let out = String::from_utf8_lossy(&o.stdout);
    for command in ["train-expert", "eval --expert", "coachgan", "boost", "play --player"] {
        assert!(out.lines().any(|l| l.trim() == format!("tsl {command}: tennis")), "{command}: {out}");
    }
    let err = stderr(&tsl(&["boost", "--student", "4r", "--config", "configs/circle-small.toml"]));
    assert!(err.contains("circle-small.toml: field `task`: the circle task has no `tsl boost`"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
}
