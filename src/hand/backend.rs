//! What the hand routines drive: the small, object-safe [`HandBackend`] trait, and the
//! [`KinematicHand`], a backend without dynamics whose fingertips stop on a rigid
//! [`ContactObject`] and report a spring force.
//!
//! A backend is stepped by its user: `command` sets the target posture, `step(dt)` advances
//! time, `measured` and `fingertip_forces_n` read the state. The simulator's backend
//! (rapier) implements the same trait.

use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::model::{Finger, HandModel};
use super::posture::{HandPosture, N_JOINTS};

/// A hand that can be commanded, stepped and read. Forces are in the order of
/// [`Finger::ALL`] (thumb, index, middle, ring, little), newtons.
pub trait HandBackend {
    /// Sets the posture the hand moves to (the backend clamps it into its limits).
    fn command(&mut self, posture: HandPosture);
    /// The hand's measured posture.
    fn measured(&self) -> HandPosture;
    /// Normal contact force at each fingertip (N); 0 without contact.
    fn fingertip_forces_n(&self) -> [f64; 5];
    /// Advances the hand by `dt_s` seconds.
    fn step(&mut self, dt_s: f64);
    /// The routine that stepped the hand has ended: until the next step, nothing waits for
    /// the hand (a world in lockstep with it goes on without it).
    fn idle(&mut self) {}
}

/// Shape of a [`ContactObject`] in its own frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactShape {
    /// Centred on the object origin.
    Sphere { radius_m: f64 },
    /// Axis along the object's z, centred on its origin, flat caps at +-`half_length_m`.
    Cylinder { radius_m: f64, half_length_m: f64 },
}

/// A rigid object held fixed in the palm frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactObject {
    pub palm_from_object: Isometry3<f64>,
    pub shape: ContactShape,
    /// Contact spring (N/m): force per metre that the commanded fingertip lies beyond where
    /// the object stopped it.
    pub stiffness_n_per_m: f64,
}

impl ContactObject {
    /// Signed distance from a point in the palm frame to the surface (m); negative inside.
    pub fn signed_distance_m(&self, p_palm_m: &Vector3<f64>) -> f64 {
        let p = self.palm_from_object.inverse_transform_point(&Point3::from(*p_palm_m));
        match self.shape {
            ContactShape::Sphere { radius_m } => p.coords.norm() - radius_m,
            ContactShape::Cylinder { radius_m, half_length_m } => {
                let d_r = (p.x * p.x + p.y * p.y).sqrt() - radius_m;
                let d_z = p.z.abs() - half_length_m;
                let outside = (d_r.max(0.0).powi(2) + d_z.max(0.0).powi(2)).sqrt();
                outside + d_r.max(d_z).min(0.0)
            }
        }
    }
}

/// Default contact stiffness of the fingertip pads (N/m): 1 N at 2 mm.
pub const DEFAULT_CONTACT_STIFFNESS_N_PER_M: f64 = 500.0;

/// A kinematic hand: the measured posture follows the commanded one in a straight line at the
/// joints' speed limits (every joint synchronised, so the J1 <= J2 coupling holds throughout).
/// With an object, a fingertip (a sphere of [`Self::fingertip_radius_m`]) that would enter it
/// stops on its surface, and its force is the stiffness times the distance between the
/// commanded fingertip and the stopped one.
#[derive(Debug, Clone)]
pub struct KinematicHand {
    model: HandModel,
    target: HandPosture,
    measured: HandPosture,
    forces_n: [f64; 5],
    pub object: Option<ContactObject>,
    /// Radius of the fingertip pads (m).
    pub fingertip_radius_m: f64,
}

impl KinematicHand {
    /// A hand at `start` (clamped), without an object.
    pub fn new(model: HandModel, start: HandPosture) -> Self {
        let start = start.clamped(&model.limits);
        Self {
            model,
            target: start,
            measured: start,
            forces_n: [0.0; 5],
            object: None,
            fingertip_radius_m: 0.008,
        }
    }

    /// The same hand holding `object` fixed in the palm frame.
    pub fn with_object(mut self, object: ContactObject) -> Self {
        self.object = Some(object);
        self.update_forces();
        self
    }

    pub fn model(&self) -> &HandModel {
        &self.model
    }

    /// The commanded posture (after clamping).
    pub fn target(&self) -> HandPosture {
        self.target
    }

