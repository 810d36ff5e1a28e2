//! The grasp start of the seed (task-specific-models.txt, Sec. II-B): the wrist offset from
//! equal motor loads, closing on the object, and the contact-centroid quality Q_DC.
//!
//! 1. Increase an equal tendon load on every finger of the free hand until the distance between
//!    the finger pads equals the object diameter; the pads' midpoint gives the wrist offset
//!    (object centre from the palm along +y, hand frame).
//! 2. With the object held there (by the positioning frame of the setup), apply that load plus
//!    the hand's preload; the fingers close onto the object. The motor angles that hold this
//!    configuration are the grasp's motor positions.
//! 3. Release the object: the equilibrium under motor position control is the start of every
//!    manipulation. Q_DC = ‖o_cc − o_gc‖, contact centroid to object centre (0 is optimal).

use super::planar::{Disc, Equilibrium, PlanarHand, PlanarState, Pose2, RollingRef, SimError};
use super::spatial::{Pose3, RollingRef3, SpatialEquilibrium, SpatialHand, SpatialState, Sphere};

#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum GraspError {
    #[error("grasp start needs a two-finger planar hand, this one has {0} fingers")]
    FingerCount(usize),
    #[error("object diameter {diameter_m} m does not fit between the open fingers (pads {open_m} m apart)")]
    TooLarge { diameter_m: f64, open_m: f64 },
    #[error("object diameter {diameter_m} m is smaller than the closed fingers can reach")]
    TooSmall { diameter_m: f64 },
    #[error("grasp closure failed: {0}")]
    Sim(#[from] SimError),
    #[error("the released grasp is not stable (stability {0:.3})")]
    Unstable(f64),
}

/// A secured grasp, the start of every manipulation trial.
#[derive(Debug, Clone)]
pub struct GraspStart {
    /// Equal tendon load at which the pads are one diameter apart (N).
    pub contact_load_n: f64,
    /// Object centre from the palm along +y of the hand frame (m).
    pub wrist_offset_m: f64,
    pub motors_rad: Vec<f64>,
    pub equilibrium: Equilibrium,
    pub refs: Vec<RollingRef>,
    /// ‖contact centroid − object centre‖ (m).
    pub q_dc_m: f64,
}

