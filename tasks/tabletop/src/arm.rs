//! A real arm of the tabletop task: its spatial chain from a URDF, its ready posture, its
//! limits, and the IK that places its gripper on a pose.
//!
//! Any arm works through the config alone: `urdf`, `base_link`, `tip_link`, a tool offset after
//! the tip, the base pose in the world, and a ready posture that the stage finds when the table
//! gives none ([`crate::ready`]; see `configs/tabletop.toml`).

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use tsl_kinematics::{Pose, SpatialChain};
use tsl_rng::Rng;

use crate::limits::ArmMotion;
pub use crate::placing::Placed;
use crate::placing::place_on;
use crate::ready::{FoundReady, find_ready};
use crate::region::TableRegion;

/// One arm's table in the config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// The teacher's name in files (the teacher's table only; a student is named by its table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// The URDF file; a relative path is taken from the config file's folder.
    pub urdf: PathBuf,
    pub base_link: String,
    pub tip_link: String,
    /// The tool point after the tip link (m, rad; URDF origin convention).
    #[serde(default)]
    pub tool_xyz: [f64; 3],
    #[serde(default)]
    pub tool_rpy: [f64; 3],
    /// The base link's pose in the world (m, rad).
    #[serde(default)]
    pub base_xyz: [f64; 3],
    #[serde(default)]
    pub base_rpy: [f64; 3],
    /// The posture IK starts from and is pulled towards (rad, one per independent joint);
    /// absent: found from the arm and the region ([`crate::ready::find_ready`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ready: Option<Vec<f64>>,
    /// Std of the Gaussian noise (rad) added to the ready posture before a student's start-pair
    /// IK: for a redundant arm it survives in the null space (0: the IK branch nearest ready).
    #[serde(default)]
    pub posture_noise: f64,
}

/// An arm of the task, loaded and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialArm {
    pub name: String,
    pub chain: SpatialChain,
    pub ready: Vec<f64>,
    /// How `ready` was found, when the table gave none.
    pub found_ready: Option<FoundReady>,
    pub posture_noise: f64,
    pub motion: ArmMotion,
}

impl SpatialArm {
    /// Loads arm `name` from its table `table` (for error messages) of the config at `config_path`,
    /// finding its ready posture over `region` when the table gives none.
    pub fn load(name: &str, arm: &ArmConfig, config_path: &Path, table: &str, region: &TableRegion) -> Result<Self> {
        let folder = config_path.parent().unwrap_or(Path::new("."));
        let file = if arm.urdf.is_absolute() { arm.urdf.clone() } else { folder.join(&arm.urdf) };
        let chain = SpatialChain::from_urdf_file(&file, &arm.base_link, &arm.tip_link)
            .map_err(|e| anyhow::anyhow!("{}: [{table}] `urdf`: {e}", config_path.display()))?;
        let numbers = arm.tool_xyz.iter().chain(&arm.tool_rpy).chain(&arm.base_xyz).chain(&arm.base_rpy);
        let given = arm.ready.as_deref().unwrap_or_default();
        if !numbers.chain(given).all(|v| v.is_finite()) || !(arm.posture_noise >= 0.0) {
            bail!("{}: [{table}]: tool, base, ready and posture_noise must be finite numbers", config_path.display());
        }
        let chain = chain.with_tool(arm.tool_xyz, arm.tool_rpy).with_base(arm.base_xyz, arm.base_rpy);
        let (ready, found_ready) = match &arm.ready {
            Some(ready) => (ready.clone(), None),
            None => {
                let found = find_ready(&chain, region)
                    .map_err(|e| anyhow::anyhow!("{}: [{table}] `ready`: {e}", config_path.display()))?;
                (found.q.clone(), Some(found))
            }
        };
        if ready.len() != chain.dof() {
            bail!(
                "{}: [{table}] `ready`: {} values for the {} independent joints of {}",
                config_path.display(),
                ready.len(),
                chain.dof(),
                file.display()
            );
        }
        let limits = chain.position_limits();
        let joint_name = |j: usize| chain.movable_joints().nth(j).map_or(String::new(), |joint| joint.name.clone());
        if let Some(j) = (0..limits.len()).find(|&j| !(limits[j].0..=limits[j].1).contains(&ready[j])) {
            let (lo, hi) = limits[j];
            bail!(
                "{}: [{table}] `ready`: joint {} ('{}') is {} outside its position limits [{lo}, {hi}]",
                config_path.display(),
                j + 1,
                joint_name(j),
                ready[j]
            );
        }
        // A joint that drives mimic joints moves no faster than they may.
        let speed = chain.velocity_limits();
        if let Some(j) = speed.iter().position(|s| !(*s > 0.0)) {
            bail!(
                "{}: [{table}] `urdf`: joint {} ('{}') has no positive <limit velocity>",
                config_path.display(),
                j + 1,
                joint_name(j)
            );
        }
        let motion = ArmMotion {
            dt: region.dt,
            speed,
            lower: limits.iter().map(|l| l.0).collect(),
            upper: limits.iter().map(|l| l.1).collect(),
        };
        Ok(Self { name: name.to_string(), chain, ready, found_ready, posture_noise: arm.posture_noise, motion })
    }

    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    pub fn pose(&self, q: &[f64]) -> Pose {
        self.chain.fk(q).expect("q has one value per joint")
    }

