//! Conversions between rapier's single-precision glam types (the engine's math) and the
//! double-precision nalgebra types of ambidex's public API.

use nalgebra as na;
use rapier3d::math::{Pose, Rotation, Vector};

/// nalgebra isometry (f64) to rapier pose (f32).
pub fn to_pose(iso: &na::Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

/// rapier pose (f32) to nalgebra isometry (f64).
pub fn to_isometry(p: &Pose) -> na::Isometry3<f64> {
    let t = p.translation;
    let q = p.rotation;
    na::Isometry3::from_parts(
        na::Translation3::new(t.x as f64, t.y as f64, t.z as f64),
        na::UnitQuaternion::new_normalize(na::Quaternion::new(
            q.w as f64, q.x as f64, q.y as f64, q.z as f64,
        )),
    )
}

/// nalgebra vector to rapier vector.
pub fn to_vec(v: &na::Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// rapier vector to nalgebra vector.
pub fn to_na(v: Vector) -> na::Vector3<f64> {
    na::Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let iso = na::Isometry3::new(na::Vector3::new(0.1, -0.2, 0.3), na::Vector3::new(0.4, 0.5, -0.6));
        let back = to_isometry(&to_pose(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
    }
}
