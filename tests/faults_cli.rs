//! Crash safety tried on real processes: a long stage is killed part way (SIGKILL, then SIGINT),
//! the same command is run again, and it completes with the files an uninterrupted run writes
//! and no temporaries left behind.

mod common;

use std::path::Path;
use std::process::{Command, ExitStatus};
use std::time::{Duration, Instant};

use common::{config_with as config, files_under, read_json, root, scratch, stderr, tsl};

/// Runs `tsl args` and returns how long it took.
fn timed(args: &[&str]) -> Duration {
    let start = Instant::now();
    let o = tsl(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    start.elapsed()
}

/// Starts `tsl args`, sends `signal` after `delay`, and returns how the process ended.
fn killed(args: &[&str], delay: Duration, signal: &str) -> ExitStatus {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tsl"))
        .args(args)
        .current_dir(root())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(delay);
    let sent = Command::new("kill").args(["-s", signal, &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    child.wait().unwrap()
}

/// Kills `command` at a quarter of `reference` (SIGKILL), runs it again and kills that at a
/// quarter too (SIGINT), then runs it to the end; asserts that both kills landed mid-run and that
/// no temporary is left.
fn interrupt_then_finish(command: &[&str], out: &str, reference: Duration) {
    let mut args = command.to_vec();
    args.extend(["--out", out]);
    for (share, signal) in [(0.25, "KILL"), (0.25, "INT")] {
        let status = killed(&args, reference.mul_f64(share), signal);
        assert!(!status.success(), "{command:?} finished before SIG{signal} at {share} of {reference:?}");
    }
    let o = tsl(&args);
    assert!(o.status.success(), "{command:?} after the kills: {}", stderr(&o));
    let left: Vec<String> = files_under(Path::new(out)).into_iter().filter(|f| f.ends_with(".tmp")).collect();
    assert!(left.is_empty(), "temporaries left: {left:?}");
    assert!(!Path::new(out).join(".tsl.lock").exists());
}

#[test]
fn killed_circle_stages_rerun_to_the_uninterrupted_result() {
    let dir = scratch("faults-circle");
    // Stages long enough (a few seconds) to be killed part way.
    let cfg = config(
        &dir,
        "configs/circle-small.toml",
        "long.toml",
        &[("epochs = 30", "epochs = 150"), ("steps = 60", "steps = 600")],
    );
    let (a, b) = (dir.join("a"), dir.join("b"));
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    let stages: [&[&str]; 2] = [&["train-teacher"], &["transfer", "--student", "4r"]];
    for out in [a_s, b_s] {
        assert!(tsl(&["gen-expert", "--config", &cfg, "--out", out]).status.success());
    }
    for stage in stages {
        let mut command = stage.to_vec();
        command.extend(["--config", &cfg]);
        let mut reference = command.clone();
        reference.extend(["--out", a_s]);
        let time = timed(&reference);
        interrupt_then_finish(&command, b_s, time);
    }
    // Teacher and student are those of the run that was never killed, bit for bit.
    for f in [
        "teacher/teacher.json",
        "teacher/teacher.safetensors",
        "students/4r/student.json",
        "students/4r/student.safetensors",
    ] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f}");
    }
}

#[test]
fn a_killed_expert_training_resumes_to_its_total() {
    let dir = scratch("faults-ppo");
    let cfg = config(
        &dir,
        "configs/tennis-small.toml",
        "long.toml",
        &[("total_env_steps = 1024", "total_env_steps = 24576")],
    );
    let a = dir.join("a");
    let time = timed(&["train-expert", "--config", &cfg, "--out", a.to_str().unwrap()]);
    let b = dir.join("b");
    interrupt_then_finish(&["train-expert", "--config", &cfg], b.to_str().unwrap(), time);
    // The resumed run reaches the same total. Its numbers are not the uninterrupted run's: the
    // checkpoint holds the policy, Adam and the normalisers, not the games in play, so the resumed
    // rollouts start from fresh serves.
    let (ra, rb) = (read_json(&a.join("expert/policy.json")), read_json(&b.join("expert/policy.json")));
    assert_eq!(ra["env_steps"], 24576);
    assert_eq!(rb["env_steps"], ra["env_steps"]);
    assert_eq!(rb["updates"], ra["updates"]);
}

/// A tmpfs mounted for one test, unmounted when dropped (also when the test fails).
struct Tmpfs(std::path::PathBuf);

impl Tmpfs {
    /// Mounts a tmpfs at `dir`; `None` (the reason printed) where mounting is not allowed.
    fn mount(dir: &Path) -> Option<Self> {
        std::fs::create_dir_all(dir).unwrap();
        let o = Command::new("mount").args(["-t", "tmpfs", "-o", "size=64m", "tmpfs"]).arg(dir).output();
        match o {
            Ok(o) if o.status.success() => Some(Self(dir.to_path_buf())),
            Ok(o) => {
                eprintln!("skipped: cannot mount a tmpfs (run as root): {}", String::from_utf8_lossy(&o.stderr).trim());
                None
            }
            Err(e) => {
                eprintln!("skipped: no `mount` command: {e}");
                None
            }
        }
    }

    /// Shrinks the tmpfs to what it holds plus `free_kib`.
    fn leave_free(&self, free_kib: u64) {
        let df = Command::new("df").args(["--output=used", "-k"]).arg(&self.0).output().unwrap();
        let used: u64 = String::from_utf8_lossy(&df.stdout).lines().nth(1).unwrap().trim().parse().unwrap();
        let size = format!("remount,size={}k", used + free_kib);
        assert!(Command::new("mount").args(["-o", &size]).arg(&self.0).status().unwrap().success());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// A full disk stops a stage with a one-line error naming the file and leaves the previous run's
/// artefacts as they were, with no temporary behind.
#[test]
fn a_full_disk_stops_a_stage_and_leaves_the_previous_files_whole() {
    let dir = scratch("faults-disk");
    let cfg = "configs/circle-small.toml";
    let done = dir.join("done");
    for stage in ["gen-expert", "train-teacher"] {
        let o = tsl(&[stage, "--config", cfg, "--out", done.to_str().unwrap()]);
        assert!(o.status.success(), "{stage}: {}", stderr(&o));
    }
    let Some(disk) = Tmpfs::mount(&dir.join("disk")) else { return };
    let out = disk.0.join("run");
    assert!(Command::new("cp").arg("-r").arg(&done).arg(&out).status().unwrap().success());
    let before: Vec<(String, Vec<u8>)> =
        files_under(&out).into_iter().map(|f| (f.clone(), std::fs::read(out.join(&f)).unwrap())).collect();
    let weights = std::fs::metadata(out.join("teacher/teacher.safetensors")).unwrap().len();
    // Room for the lock and the small files, not for a second copy of the teacher's weights.
    let free_kib = 12;
    assert!(weights > 2 * 1024 * free_kib, "the weights ({weights} B) would fit");
    disk.leave_free(free_kib);
    let o = tsl(&["train-teacher", "--config", cfg, "--out", out.to_str().unwrap()]);
    let error = stderr(&o);
    assert!(!o.status.success(), "train-teacher wrote {weights} B into {free_kib} KiB");
    assert_eq!(error.matches("No space left on device").count(), 1, "said once: {error}");
    assert!(error.contains(&out.display().to_string()), "the error names no file: {error}");
    assert_eq!(error.trim().lines().count(), 1, "{error}");
    let after: Vec<(String, Vec<u8>)> =
        files_under(&out).into_iter().map(|f| (f.clone(), std::fs::read(out.join(&f)).unwrap())).collect();
    let names = |files: &[(String, Vec<u8>)]| files.iter().map(|(f, _)| f.clone()).collect::<Vec<_>>();
    assert_eq!(names(&after), names(&before), "files added or lost (temporaries, the lock)");
    for ((name, a), (_, b)) in before.iter().zip(&after) {
        assert!(a == b, "{name} changed");
    }
}