    fn finger_with(&self, base: &HandPosture, from: &HandPosture, finger: Finger) -> HandPosture {
        let mut p = *base;
        for j in finger.joints() {
            p.q_rad[j] = from.q_rad[j];
        }
        p
    }

    /// The posture nearest `p` (in `finger`'s joints) whose fingertip pad touches the
    /// object's surface, within the limits and the coupling; `None` if not found.
    fn project_to_surface(
        &self,
        p: &HandPosture,
        finger: Finger,
        obj: &ContactObject,
    ) -> Option<HandPosture> {
        let pad = self.fingertip_radius_m;
        let joints: Vec<usize> = finger.joints().collect();
        let mut q = *p;
        for _ in 0..8 {
            let d = obj.signed_distance_m(&self.model.fingertip_m(&q, finger));
            if d >= pad - 1e-6 {
                return Some(q);
            }
            let h = 1e-6;
            let mut g = vec![0.0; joints.len()];
            for (k, &j) in joints.iter().enumerate() {
                let mut qh = q;
                qh.q_rad[j] += h;
                g[k] = (obj.signed_distance_m(&self.model.fingertip_m(&qh, finger)) - d) / h;
            }
            let n2: f64 = g.iter().map(|v| v * v).sum();
            if n2 < 1e-12 {
                return None;
            }
            // Aim slightly outside so that clamping does not leave the pad inside.
            let step = (pad + 1e-5 - d) / n2;
            for (k, &j) in joints.iter().enumerate() {
                q.q_rad[j] += step * g[k];
            }
            q = q.clamped(&self.model.limits);
        }
        (obj.signed_distance_m(&self.model.fingertip_m(&q, finger)) >= pad - 1e-6).then_some(q)
    }

    fn update_forces(&mut self) {
        self.forces_n = [0.0; 5];
        let Some(obj) = self.object else { return };
        for f in Finger::ALL {
            let tip = self.model.fingertip_m(&self.measured, f);
            if obj.signed_distance_m(&tip) > self.fingertip_radius_m + 5e-4 {
                continue;
            }
            let commanded = self.model.fingertip_m(&self.target, f);
            self.forces_n[f.index()] = obj.stiffness_n_per_m * (commanded - tip).norm();
        }
    }
}

impl HandBackend for KinematicHand {
    fn command(&mut self, posture: HandPosture) {
        self.target = posture.clamped(&self.model.limits);
    }

    fn measured(&self) -> HandPosture {
        self.measured
    }

    fn fingertip_forces_n(&self) -> [f64; 5] {
        self.forces_n
    }

    fn step(&mut self, dt_s: f64) {
        let old = self.measured;
        let mut s: f64 = 1.0;
        for i in 0..N_JOINTS {
            let d = (self.target.q_rad[i] - old.q_rad[i]).abs();
            if d > 0.0 {
                s = s.min(self.model.max_speed_rad_s[i] * dt_s.max(0.0) / d);
            }
        }
        let mut new = old.lerp(&self.target, s);
        if let Some(obj) = self.object {
            let pad = self.fingertip_radius_m;
            for f in Finger::ALL {
                let cand = self.finger_with(&new, &new, f);
                if obj.signed_distance_m(&self.model.fingertip_m(&cand, f)) >= pad {
                    continue;
                }
                // Slide: the least joint motion (Gauss-Newton on the signed distance) that
                // brings the commanded finger back onto the surface; if that fails, stop
                // where the straight move first touches.
                match self.project_to_surface(&cand, f, &obj) {
                    Some(p) => new = self.finger_with(&new, &p, f),
                    None => {
                        let before = self.finger_with(&new, &old, f);
                        let d_before = obj.signed_distance_m(&self.model.fingertip_m(&before, f));
                        let floor = d_before.min(pad);
                        let (mut lo, mut hi) = (0.0, 1.0);
                        for _ in 0..30 {
                            let mid = 0.5 * (lo + hi);
                            let p = self.finger_with(&new, &before.lerp(&cand, mid), f);
                            if obj.signed_distance_m(&self.model.fingertip_m(&p, f)) < floor {
                                hi = mid;
                            } else {
                                lo = mid;
                            }
                        }
                        new = self.finger_with(&new, &before.lerp(&cand, lo), f);
                    }
                }
            }
        }
        self.measured = new;
        self.update_forces();
    }
}
