//! The Tennis students of a run's config (`[transfer]`, `[loss]`, `[pool]`, `[students.NAME]`):
//! their bodies and joint-speed limits, the TSL task of each, and the games they play.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_envs::Arm;
use tsl_envs::tennis::{TennisEnv, default_posture};
use tsl_kinematics::PlanarChain;
use tsl_transfer::{TennisPairConfig, TennisRobot, TennisTransfer};

use crate::tennis_config::TennisRun;

/// A student robot: `[students.3r] links = [...], max_joint_speed = 5.0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisStudent {
    pub links: Vec<f64>,
    /// Joint speed (rad/s) of a full action, as `tennis.max_joint_speed` is the teacher's.
    pub max_joint_speed: f64,
}

/// `[pool]`: the teacher's visits the start pairs are made of. The frozen teacher plays `games`
/// whole games, each with one code z ~ N(0, 1) held (the TSL's code distribution, Eq. 6); every
/// `every`-th step of a game that has `horizon` more steps is a visit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisPool {
    pub games: usize,
    pub every: usize,
    /// `[pool.pairs]`: how each visit becomes a pair (`tsl_transfer::TennisPairConfig`).
    pub pairs: TennisPairConfig,
}

/// The rest radius of a Tennis arm's IK posture, as a fraction of its length: the ready pose's
/// bat lies about this far from the base.
const REST_REACH: f64 = 0.75;

impl TennisRun {
    pub(crate) fn validate_students(&self) -> Result<()> {
        self.transfer.validate().map_err(|e| anyhow::anyhow!("[transfer]: {e}"))?;
        let p = &self.pool;
        if p.games == 0 || p.every == 0 {
            bail!("[pool]: games and every must be at least 1");
        }
        for (name, s) in &self.students {
            if !(s.max_joint_speed.is_finite() && s.max_joint_speed > 0.0) {
                bail!("[students.{name}] `max_joint_speed`: expected a speed > 0 (rad/s), got {}", s.max_joint_speed);
            }
            self.student_robot(name)?;
            self.transfer_task(name).map_err(|e| anyhow::anyhow!("[pool.pairs]: {e}"))?;
        }
        Ok(())
    }

    fn arm(name: &str, links: &[f64], table: &str) -> Result<Arm> {
        let length: f64 = links.iter().sum();
        Arm::new(name, links.to_vec(), None, REST_REACH * length, 1.0)
            .map_err(|e| anyhow::anyhow!("[{table}] `links`: {e}"))
    }

    /// The teacher as a Tennis robot.
    pub fn teacher_robot(&self) -> Result<TennisRobot> {
        let arm = Self::arm(&self.teacher.robot, &self.teacher.links, "teacher")?;
        Ok(TennisRobot { arm, max_joint_speed: self.tennis.max_joint_speed })
    }

    /// Student `name` as a Tennis robot.
    pub fn student_robot(&self, name: &str) -> Result<TennisRobot> {
        let Some(s) = self.students.get(name) else {
            let known: Vec<_> = self.students.keys().map(String::as_str).collect();
            bail!("no student `{name}` in the config (it has: {})", known.join(", "));
        };
        let arm = Self::arm(name, &s.links, &format!("students.{name}"))?;
        Ok(TennisRobot { arm, max_joint_speed: s.max_joint_speed })
    }

    /// The TSL task (Eq. 13) from the teacher to student `name`.
    pub fn transfer_task(&self, name: &str) -> Result<TennisTransfer> {
        Ok(TennisTransfer::new(
            self.teacher_robot()?,
            self.student_robot(name)?,
            self.tennis.dt,
            self.loss.clone(),
            self.pool.pairs.clone(),
        )?)
    }

    /// `num_envs` games of student `name`, cut at `max_steps`: the same task with the student's
    /// joint-speed limit, its ready pose holding the bat as the teacher's ready pose does.
    /// Returns the env and the IK residual of that pose (/ L).
    pub fn student_env(&self, name: &str, num_envs: usize, max_steps: usize) -> Result<(TennisEnv, f64)> {
        let robot = self.student_robot(name)?;
        let teacher_start = match &self.teacher.start_posture {
            Some(q) => q.clone(),
            None => default_posture(self.teacher.links.len()),
        };
        let (start, residual) = self.transfer_task(name)?.student_posture(&teacher_start)?;
        let mut task = self.tennis.clone();
        task.max_steps = max_steps;
        task.max_joint_speed = robot.max_joint_speed;
        task.start_posture = start;
        let chain = PlanarChain::new(robot.arm.chain.links().to_vec())?;
        let env = TennisEnv::new(chain, task, num_envs).map_err(|e| anyhow::anyhow!("[students.{name}] {e}"))?;
        Ok((env, residual))
    }
}
