//! Distances between simple convex shapes: capsules (segment + radius) and oriented boxes, and
//! containment in an axis-aligned box. Enough for arm links, hands, table, frame bars and the
//! security box. Capsule-capsule is Ericson's closed form in f64; capsule-box is parry3d's
//! closest-point query (the geometry rapier is built on).

use nalgebra::{Matrix3, Point3, Vector3};

/// A segment `a`-`b` swept by a sphere of `radius` (world frame, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    pub a: Point3<f64>,
    pub b: Point3<f64>,
    pub radius: f64,
}

/// A box with centre, orientation (columns = box axes in world) and half extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    pub center: Point3<f64>,
    pub rot: Matrix3<f64>,
    pub half_extents: Vector3<f64>,
}

/// An axis-aligned box in world (the security box).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Aabb {
    pub min_m: [f64; 3],
    pub max_m: [f64; 3],
}

/// Closest distance between segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection 5.1.9).
pub fn segment_segment_distance(
    p1: &Point3<f64>,
    q1: &Point3<f64>,
    p2: &Point3<f64>,
    q2: &Point3<f64>,
) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let eps = 1e-15;
    let (s, t);
    if a <= eps && e <= eps {
        return r.norm();
    }
    if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > eps { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}

/// Distance from a point to a box (0 inside).
pub fn point_box_distance(p: &Point3<f64>, b: &OrientedBox) -> f64 {
    let local = b.rot.transpose() * (p - b.center);
    let mut d2 = 0.0;
    for k in 0..3 {
        let excess = local[k].abs() - b.half_extents[k];
        if excess > 0.0 {
            d2 += excess * excess;
        }
    }
    d2.sqrt()
}

/// Distance from a segment to a box, by parry3d (rapier's geometry): the exact closest-point
/// query of a zero-radius capsule against a cuboid (GJK), in f32 (about 1e-7 m at these scales).
pub fn segment_box_distance(a: &Point3<f64>, b: &Point3<f64>, bx: &OrientedBox) -> f64 {
    use rapier3d::math::{Pose, Rotation, Vector};
    use rapier3d::parry::{query, shape};
    let v = |x: f64, y: f64, z: f64| Vector::new(x as f32, y as f32, z as f32);
    let segment = shape::Segment::new(v(a.x, a.y, a.z), v(b.x, b.y, b.z));
    let cuboid = shape::Cuboid::new(v(bx.half_extents.x, bx.half_extents.y, bx.half_extents.z));
    let q = nalgebra::UnitQuaternion::from_matrix(&bx.rot);
    let rotation = Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize();
    let box_pose = Pose::from_parts(v(bx.center.x, bx.center.y, bx.center.z), rotation);
    match query::distance(&Pose::IDENTITY, &segment, &box_pose, &cuboid) {
        Ok(d) => d.distance as f64,
        // parry supports segment-cuboid; keep a conservative answer should it ever refuse.
        Err(_) => 0.0,
    }
}

/// Signed clearance between two capsules (negative: penetrating).
pub fn capsule_capsule_clearance(c1: &Capsule, c2: &Capsule) -> f64 {
    segment_segment_distance(&c1.a, &c1.b, &c2.a, &c2.b) - c1.radius - c2.radius
}

/// Clearance between a capsule and a box (negative or zero when touching or inside).
pub fn capsule_box_clearance(c: &Capsule, b: &OrientedBox) -> f64 {
    segment_box_distance(&c.a, &c.b, b) - c.radius
}

impl Aabb {
    /// True when the whole capsule lies inside the box.
    pub fn contains_capsule(&self, c: &Capsule) -> bool {
        [c.a, c.b]
            .iter()
            .all(|p| (0..3).all(|k| p[k] - c.radius >= self.min_m[k] && p[k] + c.radius <= self.max_m[k]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distances() {
        let p = |x, y, z| Point3::new(x, y, z);
        // Parallel, offset 1.
        assert!(
            (segment_segment_distance(&p(0., 0., 0.), &p(1., 0., 0.), &p(0., 1., 0.), &p(1., 1., 0.)) - 1.0)
                .abs()
                < 1e-12
        );
        // Crossing at right angles, 0.5 apart in z.
        assert!(
            (segment_segment_distance(&p(-1., 0., 0.), &p(1., 0., 0.), &p(0., -1., 0.5), &p(0., 1., 0.5))
                - 0.5)
                .abs()
                < 1e-12
        );
        // End to end.
        assert!(
            (segment_segment_distance(&p(0., 0., 0.), &p(1., 0., 0.), &p(2., 0., 0.), &p(3., 0., 0.)) - 1.0)
                .abs()
                < 1e-12
        );
    }

    #[test]
    fn box_distances_and_containment() {
        let b = OrientedBox {
            center: Point3::new(0.0, 0.0, 0.0),
            rot: Matrix3::identity(),
            half_extents: Vector3::new(1.0, 1.0, 1.0),
        };
        assert_eq!(point_box_distance(&Point3::new(0.5, 0.2, 0.0), &b), 0.0);
        assert!((point_box_distance(&Point3::new(2.0, 0.0, 0.0), &b) - 1.0).abs() < 1e-12);
        // A segment passing over the box at height 1.5.
        let d = segment_box_distance(&Point3::new(-3.0, 0.0, 1.5), &Point3::new(3.0, 0.0, 1.5), &b);
        assert!((d - 0.5).abs() < 1e-9, "{d}");
        let c = Capsule { a: Point3::new(-3.0, 0.0, 1.5), b: Point3::new(3.0, 0.0, 1.5), radius: 0.6 };
        assert!(capsule_box_clearance(&c, &b) < 0.0);
        let bx = Aabb { min_m: [-1.0; 3], max_m: [1.0; 3] };
        let inside = Capsule { a: Point3::new(0.0, 0.0, -0.5), b: Point3::new(0.0, 0.0, 0.5), radius: 0.4 };
        assert!(bx.contains_capsule(&inside));
        let out = Capsule { radius: 0.6, ..inside };
        assert!(!bx.contains_capsule(&out));
    }
}
