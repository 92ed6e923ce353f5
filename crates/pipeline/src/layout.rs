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
}