fn pad_distance(hand: &PlanarHand, tension: f64) -> f64 {
    let q = hand.free_joints(&vec![tension; hand.n_fingers()]);
    let a = hand.pad_point(0, &q);
    let b = hand.pad_point(1, &q);
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Contact-centroid quality Q_DC (m).
pub fn q_dc(eq: &Equilibrium) -> f64 {
    let n = eq.contacts.len() as f64;
    let cx = eq.contacts.iter().map(|c| c.point_m[0]).sum::<f64>() / n;
    let cy = eq.contacts.iter().map(|c| c.point_m[1]).sum::<f64>() / n;
    ((cx - eq.state.object.x_m).powi(2) + (cy - eq.state.object.y_m).powi(2)).sqrt()
}

/// Computes the grasp start for a disc of `disc.radius_m`.
pub fn grasp_start(hand: &PlanarHand, disc: &Disc, preload_n: f64) -> Result<GraspStart, GraspError> {
    if hand.n_fingers() != 2 {
        return Err(GraspError::FingerCount(hand.n_fingers()));
    }
    let d = 2.0 * disc.radius_m;
    let open = pad_distance(hand, 0.0);
    if open < d {
        return Err(GraspError::TooLarge { diameter_m: d, open_m: open });
    }
    // Pad distance falls as the load rises until the fingers cross or hit their limits.
    let (mut lo, mut hi) = (0.0, 0.5);
    while pad_distance(hand, hi) > d {
        hi *= 2.0;
        if hi > 1e4 {
            return Err(GraspError::TooSmall { diameter_m: d });
        }
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if pad_distance(hand, mid) > d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let load = 0.5 * (lo + hi);
    let q_touch = hand.free_joints(&[load, load]);
    let a = hand.pad_point(0, &q_touch);
    let b = hand.pad_point(1, &q_touch);
    let centre = Pose2 { x_m: 0.5 * (a[0] + b[0]), y_m: 0.5 * (a[1] + b[1]), theta_rad: 0.0 };
    let t = load + preload_n;
    let q = hand.close_on_fixed_object(disc, centre, &[t, t], &q_touch)?;
    let motors = hand.motors_for_joints(&q);
    let held = PlanarState { q_rad: q, object: centre };
    let refs = hand.rolling_refs(&held, disc);
    let eq = hand.equilibrium(disc, &motors, &held, &refs, &[true, true])?;
    if eq.stability <= 0.0 {
        return Err(GraspError::Unstable(eq.stability));
    }
    let refs = hand.rolling_refs(&eq.state, disc);
    Ok(GraspStart {
        contact_load_n: load,
        wrist_offset_m: centre.y_m,
        motors_rad: motors,
        q_dc_m: q_dc(&eq),
        equilibrium: eq,
        refs,
    })
}

/// A secured grasp of a sphere by a spatial hand, the start of every manipulation trial.
#[derive(Debug, Clone)]
pub struct SpatialGraspStart {
    /// Equal tendon load at which the free pads are one radius from the palm axis (N).
    pub contact_load_n: f64,
    /// Sphere centre height above the palm (m).
    pub wrist_offset_m: f64,
    /// Tendon motors from the closure; abduction motors at 0 (the azimuths of the hand file).
    pub motors_rad: Vec<f64>,
    pub equilibrium: SpatialEquilibrium,
    pub refs: Vec<RollingRef3>,
    /// ‖contact centroid − sphere centre‖ (m).
    pub q_dc_m: f64,
}

/// Signed distance, averaged over the fingers, between the sphere surface and the pad planes
/// for a sphere on the palm axis at the pads' height (m; > 0 while the pads are still apart).
fn pad_clearance(hand: &SpatialHand, tension: f64, axis: [f64; 2], radius_m: f64) -> (f64, [f64; 3]) {
    let n = hand.n_fingers();
    let q = hand.free_joints(&vec![tension; n]);
    let motors = vec![0.0; hand.n_motors()];
    let pads: Vec<[f64; 3]> = (0..n).map(|i| hand.pad_point(i, &q, &motors)).collect();
    let z = pads.iter().map(|p| p[2]).sum::<f64>() / n as f64;
    let centre = [axis[0], axis[1], z];
    let d =
        pads.iter().map(|p| ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)).sqrt()).sum::<f64>()
            / n as f64;
    (d - radius_m, centre)
}

