//! The tabletop region: the gripper moves over a table, along and between two arcs around the
//! arms' common base, at a fixed height, pointing straight down with its yaw held.
//!
//! The yaw is *held* (one world direction for the gripper's x axis, `yaw_deg`): a person
//! picking things off a table steers where the hand is, not how it turns, so the decoders'
//! 2-D code moves the gripper in the plane and the orientation is the task's constant.

use serde::{Deserialize, Serialize};
use tsl_kinematics::Pose;
use tsl_rng::Rng;

/// The region and the control period; lengths in metres in the world frame (the table's top
/// is at z = `table_z`), angles in degrees about the world z axis through the origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableRegion {
    pub inner_radius: f64,
    pub outer_radius: f64,
    pub angle_min_deg: f64,
    pub angle_max_deg: f64,
    pub table_z: f64,
    /// Height of the gripper's tool point above the table.
    pub height: f64,
    /// The gripper's held yaw: the angle of its x axis from the world x axis.
    pub yaw_deg: f64,
    /// Control period, s.
    pub dt: f64,
}

impl TableRegion {
    /// The shipped configs' region, for tests that need one without loading a config.
    #[cfg(test)]
    pub(crate) fn shipped() -> Self {
        TableRegion {
            inner_radius: 0.45,
            outer_radius: 0.70,
            angle_min_deg: -45.0,
            angle_max_deg: 45.0,
            table_z: 0.0,
            height: 0.15,
            yaw_deg: 0.0,
            dt: 0.05,
        }
    }

    /// A description of the first thing wrong, naming the field.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written so that NaN fails the checks too
    pub fn validate(&self) -> Result<(), String> {
        if !(self.inner_radius > 0.0 && self.inner_radius < self.outer_radius && self.outer_radius.is_finite()) {
            return Err("inner_radius and outer_radius must satisfy 0 < inner_radius < outer_radius (m)".into());
        }
        if !(self.angle_min_deg < self.angle_max_deg && self.angle_max_deg - self.angle_min_deg <= 360.0) {
            return Err("angle_min_deg must be below angle_max_deg, at most 360 degrees apart".into());
        }
        if !(self.table_z.is_finite() && self.height.is_finite() && self.yaw_deg.is_finite()) {
            return Err("table_z, height and yaw_deg must be numbers".into());
        }
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return Err("dt must be a positive number of seconds".into());
        }
        Ok(())
    }

    fn angles(&self) -> (f64, f64) {
        (self.angle_min_deg.to_radians(), self.angle_max_deg.to_radians())
    }

    /// The height of the tool point in the world.
    pub fn z(&self) -> f64 {
        self.table_z + self.height
    }

    /// A point drawn uniformly (by area) in the region, at the region's height.
    pub fn sample_point(&self, rng: &mut Rng) -> [f64; 3] {
        let (a0, a1) = self.angles();
        let r = rng.uniform(self.inner_radius.powi(2), self.outer_radius.powi(2)).sqrt();
        let a = rng.uniform(a0, a1);
        [r * a.cos(), r * a.sin(), self.z()]
    }

    /// Whether the horizontal projection of `p` lies in the region (boundary included).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let (a0, a1) = self.angles();
        let (r, a) = (p[0].hypot(p[1]), p[1].atan2(p[0]));
        (self.inner_radius..=self.outer_radius).contains(&r) && (a0..=a1).contains(&a)
    }

    /// The gripper's pose at `point`: tool z axis straight down, x axis at the held yaw.
    pub fn target(&self, point: [f64; 3]) -> Pose {
        Pose { position: point, rotation: self.down() }
    }

    /// Rotation with columns x = (cos yaw, sin yaw, 0), y = (sin yaw, -cos yaw, 0), z = (0, 0, -1).
    pub fn down(&self) -> [[f64; 3]; 3] {
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        [[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn region() -> TableRegion {
        TableRegion {
            inner_radius: 0.45,
            outer_radius: 0.7,
            angle_min_deg: -45.0,
            angle_max_deg: 45.0,
            table_z: 0.0,
            height: 0.15,
            yaw_deg: 30.0,
            dt: 0.05,
        }
    }

    #[test]
    fn sampled_points_fill_the_region_at_its_height() {
        let region = region();
        let mut rng = Rng::seed_from(1);
        let points: Vec<_> = (0..2000).map(|_| region.sample_point(&mut rng)).collect();
        assert!(points.iter().all(|p| region.contains(*p) && (p[2] - 0.15).abs() < 1e-12));
        for p in [[0.3, 0.0, 0.15], [0.8, 0.0, 0.15], [0.4, 0.45, 0.15], [-0.5, 0.0, 0.15]] {
            assert!(!region.contains(p), "{p:?}");
        }
        // Area-uniform: the outer half of the annulus by area holds about half the points.
        let r_mid = ((0.45f64.powi(2) + 0.7f64.powi(2)) / 2.0).sqrt();
        let outer = points.iter().filter(|p| p[0].hypot(p[1]) > r_mid).count();
        assert!((900..1100).contains(&outer), "{outer}");
    }

    #[test]
    fn the_target_points_down_at_the_held_yaw_and_is_a_rotation() {
        let r = region().down();
        let column = |j: usize| [r[0][j], r[1][j], r[2][j]];
        assert_eq!(column(2), [0.0, 0.0, -1.0]);
        let x = column(0);
        assert!((x[1].atan2(x[0]).to_degrees() - 30.0).abs() < 1e-9);
        // Right-handed and orthonormal: x cross y = z.
        let y = column(1);
        let cross = [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]];
        assert!(cross.iter().zip(column(2)).all(|(a, b)| (a - b).abs() < 1e-12));
    }
}