    /// IK onto `target` from `near`, pulled towards `near` in the null space.
    pub fn place(&self, target: &Pose, near: &[f64]) -> Placed {
        place_on(&self.chain, target, near, near, 300)
    }

    /// IK onto `target` from the ready posture (the branch nearest it).
    pub fn place_near_ready(&self, target: &Pose) -> Placed {
        self.place(target, &self.ready)
    }

    /// The ready posture plus Gaussian `posture_noise` (none drawn when it is 0), within limits:
    /// where a start pair's IK starts and what it is pulled towards.
    pub fn noisy_ready(&self, rng: &mut Rng) -> Vec<f64> {
        if self.posture_noise == 0.0 {
            return self.ready.clone();
        }
        let near: Vec<f64> = self.ready.iter().map(|r| r + self.posture_noise * rng.normal()).collect();
        self.chain.clamp(&near)
    }

    /// The numbers of the body (every joint's origin, axis and limits, the tool and the base),
    /// stored in datasets and checkpoints so that another arm's files are refused (rounded to 1e-9).
    pub fn body(&self) -> Vec<f64> {
        let mut body = Vec::new();
        for joint in self.chain.joints() {
            body.extend(joint.xyz.iter().chain(&joint.rpy).chain(&joint.axis));
            if let Some((lo, hi)) = joint.limits {
                body.extend([lo, hi]);
            }
            body.push(joint.velocity_limit);
            if let Some(mimic) = &joint.mimic {
                body.extend([mimic.multiplier, mimic.offset]);
            }
        }
        // The tool frame at q = 0 carries the base pose and the tool offset.
        let zero = self.pose(&vec![0.0; self.dof()]);
        body.extend(zero.position.iter().chain(zero.rotation.iter().flatten()));
        // On a 1e-9 grid: short decimals survive the JSON of a checkpoint's metadata exactly.
        body.into_iter().map(|v| (v * 1e9).round() / 1e9).collect()
    }

    /// The arm's reach: the largest distance from the second joint's origin to the tool point over
    /// 20 000 configurations drawn within the limits (a fixed seed), in metres.
    pub fn reach(&self) -> f64 {
        let mut rng = Rng::seed_from(0);
        let limits = self.chain.position_limits();
        let pi = std::f64::consts::PI;
        (0..20_000)
            .map(|_| {
                let q: Vec<f64> = limits.iter().map(|(lo, hi)| rng.uniform(lo.max(-pi), hi.min(pi))).collect();
                let (frames, tool) = self.chain.joint_frames(&q).expect("dof");
                let shoulder = frames[1.min(frames.len() - 1)].position;
                (0..3).map(|i| (tool.position[i] - shoulder[i]).powi(2)).sum::<f64>().sqrt()
            })
            .fold(0.0, f64::max)
    }
}

impl tsl_arm_task::ArmBody for SpatialArm {
    fn name(&self) -> &str {
        &self.name
    }
    fn dof(&self) -> usize {
        SpatialArm::dof(self)
    }
    fn body(&self) -> Vec<f64> {
        SpatialArm::body(self)
    }
}

/// The gripper's pose, and its position and row-major rotation along the path.
impl tsl_arm_task::ArmEffector for SpatialArm {
    type Target = Pose;
    fn target(&self, q: &[f64]) -> Pose {
        self.pose(q)
    }
    fn path_row(&self, q: &[f64], row: &mut Vec<f32>) {
        row.extend(tsl_kinematics::pose_row(&self.pose(q)).iter().map(|&v| v as f32));
    }
}
