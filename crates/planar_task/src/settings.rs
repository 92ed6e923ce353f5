//! What the planar stages read of a planar task's config ([`PlanarSettings`]), beyond every arm
//! task's tables: its region, its arms (link lengths and the posture their IK keeps), its start
//! pool and its expert; and the checks they take.

use std::collections::BTreeMap;

use anyhow::{Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use tsl_arm_task::ArmSettings;
use tsl_envs::{Arm, ArmError, Dataset};

use crate::region::PlanarRegion;
use crate::transfer::PoolConfig;

/// A planar task's config: a region, a teacher and students by their links, a start pool and an
/// IK expert. Each task keeps its own config struct, whose region table is named for the task.
pub trait PlanarSettings: ArmSettings + Send + Sync + 'static {
    type Region: PlanarRegion;
    fn region(&self) -> &Self::Region;
    fn teacher(&self) -> &TeacherRobot;
    /// Students by name: `[students.4r] links = [...]`.
    fn students(&self) -> &BTreeMap<String, RobotConfig>;
    fn pool(&self) -> &PoolConfig;
    /// The check of the `[expert]` table.
    fn validate_expert(&self) -> Result<(), String>;
    /// The expert's dataset of `arm` from seed `seed`, tagged with the config's hash.
    fn expert_dataset(&self, arm: &Arm, seed: u64, config_hash: &str) -> Result<Dataset, ArmError>;

    /// Every check of a planar config, naming the table: a task's `RunSettings::validate`.
    fn validate_planar(&self) -> Result<()> {
        let (name, title) = (Self::Region::NAME, Self::Region::TITLE);
        if self.task() != name {
            bail!("field `task`: `{}` is not a {title} config (expected task = \"{name}\")", self.task());
        }
        self.region().validate().map_err(|e| anyhow!("[{name}]: {e}"))?;
        self.validate_expert().map_err(|e| anyhow!("[expert]: {e}"))?;
        if self.students().is_empty() {
            bail!("[students]: name at least one student, e.g. [students.4r] links = [0.25, 0.25, 0.25, 0.25]");
        }
        self.validate_arm_tables()?;
        let pool = self.pool();
        if let Some(s) = &pool.steering {
            if !(0.0..=1.0).contains(&s.share) {
                bail!("[pool] `steering.share` must lie in [0, 1]");
            }
            s.hand.validate().map_err(|e| anyhow!("[pool] `steering.hand`: {e}"))?;
        }
        if pool.size == 0 {
            bail!("[pool]: size must be at least 1");
        }
        self.teacher_arm()?;
        for name in self.students().keys() {
            self.student_arm(name)?;
        }
        Ok(())
    }

    fn teacher_arm(&self) -> Result<Arm> {
        let teacher = self.teacher();
        planar_arm(self.region(), &teacher.robot, &teacher.body(), "teacher")
    }

    fn student_arm(&self, name: &str) -> Result<Arm> {
        let Some(body) = self.students().get(name) else {
            let known: Vec<_> = self.students().keys().map(String::as_str).collect();
            bail!("no student `{name}` in the config (it has: {})", known.join(", "));
        };
        planar_arm(self.region(), name, body, &format!("students.{name}"))
    }
}

/// The arm `name` of `body`, whose rest posture reaches the region's middle radius.
fn planar_arm(region: &impl PlanarRegion, name: &str, body: &RobotConfig, table: &str) -> Result<Arm> {
    Arm::new(
        name,
        body.links.clone(),
        body.posture_bend,
        region.middle_radius() * body.links.iter().sum::<f64>(),
        body.posture_gain,
    )
    .map_err(|e| anyhow!("[{table}] `links`: {e}"))
}

/// A robot body: link lengths and the posture its IK keeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    pub links: Vec<f64>,
    /// Rest angle of the non-base joints; absent: the bend that reaches the task's middle radius.
    #[serde(default)]
    pub posture_bend: Option<f64>,
    #[serde(default = "tsl_arm_task::settings::default_posture_gain")]
    pub posture_gain: f64,
}

/// `[teacher]`: the teacher's name and body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeacherRobot {
    pub robot: String,
    pub links: Vec<f64>,
    #[serde(default)]
    pub posture_bend: Option<f64>,
    #[serde(default = "tsl_arm_task::settings::default_posture_gain")]
    pub posture_gain: f64,
}

impl TeacherRobot {
    pub fn body(&self) -> RobotConfig {
        RobotConfig { links: self.links.clone(), posture_bend: self.posture_bend, posture_gain: self.posture_gain }
    }
}
