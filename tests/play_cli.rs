//! End-to-end tests of `tsl play` on the small configs: the script mode, a recording replayed
//! exactly, the UI driven under tmux (keys in, the screen read back), its refusals, and a
//! player's saved Tennis games counted by `tsl eval`.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use common::{read_json, root, scratch, stderr, tsl};

fn circle_config() -> String {
    root().join("configs/circle-small.toml").to_string_lossy().into_owned()
}

/// A Circle run with its teacher and the 4R student (the small config: about a second).
fn trained_circle(dir: &Path) -> String {
    let out = dir.join("run").to_string_lossy().into_owned();
    let cfg = circle_config();
    for stage in [&["gen-expert"][..], &["train-teacher"], &["transfer", "--student", "4r"]] {
        let mut args = stage.to_vec();
        args.extend(["--config", &cfg, "--out", &out]);
        let o = tsl(&args);
        assert!(o.status.success(), "{stage:?}: {}", stderr(&o));
    }
    out
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn a_script_drives_the_circle_scene_and_its_recording_replays_exactly() {
    let dir = scratch("play-script");
    let cfg = circle_config();
    let out_dir = dir.join("run").to_string_lossy().into_owned();
    let base = ["play", "--config", &cfg, "--out", &out_dir, "--agent", "4r", "--ghost", "teacher"];

    // Before the models exist: the error names the command that trains them.
    let o = tsl(&base);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("teacher.json") && err.contains("tsl train-teacher --config"), "{err}");

    trained_circle(&dir);
    let script = write(&dir, "moves.txt", "# steps z\n30 0.5 0\n20 0 -0.8\nreset\n15 -1 1\nswitch teacher\n10 0 0\n");
    let record = dir.join("session.jsonl").to_string_lossy().into_owned();
    let mut args = base.to_vec();
    args.extend(["--script", &script, "--record", &record]);
    let o = tsl(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("75 steps"), "{}", stderr(&o));
    let text = std::fs::read_to_string(&record).unwrap();
    let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 1 + 75 + 2, "the header, 75 steps, a reset and a switch");
    assert_eq!(lines[0]["agent"], "4r");
    assert_eq!(lines[0]["ghost"], true);
    assert!(!dir.join("session.jsonl.partial").exists());
    let q = |i: usize| lines[i]["state"]["circle"]["q"].as_array().unwrap().len();
    assert_eq!((q(1), q(77)), (4, 5), "the 4R in control, then the 5R teacher");
    assert_ne!(lines[1]["state"], lines[30]["state"], "z moves the arm");

    // The same seed and script give the same file; the replay reaches every recorded state.
    let again = dir.join("again.jsonl").to_string_lossy().into_owned();
    let mut args = base.to_vec();
    args.extend(["--script", &script, "--record", &again]);
    assert!(tsl(&args).status.success());
    assert_eq!(std::fs::read(&record).unwrap(), std::fs::read(&again).unwrap());
    let mut args = base.to_vec();
    args.extend(["--replay", &record]);
    let o = tsl(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("77 recorded states reproduced exactly"), "{}", stderr(&o));

    // One digit changed in a state: the replay stops there, naming the line.
    let mut edited: Vec<String> = text.lines().map(str::to_string).collect();
    let at = edited[40].find("\"q\":[").unwrap() + 5;
    let end = at + edited[40][at..].find(',').unwrap();
    edited[40].replace_range(at..end, "0.125");
    let broken = write(&dir, "broken.jsonl", &(edited.join("\n") + "\n"));
    let mut args = base.to_vec();
    args.extend(["--replay", &broken]);
    let o = tsl(&args);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("broken.jsonl: line 41: field `state`"), "{}", stderr(&o));

    // A recording of another start agent is refused before anything runs.
    let mut args = vec!["play", "--config", &cfg, "--out", &out_dir, "--agent", "teacher", "--ghost", "teacher"];
    args.extend(["--replay", &record]);
    let err = stderr(&tsl(&args));
    assert!(err.contains("line 1: field `agent`"), "{err}");
    // A script line that is not one.
    let bad = write(&dir, "bad.txt", "10 0.5\n");
    let mut args = base.to_vec();
    args.extend(["--script", &bad]);
    let err = stderr(&tsl(&args));
    assert!(err.contains("bad.txt: line 1: 1 codes after the step count; this scene's z has 2"), "{err}");
}

