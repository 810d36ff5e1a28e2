//! Symmetry-based redundancy resolution for rotationally symmetric objects (seed Sec. IV).
//!
//! A grasp is a fixed `object_from_tool` transform recorded for a normalised object pose. For an
//! object symmetric about its z axis any rotation about z gives an equally valid object frame:
//! - `classic`: the object frame as seen (no use of the symmetry);
//! - `eq1`: the seed's Eq. 1, `O' = [y' x z, y', z, p]` with `y' = z x d / |z x d|` and
//!   `d = (p - e)` projected on the table (`e` the elbow in its rest posture), so that the
//!   tool's x axis points away from the elbow;
//! - `search` (ours): candidate angles about z starting at Eq. 1's, scored by feasibility,
//!   joint-limit margin, manipulability and distance from rest (see `reach_map`).

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    Classic,
    Eq1,
    Search,
}

/// Eq. 1: the object frame rotated about its own z axis so that its x axis, projected on the
/// table (world z = 0), is parallel to the elbow-to-object vector. Falls back to the object
/// frame itself when the object's z axis is parallel to that vector.
pub fn eq1_frame(world_from_object: &Isometry3<f64>, world_elbow: &Point3<f64>) -> Isometry3<f64> {
    let p = world_from_object.translation.vector;
    let z = world_from_object.rotation * Vector3::z();
    let mut d = p - world_elbow.coords;
    d.z = 0.0;
    let Some(y) = z.cross(&d).try_normalize(1e-12) else {
        return *world_from_object;
    };
    let x = y.cross(&z);
    let rot = Rotation3::from_basis_unchecked(&[x, y, z]);
    Isometry3::from_parts(Translation3::from(p), UnitQuaternion::from_rotation_matrix(&rot))
}

/// The object frame turned by `angle_rad` about its own z axis.
pub fn rotate_about_object_z(world_from_object: &Isometry3<f64>, angle_rad: f64) -> Isometry3<f64> {
    world_from_object * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle_rad)
}

/// The object at `world_from_object` turned upright (its z axis vertical, by the least
/// rotation) about its point `pivot_m` (object frame, m), which stays where it is.
pub fn upright_about(world_from_object: &Isometry3<f64>, pivot_m: Point3<f64>) -> Isometry3<f64> {
    turned_about(world_from_object, pivot_m, &Vector3::z_axis())
}

/// The object at `world_from_object` turned by the least rotation that points its z axis along
/// `axis` (world), about its point `pivot_m` (object frame, m), which stays where it is.
pub fn turned_about(
    world_from_object: &Isometry3<f64>,
    pivot_m: Point3<f64>,
    axis: &nalgebra::Unit<Vector3<f64>>,
) -> Isometry3<f64> {
    let o = world_from_object;
    let turn = UnitQuaternion::rotation_between(&(o.rotation * Vector3::z()), axis)
        .unwrap_or_else(UnitQuaternion::identity);
    let rotation = turn * o.rotation;
    let pivot_world = o * pivot_m;
    Isometry3::from_parts((pivot_world.coords - rotation * pivot_m.coords).into(), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upright_about_keeps_the_pivot_where_it_is_and_turns_the_axis_vertical() {
        let tilted = Isometry3::from_parts(
            nalgebra::Translation3::new(0.45, -0.02, 0.2),
            UnitQuaternion::from_euler_angles(0.3, -0.2, 1.2),
        );
        let pivot = Point3::new(0.0, 0.0, 0.045);
        let up = upright_about(&tilted, pivot);
        assert!(((up * pivot) - (tilted * pivot)).norm() < 1e-12);
        assert!((up.rotation * Vector3::z() - Vector3::z()).norm() < 1e-12);
        // The least rotation: about a horizontal axis, by the tilt.
        let turn = up.rotation * tilted.rotation.inverse();
        let tilt = (tilted.rotation * Vector3::z()).angle(&Vector3::z());
        assert!((turn.angle() - tilt).abs() < 1e-12);
        assert!(turn.axis().map_or(true, |a| a.z.abs() < 1e-12));
        // Upright already: unchanged.
        let again = upright_about(&up, pivot);
        assert!((again.translation.vector - up.translation.vector).norm() < 1e-12);
        assert!(again.rotation.angle_to(&up.rotation) < 1e-12);
    }

    #[test]
    fn turned_about_points_the_axis_where_asked_by_the_least_rotation() {
        let tilted = Isometry3::from_parts(
            nalgebra::Translation3::new(0.45, -0.02, 0.2),
            UnitQuaternion::from_euler_angles(0.3, -0.2, 1.2),
        );
        let pivot = Point3::origin();
        // 20 deg from the vertical towards +x.
        let lean = 20f64.to_radians();
        let axis = nalgebra::Unit::new_normalize(Vector3::new(lean.sin(), 0.0, lean.cos()));
        let t = turned_about(&tilted, pivot, &axis);
        assert!(((t * pivot) - (tilted * pivot)).norm() < 1e-12);
        let z = t.rotation * Vector3::z();
        assert!((z - axis.into_inner()).norm() < 1e-12, "{z:?}");
        assert!((z.angle(&Vector3::z()) - lean).abs() < 1e-12);
        // The turn is about an axis at right angles to both the old and the new z.
        let turn = t.rotation * tilted.rotation.inverse();
        let old_z = tilted.rotation * Vector3::z();
        assert!((turn.angle() - old_z.angle(&axis)).abs() < 1e-12);
        assert!(turn.axis().map_or(true, |a| a.dot(&old_z).abs() < 1e-9 && a.dot(&axis).abs() < 1e-9));
    }

    #[test]
    fn eq1_aligns_x_with_the_elbow_to_object_direction_and_keeps_z() {
        let obj = Isometry3::new(Vector3::new(0.6, -0.2, 0.15), Vector3::z() * 2.0);
        let elbow = Point3::new(0.1, -0.5, 0.4);
        let o = eq1_frame(&obj, &elbow);
        let x = o.rotation * Vector3::x();
        let d = Vector3::new(0.5, 0.3, 0.0).normalize();
        assert!((x - d).norm() < 1e-12, "{x} vs {d}");
        assert!(((o.rotation * Vector3::z()) - Vector3::z()).norm() < 1e-12);
        assert_eq!(o.translation, obj.translation);
        // Independent of the object's own yaw: that is the point of the normalisation.
        let turned = rotate_about_object_z(&obj, 1.0);
        let o2 = eq1_frame(&turned, &elbow);
        assert!((o2.to_homogeneous() - o.to_homogeneous()).abs().max() < 1e-12);
    }
}
