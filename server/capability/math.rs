//! The little linear algebra the kinematics needs: 3-vectors, rotations, rigid poses, and a
//! small dense solve. Plain arrays, so the hot loops of inverse kinematics allocate nothing.

pub(crate) type Vec3 = [f64; 3];

pub(crate) fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale(a: Vec3, k: f64) -> Vec3 {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub(crate) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

pub(crate) fn unit(a: Vec3) -> Vec3 {
    scale(a, 1.0 / norm(a))
}

/// A rotation matrix, rows outermost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rot(pub [[f64; 3]; 3]);

impl Rot {
    pub const IDENTITY: Rot = Rot([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);

    /// Roll about x, then pitch about y, then yaw about z, in the fixed frame (URDF's rpy).
    pub fn from_rpy(rpy: Vec3) -> Rot {
        let [r, p, y] = rpy;
        let (sr, cr) = r.sin_cos();
        let (sp, cp) = p.sin_cos();
        let (sy, cy) = y.sin_cos();
        Rot([
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ])
    }

    /// Rotation by `angle` radians about the unit vector `axis` (Rodrigues).
    pub fn about(axis: Vec3, angle: f64) -> Rot {
        let (s, c) = angle.sin_cos();
        let t = 1.0 - c;
        let [x, y, z] = axis;
        Rot([
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ])
    }

    /// The rotation whose columns are the given axes (a right-handed orthonormal frame).
    pub fn from_columns(x: Vec3, y: Vec3, z: Vec3) -> Rot {
        Rot([[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]])
    }

    pub fn column(&self, j: usize) -> Vec3 {
        [self.0[0][j], self.0[1][j], self.0[2][j]]
    }

    #[inline]
    pub fn apply(&self, v: Vec3) -> Vec3 {
        let m = &self.0;
        [
            m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
        ]
    }

    #[inline]
    pub fn then(&self, other: &Rot) -> Rot {
        let (a, b) = (&self.0, &other.0);
        Rot(std::array::from_fn(|i| {
            std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
        }))
    }

    pub fn transpose(&self) -> Rot {
        let m = &self.0;
        Rot([
            [m[0][0], m[1][0], m[2][0]],
            [m[0][1], m[1][1], m[2][1]],
            [m[0][2], m[1][2], m[2][2]],
        ])
    }

    /// The rotation as axis times angle (the vector whose direction is the axis and whose
    /// length is the angle, in radians, 0..=pi).
    pub fn log(&self) -> Vec3 {
        let m = &self.0;
        let cos = ((m[0][0] + m[1][1] + m[2][2] - 1.0) / 2.0).clamp(-1.0, 1.0);
        let angle = cos.acos();
        let w = [m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]];
        if angle < 1e-9 {
            return scale(w, 0.5);
        }
        if std::f64::consts::PI - angle < 1e-6 {
            // Near a half turn the skew part vanishes; the axis comes from the diagonal.
            let k = (0..3)
                .max_by(|&a, &b| m[a][a].total_cmp(&m[b][b]))
                .unwrap_or(0);
            let mut axis = [0.0; 3];
            axis[k] = ((m[k][k] + 1.0) / 2.0).max(0.0).sqrt();
            let pivot = axis[k];
            for (j, a) in axis.iter_mut().enumerate() {
                if j != k {
                    *a = (m[k][j] + m[j][k]) / (4.0 * pivot);
                }
            }
            return scale(unit(axis), angle);
        }
        scale(w, angle / (2.0 * angle.sin()))
    }
}

/// A rigid transform: first rotate, then translate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub rotation: Rot,
    pub translation: Vec3,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        rotation: Rot::IDENTITY,
        translation: [0.0; 3],
    };

    pub fn new(translation: Vec3, rotation: Rot) -> Pose {
        Pose {
            rotation,
            translation,
        }
    }

    /// This pose followed by `child`, expressed in this pose's parent frame.
    #[inline]
    pub fn then(&self, child: &Pose) -> Pose {
        Pose {
            rotation: self.rotation.then(&child.rotation),
            translation: add(self.translation, self.rotation.apply(child.translation)),
        }
    }

    pub fn apply(&self, point: Vec3) -> Vec3 {
        add(self.rotation.apply(point), self.translation)
    }
}

/// Solves `a x = b` for a small symmetric positive definite `a` (Cholesky), in place of `b`.
/// Returns false when `a` is not positive definite.
pub(crate) fn solve_spd<const N: usize>(mut a: [[f64; N]; N], b: &mut [f64; N]) -> bool {
    for j in 0..N {
        let d = a[j][j] - a[j][..j].iter().map(|x| x * x).sum::<f64>();
        if d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..N {
            let s = a[i][j] - (0..j).map(|k| a[i][k] * a[j][k]).sum::<f64>();
            a[i][j] = s / d;
        }
    }
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        norm(sub(a, b)) < 1e-9
    }

    #[test]
    fn rpy_and_axis_angle_agree_and_log_inverts_them() {
        let r = Rot::from_rpy([0.3, -0.4, 1.2]);
        let axis = unit(r.log());
        let angle = norm(r.log());
        let back = Rot::about(axis, angle);
        for j in 0..3 {
            assert!(close(r.column(j), back.column(j)));
        }
        let half = Rot::about(unit([1.0, 2.0, 2.0]), std::f64::consts::PI);
        let w = half.log();
        assert!((norm(w) - std::f64::consts::PI).abs() < 1e-6);
        assert!(norm(cross(unit(w), unit([1.0, 2.0, 2.0]))) < 1e-6);
    }

    #[test]
    fn cholesky_solves_a_small_system() {
        let a = [[4.0, 2.0, 0.0], [2.0, 5.0, 1.0], [0.0, 1.0, 3.0]];
        let mut b = [2.0, 1.0, 4.0];
        assert!(solve_spd(a, &mut b));
        let check: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[i][j] * b[j]).sum())
            .collect();
        assert!((check[0] - 2.0).abs() < 1e-12 && (check[2] - 4.0).abs() < 1e-12);
    }
}