/// A tmux server of the test's own, with one 80x24 (or other) window running a command.
struct Tmux {
    socket: String,
    done: PathBuf,
}

impl Tmux {
    fn start(name: &str, size: (u16, u16), command: &str, done: PathBuf) -> Self {
        let socket = format!("tsl-test-{}-{name}", std::process::id());
        let _ = std::fs::remove_file(&done);
        let shell = format!(
            "{command} 2>{err}; echo $? > {done}; sleep 60",
            err = done.with_extension("err").display(),
            done = done.display()
        );
        let (w, h) = (size.0.to_string(), size.1.to_string());
        let status = Command::new("tmux")
            .args(["-L", &socket, "-f", "/dev/null", "new-session", "-d", "-x", &w, "-y", &h, &shell])
            .current_dir(root())
            .status()
            .expect("tmux runs (install it: apt-get install tmux)");
        assert!(status.success(), "tmux new-session");
        Self { socket, done }
    }

    fn keys(&self, keys: &[&str]) {
        let mut args = vec!["-L", &self.socket, "send-keys"];
        args.extend(keys);
        assert!(Command::new("tmux").args(&args).status().unwrap().success());
    }

    fn screen(&self) -> String {
        let o = Command::new("tmux").args(["-L", &self.socket, "capture-pane", "-p"]).output().unwrap();
        String::from_utf8_lossy(&o.stdout).into_owned()
    }

