//! What the end-to-end tests share: the binary, scratch folders and JSON reading.
#![allow(dead_code)] // each test binary uses its own part of these helpers

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tsl-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn tsl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tsl")).args(args).current_dir(root()).output().expect("the tsl binary runs")
}

/// A copy of the config `base` (in `dir`, named `edited.toml`) with `from` replaced by `to`.
pub fn edited_config(dir: &Path, base: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(base).unwrap();
    assert!(text.contains(from), "{base} has `{from}`");
    let path = dir.join("edited.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.to_string_lossy().into_owned()
}

/// `base` (a path under the repository, or an absolute one) with each `(from, to)` replaced
/// once, written as `dir/NAME`.
pub fn config_with(dir: &Path, base: &str, name: &str, edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(root().join(base)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{base} has `{from}`");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// Every file under `dir`, as paths relative to it, sorted.
pub fn files_under(dir: &Path) -> Vec<String> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                out.push(path.strip_prefix(root).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Copies every file under `from` to the same place under `to`.
pub fn copy_tree(from: &Path, to: &Path) {
    for file in files_under(from) {
        let target = to.join(&file);
        std::fs::create_dir_all(target.parent().unwrap()).unwrap();
        std::fs::copy(from.join(&file), target).unwrap();
    }
}

/// Files that hold wall-clock times by design: the stage records, the summary and report, and
/// the expert's report.
pub fn holds_timings(file: &str) -> bool {
    file.starts_with("records/") || ["summary.json", "report.html", "expert.json"].contains(&file)
}

/// Asserts that the files `file` of two runs of the same config and seed are the same bytes,
/// the PPO checkpoints' sidecars (`policy.json`, and an expert run's `last.json` and `best.json`)
/// with their training clock (`train_seconds`, each update's `seconds`) left out.
pub fn assert_same_file(file: &str, a: &Path, b: &Path) {
    let (x, y) = (std::fs::read(a.join(file)).unwrap(), std::fs::read(b.join(file)).unwrap());
    let sidecar = ["policy.json", "last.json", "best.json"].iter().any(|name| file.ends_with(name));
    if sidecar {
        let clockless = |bytes: &[u8]| {
            let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
            v.as_object_mut().unwrap().remove("train_seconds").expect("a training clock");
            for update in v["history"].as_array_mut().unwrap() {
                update.as_object_mut().unwrap().remove("seconds").expect("an update's clock");
            }
            v
        };
        assert_eq!(clockless(&x), clockless(&y), "{file} differs between runs beyond its clock");
    } else {
        assert!(x == y, "{file} differs between runs");
    }
}
