//! Where a run's files go inside its output folder: the files every task writes (a task adds
//! its own with an extension trait of [`RunDir`]).

use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    pub fn new(root: &Path) -> Self {
        Self { root: root.to_path_buf() }
    }
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// The expert's dataset for a robot.
    pub fn dataset(&self, robot: &str) -> PathBuf {
        self.root.join("expert").join(format!("{robot}_dataset.json"))
    }
    pub fn teacher(&self) -> PathBuf {
        self.root.join("teacher/teacher.json")
    }
    pub fn student(&self, name: &str) -> PathBuf {
        self.root.join("students").join(name).join("student.json")
    }
    /// The student robot's own VAE, trained on its own expert data (no transfer).
    pub fn direct(&self, name: &str) -> PathBuf {
        self.root.join("direct").join(name).join("vae.json")
    }
    /// What a stage measured (timing, losses), read back by `eval` to write the summary.
    pub fn record(&self, stage: &str) -> PathBuf {
        self.root.join("records").join(format!("{stage}.json"))
    }
    pub fn plot(&self, name: &str) -> PathBuf {
        self.root.join("plots").join(format!("{name}.svg"))
    }
    pub fn summary(&self) -> PathBuf {
        self.root.join("summary.json")
    }
    pub fn report(&self) -> PathBuf {
        self.root.join("report.html")
    }
    /// The films of recorded `tsl play` sessions, which report.html plays back.
    pub fn replays(&self) -> PathBuf {
        self.root.join("replays")
    }

    /// Each film in [`replays`](Self::replays) by name, in name order, as JSON text. A file that
    /// is not a film is named in a warning and left out: the report is written without it.
    pub fn films(&self) -> Vec<(String, String)> {
        let Ok(entries) = std::fs::read_dir(self.replays()) else { return Vec::new() };
        let mut paths: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect();
        paths.sort();
        paths
            .into_iter()
            .filter_map(|path| {
                let text = std::fs::read_to_string(&path).map_err(|e| e.to_string());
                let film = text.and_then(|t| {
                    let value: serde_json::Value = serde_json::from_str(&t).map_err(|e| e.to_string())?;
                    match value.get("tsl_film") {
                        Some(_) => Ok(t),
                        None => Err("field `tsl_film`: missing, so it is not a film of `tsl play`".into()),
                    }
                });
                match film {
                    Ok(text) => Some((path.file_stem()?.to_string_lossy().into_owned(), text)),
                    Err(e) => {
                        eprintln!("warning: {}: {e}; the report leaves it out", path.display());
                        None
                    }
                }
            })
            .collect()
    }
}
