//! Where a run's files go inside its output folder.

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
    /// The IK expert's dataset for a robot.
    pub fn dataset(&self, robot: &str) -> PathBuf {
        self.root.join("expert").join(format!("{robot}_dataset.json"))
    }
    /// A Tennis expert dataset of the teacher robot: the clean one is `expert/{robot}_dataset.json`,
    /// the DART one `expert/{robot}_dart_dataset.json`.
    pub fn tennis_dataset(&self, robot: &str, kind: crate::tennis_config::DatasetKind) -> PathBuf {
        match kind {
            crate::tennis_config::DatasetKind::Clean => self.dataset(robot),
            crate::tennis_config::DatasetKind::Dart => {
                self.root.join("expert").join(format!("{robot}_dart_dataset.json"))
            }
        }
    }
    /// A Tennis teacher VAE of one kind (`paper`, `aim`, ...).
    pub fn tennis_teacher(&self, kind: &str) -> PathBuf {
        self.root.join("teachers").join(kind).join("teacher.json")
    }
    /// A Tennis student of one teacher kind.
    pub fn tennis_student(&self, kind: &str, name: &str) -> PathBuf {
        self.root.join("teachers").join(kind).join("students").join(name).join("student.json")
    }
    /// The RL expert's policy checkpoint (Tennis).
    pub fn expert_policy(&self) -> PathBuf {
        self.root.join("expert/policy.json")
    }
    /// The RL expert's evaluation (Tennis).
    pub fn expert_report(&self) -> PathBuf {
        self.root.join("expert.json")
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
    /// A file of CoachGAN's (`tsl coachgan`): `isv.json` (the expert's contacts),
    /// `teacher_{generator,critic}.json`, `students/NAME/generator.json`.
    pub fn coachgan(&self, file: &str) -> PathBuf {
        self.root.join("coachgan").join(file)
    }
    /// The Tennis games people played with `tsl play --games N --player NAME`, one file each.
    pub fn people(&self) -> PathBuf {
        self.root.join("people")
    }
    pub fn person(&self, name: &str) -> PathBuf {
        self.people().join(format!("{name}.json"))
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
