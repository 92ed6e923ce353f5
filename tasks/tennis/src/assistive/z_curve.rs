//! What z does to an agent: the impact heights of whole games at each z of a grid, and the z
//! a player asks for to aim at a height.

/// The games played at one constant z.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ZPoint {
    pub z: f64,
    /// Every wall impact height of the games, in order.
    pub impacts: Vec<f64>,
    /// Wall contacts of each game.
    pub bounces: Vec<usize>,
}

impl ZPoint {
    /// The mean impact height, NaN when no ball reached the wall.
    pub fn mean_impact(&self) -> f64 {
        if self.impacts.is_empty() { f64::NAN } else { self.impacts.iter().sum::<f64>() / self.impacts.len() as f64 }
    }
}

/// What z does to an agent: whole games at each z of a grid, z held constant.
#[derive(Debug, Clone, PartialEq)]
pub struct ZCurve {
    pub points: Vec<ZPoint>,
}

impl ZCurve {
    /// The z whose impact height is nearest `height` on the piecewise-linear curve through the
    /// grid's mean impact heights (points with no impact are left out); 0 when no point has one.
    /// Ties go to the lower z.
    pub fn z_for_height(&self, height: f64) -> f64 {
        let known: Vec<(f64, f64)> =
            self.points.iter().map(|p| (p.z, p.mean_impact())).filter(|(_, m)| m.is_finite()).collect();
        match known.len() {
            0 => 0.0,
            1 => known[0].0,
            _ => {
                let mut best = (f64::INFINITY, 0.0);
                for w in known.windows(2) {
                    let ((z0, m0), (z1, m1)) = (w[0], w[1]);
                    let t = if m1 != m0 { ((height - m0) / (m1 - m0)).clamp(0.0, 1.0) } else { 0.0 };
                    let error = (m0 + t * (m1 - m0) - height).abs();
                    if error < best.0 {
                        best = (error, z0 + t * (z1 - z0));
                    }
                }
                best.1
            }
        }
    }
}