    /// The screen once it shows `text`.
    fn wait_for(&self, text: &str) -> String {
        let start = Instant::now();
        loop {
            let screen = self.screen();
            if screen.contains(text) {
                return screen;
            }
            assert!(start.elapsed() < Duration::from_secs(20), "the screen never showed {text:?}:\n{screen}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// The command's exit code and stderr once it has ended.
    fn exit(&self) -> (String, String) {
        let start = Instant::now();
        while !self.done.exists() || std::fs::read_to_string(&self.done).unwrap().is_empty() {
            assert!(start.elapsed() < Duration::from_secs(20), "the command never ended:\n{}", self.screen());
            std::thread::sleep(Duration::from_millis(100));
        }
        let err = std::fs::read_to_string(self.done.with_extension("err")).unwrap_or_default();
        (std::fs::read_to_string(&self.done).unwrap().trim().to_string(), err)
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = Command::new("tmux").args(["-L", &self.socket, "kill-server"]).status();
    }
}

/// The scene's canvas: the left 54 columns of the rows between the borders.
fn canvas(screen: &str) -> String {
    screen.lines().skip(1).take(21).map(|l| l.chars().take(54).collect::<String>()).collect::<Vec<_>>().join("\n")
}

#[test]
fn the_ui_under_a_terminal_moves_z_with_the_keys_and_restores_the_terminal() {
    let dir = scratch("play-ui");
    let out = trained_circle(&dir);
    let bin = env!("CARGO_BIN_EXE_tsl");
    let command = format!("{bin} play --config {} --out {out} --agent 4r --ghost teacher", circle_config());
    let ui = Tmux::start("ui", (80, 24), &command, dir.join("ui.done"));
    let first = ui.wait_for("frames/s");
    assert!(first.contains("Circle: 4r") && first.contains("z (+0.0, +0.0)"), "{first}");
    assert!(first.contains("to teacher") && first.contains("q quit"), "{first}");

    // Paused, the keys move z but not the arm.
    ui.keys(&["Space"]);
    let paused = ui.wait_for("PAUSED");
    ui.keys(&["Up", "Up", "Up", "Right", "d"]);
    let moved = ui.wait_for("z (+0.2, +0.3)");
    assert!(moved.contains("z +0.20 +0.30"), "{moved}");
    assert_eq!(canvas(&paused), canvas(&moved), "no step while paused");
    // Running again, the arm moves.
    ui.keys(&["Space"]);
    std::thread::sleep(Duration::from_millis(1500));
    let running = ui.screen();
    assert!(!running.contains("PAUSED"));
    assert_ne!(canvas(&moved), canvas(&running), "the arm moves under z:\n{running}");
    // Tab hands the arm to the next agent (the 4R's random twin).
    ui.keys(&["Tab"]);
    ui.wait_for("Circle: random-4r");

    ui.keys(&["q"]);
    let (code, err) = ui.exit();
    assert_eq!(code, "0", "{err}");
    assert!(err.contains("frames/s"), "{err}");
    let after = ui.screen();
    assert!(!after.contains("Circle:"), "the alternate screen is gone:\n{after}");

    // Ctrl-C quits too, and a terminal too small is refused in one line.
    let ui = Tmux::start("ctrl-c", (80, 24), &command, dir.join("ctrlc.done"));
    ui.wait_for("frames/s");
    ui.keys(&["C-c"]);
    assert_eq!(ui.exit().0, "0");
    let small = Tmux::start("small", (60, 20), &command, dir.join("small.done"));
    let (code, err) = small.exit();
    assert_eq!(code, "1");
    assert!(err.contains("the terminal is 60x20; `tsl play` needs at least 80x24"), "{err}");
}

#[test]
fn a_players_saved_tennis_games_are_counted_by_eval() {
    let dir = scratch("play-tennis");
    let cfg = root().join("configs/tennis-small.toml").to_string_lossy().into_owned();
    let out = dir.join("run").to_string_lossy().into_owned();
    let o = tsl(&["run", "--config", &cfg, "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let script = write(&dir, "hold.txt", "3000 0.3\n");
    let play = |agent: &str| {
        let o = tsl(&[
            "play", "--config", &cfg, "--out", &out, "--agent", agent, "--script", &script, "--games", "2", "--player",
            "scripted",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    assert!(play("3r").contains("games: 2 ended"));
    play("teacher");
    let saved = read_json(&Path::new(&out).join("people/scripted.json"));
    let games = saved["games"].as_array().unwrap();
    assert_eq!(games.len(), 4);
    assert_eq!((games[0]["agent"].as_str(), games[0]["driver"].as_str()), (Some("student aim/3r"), Some("script")));
    assert!(games.iter().all(|g| g["bounces"].as_u64().unwrap() as usize == g["impacts"].as_array().unwrap().len()));

    let o = tsl(&["eval", "--config", &cfg, "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = read_json(&Path::new(&out).join("summary.json"));
    let row = &summary["people"]["scripted"];
    assert_eq!(row["games"]["student aim/3r"], 2);
    assert_eq!(row["games"]["teacher aim"], 2);
    let mean = |g: &[serde_json::Value]| g.iter().map(|g| g["bounces"].as_f64().unwrap()).sum::<f64>() / 2.0;
    assert_eq!(row["mean_bounces"]["student aim/3r"].as_f64().unwrap(), mean(&games[..2]));
    assert_eq!(summary["teachers"]["aim"]["mean_bounces"]["person scripted"].as_f64().unwrap(), mean(&games[2..]));
    assert!(summary["teachers"]["aim"]["students"]["3r"]["mean_bounces"]["person scripted"].is_number());
    let fig = std::fs::read_to_string(Path::new(&out).join("plots/assist_bounces.svg")).unwrap();
    assert!(fig.contains("person scripted"), "Fig. 13 has the person's group");

    // A Tennis session replays bit for bit too: serves, ball and arm.
    let moves = write(&dir, "moves.txt", "300 0.3\nreset\n200 -0.5\nswitch teacher aim\n100 0\n");
    let record = dir.join("tennis.jsonl").to_string_lossy().into_owned();
    let base = ["play", "--config", &cfg, "--out", &out, "--agent", "3r"];
    let mut args = base.to_vec();
    args.extend(["--script", &moves, "--record", &record]);
    assert!(tsl(&args).status.success());
    let mut args = base.to_vec();
    args.extend(["--replay", &record]);
    let o = tsl(&args);
    assert!(stderr(&o).contains("602 recorded states reproduced exactly"), "{}", stderr(&o));

    // No names that are not one, and no person for a replay.
    let o = tsl(&["play", "--config", &cfg, "--out", &out, "--script", &script, "--games", "1", "--player", "a b"]);
    assert!(stderr(&o).contains("--player \"a b\": use letters, digits"), "{}", stderr(&o));
}
