//! The TOML run configuration: every setting of a run, with unknown or ill-typed keys refused
//! in one line that names the file and the key.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use tsl_envs::{Arm, CircleExpert, CircleTask};
use tsl_models::{DeviceKind, VaeTrainingConfig};
use tsl_transfer::{PoolConfig, TransferConfig};

use crate::tennis_config::TennisRun;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// "circle" (a Tennis run has its own config, [`TennisRun`]).
    pub task: String,
    pub seed: u64,
    #[serde(default)]
    pub device: DeviceKind,
    /// Default output folder of the run.
    pub out: PathBuf,
    pub circle: CircleTask,
    pub teacher: TeacherRobot,
    pub expert: CircleExpert,
    pub teacher_training: VaeTrainingConfig,
    pub transfer: TransferConfig,
    pub pool: PoolConfig,
    pub eval: EvalConfig,
    /// Students by name: `[students.4r] links = [...]`.
    pub students: BTreeMap<String, RobotConfig>,
    #[serde(default)]
    pub direct: DirectConfig,
}

/// A robot body: link lengths and the posture its IK keeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    pub links: Vec<f64>,
    /// Rest angle of the non-base joints; absent: the bend that reaches the task's middle radius.
    #[serde(default)]
    pub posture_bend: Option<f64>,
    #[serde(default = "default_posture_gain")]
    pub posture_gain: f64,
}

fn default_posture_gain() -> f64 {
    1.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeacherRobot {
    pub robot: String,
    pub links: Vec<f64>,
    #[serde(default)]
    pub posture_bend: Option<f64>,
    #[serde(default = "default_posture_gain")]
    pub posture_gain: f64,
}

impl TeacherRobot {
    pub fn body(&self) -> RobotConfig {
        RobotConfig { links: self.links.clone(), posture_bend: self.posture_bend, posture_gain: self.posture_gain }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalConfig {
    pub samples: usize,
    /// Successive actions with the same z (10 in the paper).
    pub steps: usize,
    /// Drawn teacher/student pairs in the figure.
    pub examples: usize,
}

/// The "no transfer" comparison: the student's own VAE trained on its own IK expert data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectConfig {
    pub enabled: bool,
}

impl Default for DirectConfig {
    fn default() -> Self {
        Self { enabled: true }
    }
}

/// What every task's run config offers the stages.
pub trait RunSettings: Serialize + DeserializeOwned {
    /// Checks what types cannot; the message names the table and field.
    fn validate(&self) -> Result<()>;
    /// The keys every run config starts with.
    fn header(&self) -> RunHeader<'_>;
}

/// The run-wide keys of a config: output folder, seed and backend.
pub struct RunHeader<'a> {
    pub out: &'a Path,
    pub seed: u64,
    pub device: DeviceKind,
}

/// A parsed config with where it came from and its fingerprint.
#[derive(Debug, Clone)]
pub struct Loaded<T> {
    pub config: T,
    pub path: PathBuf,
    /// Hash of the parsed config (so comments and formatting do not change it).
    pub hash: String,
}

/// A Circle run's config.
pub type LoadedConfig = Loaded<Config>;

impl<T: RunSettings> Loaded<T> {
    pub fn load(path: &Path) -> Result<Self> {
        Self::parse(&read_config(path)?, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let config: T = parse_toml(text, path)?;
        config.validate().map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let hash = tsl_artifacts::content_hash(serde_json::to_string(&config)?.as_bytes());
        Ok(Self { config, path: path.to_path_buf(), hash })
    }
}

fn read_config(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("{}: cannot read the config", path.display()))
}

/// A config of any task, told apart by its `task` key.
#[derive(Debug, Clone)]
pub enum AnyConfig {
    Circle(LoadedConfig),
    Tennis(Loaded<TennisRun>),
}

impl AnyConfig {
    pub fn load(path: &Path) -> Result<Self> {
        let text = read_config(path)?;
        #[derive(Deserialize)]
        struct TaskOnly {
            task: String,
        }
        // Only the `task` key is read here; the full parse below reports every other problem.
        let task = toml::from_str::<TaskOnly>(&text).map(|t| t.task).unwrap_or_default();
        match task.as_str() {
            "tennis" => Ok(Self::Tennis(Loaded::parse(&text, path)?)),
            "circle" | "" => Ok(Self::Circle(Loaded::parse(&text, path)?)),
            other => {
                bail!("{}: field `task`: unknown task `{other}` (this build knows circle, tennis)", path.display())
            }
        }
    }
}

/// Deserialises with the key path in the error: `file:line: key.path: message`.
fn parse_toml<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T> {
    let line_of =
        |span: Option<std::ops::Range<usize>>| span.map(|s| text[..s.start.min(text.len())].lines().count().max(1));
    let deserializer = toml::Deserializer::parse(text).map_err(|e| {
        let line = line_of(e.span()).map(|l| format!(":{l}")).unwrap_or_default();
        anyhow::anyhow!("{}{line}: {}", path.display(), e.message().trim())
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        let line = line_of(inner.span()).map(|l| format!(":{l}")).unwrap_or_default();
        let key = if key == "." { String::new() } else { format!(" `{key}`:") };
        anyhow::anyhow!("{}{line}:{key} {}", path.display(), inner.message().trim())
    })
}

impl RunSettings for Config {
    fn validate(&self) -> Result<()> {
        if self.task != "circle" {
            bail!("field `task`: `{}` is not a Circle config (expected task = \"circle\")", self.task);
        }
        self.circle.validate().map_err(|e| anyhow::anyhow!("[circle]: {e}"))?;
        self.expert.validate().map_err(|e| anyhow::anyhow!("[expert]: {e}"))?;
        self.transfer.validate().map_err(|e| anyhow::anyhow!("[transfer]: {e}"))?;
        if self.students.is_empty() {
            bail!("[students]: name at least one student, e.g. [students.4r] links = [0.25, 0.25, 0.25, 0.25]");
        }
        if self.teacher_training.latent_dim == 0 || self.teacher_training.epochs == 0 {
            bail!("[teacher_training]: latent_dim and epochs must be at least 1");
        }
        if self.eval.samples == 0 || self.eval.steps == 0 {
            bail!("[eval]: samples and steps must be at least 1");
        }
        if self.pool.size == 0 {
            bail!("[pool]: size must be at least 1");
        }
        self.teacher_arm()?;
        for name in self.students.keys() {
            self.student_arm(name)?;
        }
        Ok(())
    }

    fn header(&self) -> RunHeader<'_> {
        RunHeader { out: &self.out, seed: self.seed, device: self.device }
    }
}

impl Config {
    fn arm(&self, name: &str, body: &RobotConfig, table: &str) -> Result<Arm> {
        Arm::new(
            name,
            body.links.clone(),
            body.posture_bend,
            self.circle.middle_radius() * body.links.iter().sum::<f64>(),
            body.posture_gain,
        )
        .map_err(|e| anyhow::anyhow!("[{table}] `links`: {e}"))
    }

    pub fn teacher_arm(&self) -> Result<Arm> {
        self.arm(&self.teacher.robot, &self.teacher.body(), "teacher")
    }

    pub fn student_arm(&self, name: &str) -> Result<Arm> {
        let Some(body) = self.students.get(name) else {
            let known: Vec<_> = self.students.keys().map(String::as_str).collect();
            bail!("no student `{name}` in the config (it has: {})", known.join(", "));
        };
        self.arm(name, body, &format!("students.{name}"))
    }
}
