//! Every constant of the Tennis task, with the calibrated defaults of
//! a PPO feasibility run on these cores (docs/method.md, "Tennis: the expert and its datasets", has what was tuned since).

use serde::{Deserialize, Serialize};

/// The task's constants (SI units; the arm's base is at the origin, y up, wall at `x = wall_x`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisConfig {
    pub wall_x: f64,
    pub ball_radius: f64,
    pub gravity: f64,
    /// Control period (s).
    pub dt: f64,
    /// Physics sub-steps per control step.
    pub substeps: usize,
    /// Joint speed (rad/s) of a full action: qdot = a.clamp(-1, 1) * max_joint_speed.
    pub max_joint_speed: f64,
    pub wall_restitution: f64,
    pub bat_restitution: f64,
    /// Serve: position and velocity drawn uniformly in these `[lo, hi]` ranges.
    pub serve_x: [f64; 2],
    pub serve_y: [f64; 2],
    pub serve_vx: [f64; 2],
    pub serve_vy: [f64; 2],
    /// The target height on the wall (P_wall), drawn uniformly per game.
    pub target_height: [f64; 2],
    /// The game ends when the ball's centre falls below this height.
    pub fail_height: f64,
    /// The game ends when the ball's centre leaves this x range.
    pub court_x: [f64; 2],
    /// Steps of a game before it is truncated.
    pub max_steps: usize,
    pub reward: TennisReward,
    /// Joint angles at the start of every game; empty (the default when absent from a config
    /// file): [`default_posture`] of the arm's dof.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub start_posture: Vec<f64>,
}

/// Weights of the reward `alpha [ball up] + c (beta + gamma exp(-d / sigma))` (paper, Sect. 6.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TennisReward {
    /// Per step while the ball is above `fail_height`.
    pub alpha: f64,
    /// Per wall contact.
    pub beta: f64,
    /// Accuracy weight of a wall contact.
    pub gamma: f64,
    /// Length scale of the accuracy term: the paper's exp(-d) with d measured in units of sigma.
    pub sigma: f64,
    /// Training-only shaping for a bat contact that sends the ball towards the wall; the paper's
    /// reward (what results report) leaves it out.
    pub hit_bonus: f64,
}

impl Default for TennisReward {
    fn default() -> Self {
        // beta small against gamma: with beta = gamma the calibration policy ignored the target.
        // sigma 0.2, hit bonus 0.1: the setting the Tennis expert learned with (sigma 0.1 left no
        // gradient towards far targets; a bonus of 0.3 taught a fast low volley instead of aiming).
        Self { alpha: 0.01, beta: 0.1, gamma: 2.0, sigma: 0.2, hit_bonus: 0.1 }
    }
}

impl Default for TennisConfig {
    /// The 4R teacher's task (links of 0.25 m), as `configs/tennis.toml` sets it (a test holds
    /// the two together).
    fn default() -> Self {
        let wall_x = 1.5;
        Self {
            wall_x,
            ball_radius: 0.05,
            gravity: 9.81,
            dt: 0.02,
            substeps: 5,
            max_joint_speed: 5.0,
            wall_restitution: 0.9,
            bat_restitution: 0.8,
            serve_x: [1.0, 1.3],
            serve_y: [1.0, 1.4],
            serve_vx: [-2.0, -1.2],
            serve_vy: [0.0, 1.0],
            target_height: [0.3, 1.5],
            fail_height: -0.3,
            court_x: [-1.5, wall_x + 0.5],
            max_steps: 1500,
            reward: TennisReward::default(),
            start_posture: default_posture(4),
        }
    }
}

/// A ready pose for an nR arm: the first link leans towards the wall and the rest bend down a
/// little, so the bat (last link) lies in front of the arm, nearly level, under the serve. For 4R
/// with links of 0.25: [pi/2 - 0.6, -0.4, -0.4, -0.4], the bat from about (0.60, 0.38) to (0.84, 0.33).
pub fn default_posture(dof: usize) -> Vec<f64> {
    match dof {
        0 => Vec::new(),
        1 => vec![0.3],
        _ => {
            // Spread the same total bend (-1.2 rad after the first joint) over the other joints.
            let mut q = vec![-1.2 / (dof - 1) as f64; dof];
            q[0] = std::f64::consts::FRAC_PI_2 - 0.6;
            q
        }
    }
}

fn range(name: &str, r: [f64; 2]) -> Result<(), String> {
    if r[0].is_finite() && r[1].is_finite() && r[0] <= r[1] {
        Ok(())
    } else {
        Err(format!("{name}: expected finite [lo, hi] with lo <= hi, got {r:?}"))
    }
}

fn positive(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("{name}: expected a finite value > 0, got {v}")) }
}

fn unit(name: &str, v: f64) -> Result<(), String> {
    if (0.0..=1.0).contains(&v) { Ok(()) } else { Err(format!("{name}: expected a value in [0, 1], got {v}")) }
}

fn finite(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() { Ok(()) } else { Err(format!("{name}: expected a finite value, got {v}")) }
}

impl TennisConfig {
    /// Checks the config for an arm of `dof` joints; the message names the faulty field.
    pub fn validate(&self, dof: usize) -> Result<(), String> {
        finite("wall_x", self.wall_x)?;
        positive("ball_radius", self.ball_radius)?;
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            return Err(format!("gravity: expected a finite value >= 0, got {}", self.gravity));
        }
        positive("dt", self.dt)?;
        if self.substeps == 0 {
            return Err("substeps: expected at least 1".into());
        }
        positive("max_joint_speed", self.max_joint_speed)?;
        unit("wall_restitution", self.wall_restitution)?;
        unit("bat_restitution", self.bat_restitution)?;
        range("serve_x", self.serve_x)?;
        range("serve_y", self.serve_y)?;
        range("serve_vx", self.serve_vx)?;
        range("serve_vy", self.serve_vy)?;
        range("target_height", self.target_height)?;
        range("court_x", self.court_x)?;
        finite("fail_height", self.fail_height)?;
        if self.serve_x[1] + self.ball_radius > self.wall_x {
            return Err(format!("serve_x: the served ball must start clear of the wall at x = {}", self.wall_x));
        }
        if self.serve_x[0] <= self.court_x[0] || self.serve_x[1] >= self.court_x[1] {
            return Err(format!("serve_x: {:?} must lie inside court_x {:?}", self.serve_x, self.court_x));
        }
        if self.serve_y[0] <= self.fail_height {
            return Err(format!("serve_y: {:?} must lie above fail_height {}", self.serve_y, self.fail_height));
        }
        if self.max_steps == 0 {
            return Err("max_steps: expected at least 1".into());
        }
        let r = &self.reward;
        finite("reward.alpha", r.alpha)?;
        finite("reward.beta", r.beta)?;
        finite("reward.gamma", r.gamma)?;
        positive("reward.sigma", r.sigma)?;
        finite("reward.hit_bonus", r.hit_bonus)?;
        if !self.start_posture.is_empty() && self.start_posture.len() != dof {
            return Err(format!("start_posture: expected {dof} joint angles, got {}", self.start_posture.len()));
        }
        if self.start_posture.iter().any(|q| !q.is_finite()) {
            return Err("start_posture: expected finite angles".into());
        }
        Ok(())
    }
}
