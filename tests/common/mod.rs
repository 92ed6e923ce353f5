//! What the end-to-end tests share: the binary, scratch folders and JSON reading.
#![allow(dead_code)] // each test binary uses its own part of these helpers

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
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

/// Files that hold wall-clock times by design, or whose bytes Burn does not fix: the stage
/// records, the summary and report, the expert's report, and the PPO checkpoint's sidecar (its
/// training history, and the parameter ids Burn draws from the OS; drawing them from the seed
/// instead changes the order in which Burn's lazy parameters are initialised, and so the whole
/// training) and optimiser state (burnpack lays the tensors' data out in hash order).
pub fn holds_timings(file: &str) -> bool {
    file.starts_with("records/")
        || (file.starts_with("expert/policy.") && file.ends_with(".optim.bpk"))
        || ["summary.json", "report.html", "expert.json", "expert/policy.json"].contains(&file)
}
