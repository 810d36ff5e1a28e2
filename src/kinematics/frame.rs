//! A rigid transform stored as a rotation matrix and a translation: cheaper to compose than
//! nalgebra's quaternion-based `Isometry3` in the FK loop, and convertible to and from it.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// `a_from_b`: maps coordinates in frame b to frame a (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub rot: Matrix3<f64>,
    pub pos: Vector3<f64>,
}

impl Frame {
    pub const IDENTITY: Self = Self {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline]
    pub fn compose(&self, b: &Frame) -> Frame {
        Frame { rot: self.rot * b.rot, pos: self.rot * b.pos + self.pos }
    }

    pub fn inverse(&self) -> Frame {
        let rt = self.rot.transpose();
        Frame { rot: rt, pos: -(rt * self.pos) }
    }

    pub fn from_isometry(iso: &Isometry3<f64>) -> Frame {
        Frame { rot: *iso.rotation.to_rotation_matrix().matrix(), pos: iso.translation.vector }
    }

    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rot = Rotation3::from_matrix_unchecked(self.rot);
        Isometry3::from_parts(Translation3::from(self.pos), UnitQuaternion::from_rotation_matrix(&rot))
    }

    /// The rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix; robust near
    /// 0 and pi, never NaN for an orthonormal input (nalgebra's `scaled_axis` can be).
    pub fn log_rotation(m: &Matrix3<f64>) -> Vector3<f64> {
        let v = 0.5 * Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
        let s = v.norm();
        let c = (0.5 * (m.trace() - 1.0)).clamp(-1.0, 1.0);
        let angle = s.atan2(c);
        if c > -0.9 {
            // sin is well-conditioned; angle/sin -> 1 as angle -> 0.
            if s < 1e-300 {
                return Vector3::zeros();
            }
            return v * (angle / s);
        }
        // Near pi: (R + R^T)/2 - cos I = (1 - cos) a a^T; its largest column is parallel to a.
        let b_sym = 0.5 * (m + m.transpose()) - Matrix3::identity() * c;
        let k = b_sym.diagonal().imax();
        let mut axis: Vector3<f64> = b_sym.column(k).into_owned();
        if axis.dot(&v) < 0.0 {
            axis = -axis;
        }
        axis.try_normalize(1e-300).unwrap_or_else(Vector3::x) * angle
    }

    /// Rotation by `angle_rad` about the unit `axis` (Rodrigues).
    #[inline]
    pub fn rotation_about(axis: &Vector3<f64>, angle_rad: f64) -> Matrix3<f64> {
        let (s, c) = angle_rad.sin_cos();
        let t = 1.0 - c;
        let (x, y, z) = (axis.x, axis.y, axis.z);
        Matrix3::new(
            t * x * x + c,
            t * x * y - s * z,
            t * x * z + s * y,
            t * x * y + s * z,
            t * y * y + c,
            t * y * z - s * x,
            t * x * z - s * y,
            t * y * z + s * x,
            t * z * z + c,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    #[test]
    fn log_rotation_inverts_rotation_about_axis() {
        let axes = [Vector3::new(1.0, 2.0, -0.5), Vector3::x(), Vector3::new(-0.3, 0.1, 0.9)];
        for a in axes {
            let a = Unit::new_normalize(a).into_inner();
            for &angle in &[0.0, 1e-12, 1e-7, 0.3, 1.5, 2.9, 3.1, std::f64::consts::PI - 1e-9] {
                let m = Frame::rotation_about(&a, angle);
                let w = Frame::log_rotation(&m);
                assert!(w.iter().all(|x| x.is_finite()));
                let back = Frame::rotation_about(&w.try_normalize(0.0).unwrap_or(a), w.norm());
                assert!(
                    (back - m).abs().max() < 1e-9,
                    "angle {angle}: {:?} axis {:?}",
                    w.as_slice(),
                    a.as_slice()
                );
            }
        }
    }

    #[test]
    fn isometry_round_trip() {
        let iso = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, 0.5, -0.6));
        let f = Frame::from_isometry(&iso);
        let back = f.to_isometry();
        assert!((back.to_homogeneous() - iso.to_homogeneous()).abs().max() < 1e-12);
        let i = f.compose(&f.inverse());
        assert!((i.rot - Matrix3::identity()).abs().max() < 1e-12 && i.pos.norm() < 1e-12);
    }
}
