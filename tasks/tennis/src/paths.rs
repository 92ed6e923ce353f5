//! Where the Tennis run's own files go inside its folder, beside the files every run has.

use std::path::PathBuf;

use tsl_pipeline::layout::RunDir;

use crate::config::DatasetKind;

/// The Tennis files of a run folder.
pub trait TennisPaths {
    /// An expert dataset of the teacher robot: the clean one is `expert/{robot}_dataset.json`,
    /// the DART one `expert/{robot}_dart_dataset.json`.
    fn tennis_dataset(&self, robot: &str, kind: DatasetKind) -> PathBuf;
    /// A teacher VAE of one kind (`paper`, `aim`, ...).
    fn tennis_teacher(&self, kind: &str) -> PathBuf;
    /// A student of one teacher kind.
    fn tennis_student(&self, kind: &str, name: &str) -> PathBuf;
    /// The RL expert's policy checkpoint.
    fn expert_policy(&self) -> PathBuf;
    /// The RL expert's evaluation.
    fn expert_report(&self) -> PathBuf;
    /// A file of CoachGAN's (`tsl coachgan`): `isv.json` (the expert's contacts),
    /// `teacher_{generator,critic}.json`, `students/NAME/generator.json`.
    fn coachgan(&self, file: &str) -> PathBuf;
    /// The games people played with `tsl play --games N --player NAME`, one file each.
    fn people(&self) -> PathBuf;
    fn person(&self, name: &str) -> PathBuf;
}

impl TennisPaths for RunDir {
    fn tennis_dataset(&self, robot: &str, kind: DatasetKind) -> PathBuf {
        match kind {
            DatasetKind::Clean => self.dataset(robot),
            DatasetKind::Dart => self.root().join("expert").join(format!("{robot}_dart_dataset.json")),
        }
    }
    fn tennis_teacher(&self, kind: &str) -> PathBuf {
        self.root().join("teachers").join(kind).join("teacher.json")
    }
    fn tennis_student(&self, kind: &str, name: &str) -> PathBuf {
        self.root().join("teachers").join(kind).join("students").join(name).join("student.json")
    }
    fn expert_policy(&self) -> PathBuf {
        self.root().join("expert/policy.json")
    }
    fn expert_report(&self) -> PathBuf {
        self.root().join("expert.json")
    }
    fn coachgan(&self, file: &str) -> PathBuf {
        self.root().join("coachgan").join(file)
    }
    fn people(&self) -> PathBuf {
        self.root().join("people")
    }
    fn person(&self, name: &str) -> PathBuf {
        self.people().join(format!("{name}.json"))
    }
}