/// The grasp start of a spatial hand (the planar procedure in 3-D): equal tendon loads close
/// the free fingers until their pads are, on average, one radius from the palm axis (through
/// the centroid of the finger bases); the sphere is held there while load + preload close the
/// fingers onto it; then it is released under motor position control.
pub fn grasp_start_spatial(
    hand: &SpatialHand,
    sphere: &Sphere,
    preload_n: f64,
) -> Result<SpatialGraspStart, GraspError> {
    let n = hand.n_fingers();
    let zero_motors = vec![0.0; hand.n_motors()];
    let q0 = hand.free_joints(&vec![0.0; n]);
    let q1 = hand.free_joints(&vec![1.0; n]);
    // The palm axis: the point closest (least squares) to every finger's flexion line, seen
    // from above.
    let mut a = nalgebra::Matrix2::<f64>::zeros();
    let mut b = nalgebra::Vector2::<f64>::zeros();
    for i in 0..n {
        let base = hand.finger_points(i, &q0, &zero_motors)[0];
        let tip = hand.finger_points(i, &q1, &zero_motors)[2];
        let u = nalgebra::Vector2::new(tip[0] - base[0], tip[1] - base[1]).normalize();
        let proj = nalgebra::Matrix2::identity() - u * u.transpose();
        a += proj;
        b += proj * nalgebra::Vector2::new(base[0], base[1]);
    }
    let c = a.try_inverse().map(|inv| inv * b).unwrap_or_else(nalgebra::Vector2::zeros);
    let axis = [c.x, c.y];
    let r = sphere.radius_m;
    let (open, _) = pad_clearance(hand, 0.0, axis, r);
    if open < 0.0 {
        return Err(GraspError::TooLarge { diameter_m: 2.0 * r, open_m: 2.0 * (open + r) });
    }
    let (mut lo, mut hi) = (0.0, 0.5);
    while pad_clearance(hand, hi, axis, r).0 > 0.0 {
        hi *= 2.0;
        if hi > 1e4 {
            return Err(GraspError::TooSmall { diameter_m: 2.0 * r });
        }
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if pad_clearance(hand, mid, axis, r).0 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let load = 0.5 * (lo + hi);
    let (_, centre) = pad_clearance(hand, load, axis, r);
    let q_touch = hand.free_joints(&vec![load; n]);
    let held_pose = Pose3 { position_m: centre, rotation_rad: [0.0; 3] };
    let t = vec![load + preload_n; n];
    let q = hand.close_on_fixed_object(sphere, held_pose, &zero_motors, &t, &q_touch)?;
    let motors = hand.motors_for_joints(&q, &zero_motors);
    let held = SpatialState { q_rad: q, object: held_pose };
    let refs = hand.rolling_refs(&held, &motors, sphere);
    let eq = hand.equilibrium(sphere, &motors, &held, &refs)?;
    if eq.stability <= 0.0 {
        return Err(GraspError::Unstable(eq.stability));
    }
    let refs = hand.rolling_refs(&eq.state, &motors, sphere);
    let p = eq.state.object.position_m;
    // Contact points: the sphere surface towards each pad.
    let mut cc = [0.0; 3];
    for i in 0..n {
        let pad = hand.pad_point(i, &eq.state.q_rad, &motors);
        let d = [pad[0] - p[0], pad[1] - p[1], pad[2] - p[2]];
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-12);
        for k in 0..3 {
            cc[k] += (p[k] + r * d[k] / l) / n as f64;
        }
    }
    let q_dc = ((cc[0] - p[0]).powi(2) + (cc[1] - p[1]).powi(2) + (cc[2] - p[2]).powi(2)).sqrt();
    Ok(SpatialGraspStart {
        contact_load_n: load,
        wrist_offset_m: p[2],
        motors_rad: motors,
        q_dc_m: q_dc,
        equilibrium: eq,
        refs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::hand_model::HandModel;

    fn t42() -> PlanarHand {
        let m = HandModel::load_named(&HandModel::default_dir(), "t42_pp").unwrap();
        PlanarHand::new(&m).unwrap()
    }

    #[test]
    fn symmetric_grasp_is_centred_and_pressing() {
        let hand = t42();
        let disc = Disc { radius_m: 0.015 };
        let g = grasp_start(&hand, &disc, 2.0).unwrap();
        let eq = &g.equilibrium;
        assert!(eq.state.object.x_m.abs() < 1e-6, "{:?}", eq.state.object);
        assert!(g.wrist_offset_m > 0.05 && g.wrist_offset_m < 0.12, "{}", g.wrist_offset_m);
        for c in &eq.contacts {
            assert!(c.normal_n > 0.0, "{c:?}");
            assert!(c.tangential_n.abs() <= 0.6 * c.normal_n, "{c:?}");
        }
        assert!(g.q_dc_m < 0.01, "{}", g.q_dc_m);
        assert!((g.motors_rad[0] - g.motors_rad[1]).abs() < 1e-6);
        assert!(eq.tendon_tension_n.iter().all(|t| *t > 0.0));
    }

    #[test]
    fn object_too_large_is_an_error() {
        let hand = t42();
        let err = grasp_start(&hand, &Disc { radius_m: 0.2 }, 2.0).unwrap_err();
        assert!(matches!(err, GraspError::TooLarge { .. }), "{err}");
    }
}
