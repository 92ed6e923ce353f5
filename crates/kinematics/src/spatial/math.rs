//! Small 3-D helpers in plain `f64`: vectors, 3 x 3 rotations, rigid transforms
//! ([`Pose`]), URDF roll-pitch-yaw, axis-angle, and a tiny dense linear solve.

pub(crate) type V3 = [f64; 3];
pub(crate) type M3 = [[f64; 3]; 3];

pub(crate) const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub(crate) fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

pub(crate) fn mat_vec(m: &M3, v: V3) -> V3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

pub(crate) fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

pub(crate) fn transpose(m: &M3) -> M3 {
    [[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]]
}

/// URDF convention: R = Rz(yaw) * Ry(pitch) * Rx(roll) (fixed-axis x, then y, then z).
pub(crate) fn rot_rpy(rpy: V3) -> M3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues).
pub(crate) fn rot_axis_angle(axis: V3, angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let [x, y, z] = axis;
    [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]
}

/// The rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix.
pub(crate) fn log_rotation(r: &M3) -> V3 {
    let cos = ((r[0][0] + r[1][1] + r[2][2] - 1.0) / 2.0).clamp(-1.0, 1.0);
    let angle = cos.acos();
    let vee = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    if angle < 1e-6 {
        // First order: R ~ I + [w]x, so the skew part is the rotation vector itself.
        return scale(vee, 0.5);
    }
    if angle < std::f64::consts::PI - 1e-3 {
        return scale(vee, angle / (2.0 * angle.sin()));
    }
    // Near pi the skew part vanishes; the axis comes from the symmetric part R + I = 2 a a^T (approximately).
    let diag = [r[0][0], r[1][1], r[2][2]];
    let k = (0..3).max_by(|&a, &b| diag[a].total_cmp(&diag[b])).unwrap_or(0);
    let mut axis = [0.0; 3];
    for (i, a) in axis.iter_mut().enumerate() {
        *a = if i == k { r[k][k] + 1.0 } else { 0.5 * (r[i][k] + r[k][i]) };
    }
    let mut axis = scale(axis, 1.0 / norm(axis));
    // Keep the sign consistent with the (small) skew part so the vector is continuous across pi.
    if dot(axis, vee) < 0.0 {
        axis = scale(axis, -1.0);
    }
    scale(axis, angle)
}

/// A rigid transform (or a frame in the world): `x -> rotation * x + position`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub position: [f64; 3],
    /// Row-major rotation matrix; its columns are the frame's axes.
    pub rotation: [[f64; 3]; 3],
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    pub const IDENTITY: Pose = Pose { position: [0.0; 3], rotation: IDENTITY };

    /// The URDF `<origin xyz rpy>` transform.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self { position: xyz, rotation: rot_rpy(rpy) }
    }

    /// `self * other`: `other` expressed in `self`'s parent frame.
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            position: add(self.position, mat_vec(&self.rotation, other.position)),
            rotation: mat_mul(&self.rotation, &other.rotation),
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Pose {
        let rt = transpose(&self.rotation);
        Pose { position: scale(mat_vec(&rt, self.position), -1.0), rotation: rt }
    }

    /// The rotation vector (world frame) that turns this pose's rotation into `target`'s.
    pub fn rotation_error_to(&self, target: &Pose) -> [f64; 3] {
        log_rotation(&mat_mul(&target.rotation, &transpose(&self.rotation)))
    }
}

/// Solves the small symmetric positive definite system `a x = b` by Cholesky; `None` if not positive definite.
pub(crate) fn solve_spd<const N: usize>(a: &[[f64; N]; N], b: &[f64; N]) -> Option<[f64; N]> {
    let mut l = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let s: f64 = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if !(s > 0.0) {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0; N];
    for i in 0..N {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = [0.0; N];
    for i in (0..N).rev() {
        x[i] = (y[i] - (i + 1..N).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    Some(x)
}
