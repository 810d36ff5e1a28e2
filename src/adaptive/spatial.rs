//! Quasistatic model of a spatial adaptive hand (Yale OpenHand Model O) holding a sphere.
//!
//! Frames: the hand frame has its origin at the palm centre, +z along the palm normal towards
//! the fingertips; units are metres, radians, newtons. Each finger flexes in its own vertical
//! plane through its base, at azimuth φ about +z (the flexion direction u = (cos φ, sin φ, 0)
//! points inwards); the coupled abduction motor turns the bases of the fingers that have an
//! `abduction_motor` by ±(ratio · motor angle), where the ratio is that motor's `spool_radius_m`
//! read as a gear ratio (1 = direct drive).
//!
//! Unknowns: per finger the proximal and distal flexion q1, q2 and a lateral (out-of-plane)
//! bend β of the distal flexure; the sphere's centre (m) and rotation vector (rad). The
//! equilibrium minimises V = ½ Σ k (q − q_rest)² + ½ Σ k_lat β² subject to, per finger:
//! - tendon: r1 (q1 − rest1) + r2 (q2 − rest2) = r_spool θ_motor,
//! - contact: the sphere touches the plane of the distal pad (distance R along its inner
//!   normal),
//! - rolling without slip, in both tangential directions of the pad.
//!
//! Simplifications against the planar model (and why): rolling of a sphere on a plane is
//! non-holonomic; here it is imposed in its holonomic, first-order form, (s − s0) = R δ_h and
//! (w − w0) = −R δ_e with δ the sphere's rotation relative to the pad since the reference
//! (exact for rotation about one pad axis, path-dependent terms of second order dropped; the
//! references are re-anchored after every step, as in the planar replay). Spin about the
//! contact normal is free (point contact with friction). The lateral flexure bend is what
//! makes the 3-D grasp a mechanism with a well-defined energy minimum: with rigid-plane
//! fingers, 3 tendons + 3 contacts + 6 rolling constraints would fix all 12 coordinates. There
//! is no gravity (the seed's setup holds light objects, 6-18 g). The multipliers are the tendon
//! tensions and the contact forces; stability is the smallest normalised margin of friction
//! cone, pad extent (along and across the pad), joint limits, and the reduced Hessian.

use super::hand_model::{HandKind, HandModel, JointKind};
use super::kkt::{self, EqualityProblem, KktOptions};
use super::planar::SimError;
use nalgebra::{DMatrix, Rotation3, Vector3};

/// Number of unknowns per finger: q1, q2, β, the pad's compression ρ and its shear σ_s, σ_w.
const PER_FINGER: usize = 6;

/// A sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    pub radius_m: f64,
}

/// Pose of the sphere in the hand frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose3 {
    pub position_m: [f64; 3],
    /// Rotation vector (axis · angle, rad) of the sphere from its grasp orientation.
    pub rotation_rad: [f64; 3],
}

/// Hand + sphere configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialState {
    /// Per finger q1, q2 (flexion, rad), β (lateral bend, rad) and ρ (pad compression, m),
    /// finger by finger.
    pub q_rad: Vec<f64>,
    pub object: Pose3,
}

/// The rolling reference of one contact: where on the pad (along s, across w) it was and the
/// sphere's orientation relative to the pad when rolling started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollingRef3 {
    pub s_m: f64,
    pub w_m: f64,
    pub rel: Rotation3<f64>,
}

/// Forces at one contact (N) and where it is on the pad (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce3 {
    pub normal_n: f64,
    /// Tangential force along the pad (s) and across it (w).
    pub tangential_n: [f64; 2],
    pub s_m: f64,
    pub w_m: f64,
}

/// A solved equilibrium.
#[derive(Debug, Clone)]
pub struct SpatialEquilibrium {
    pub state: SpatialState,
    pub contacts: Vec<ContactForce3>,
    pub tendon_tension_n: Vec<f64>,
    pub reduced_hessian_min_eig: f64,
    /// Smallest normalised margin; negative when a condition of a stable grasp fails.
    pub stability: f64,
}

#[derive(Debug, Clone)]
struct Finger3 {
    base: Vector3<f64>,
    azimuth: f64,
    abduction: Option<(usize, f64)>,
    lengths: [f64; 2],
    stiffness: [f64; 2],
    lateral_stiffness: f64,
    tendon_r: [f64; 2],
    rest: [f64; 2],
    limits: [[f64; 2]; 2],
    lateral_limit: f64,
    pad_stiffness: f64,
    pad_shear_stiffness: f64,
    spool_r: f64,
    motor: usize,
    pad_fraction: f64,
    pad_half_width: f64,
}

/// Pad frame of a distal phalanx: joint position and the unit vectors e (along the phalanx,
/// distal), h (across the pad), n (inner normal), with e × h = n.
struct PadFrame {
    joint: Vector3<f64>,
    e: Vector3<f64>,
    h: Vector3<f64>,
    n: Vector3<f64>,
}

/// The spatial hand, ready for simulation.
#[derive(Debug, Clone)]
pub struct SpatialHand {
    fingers: Vec<Finger3>,
    n_motors: usize,
    /// Normalisation ratio (gear) of each abduction motor.
    abduction_ratio: Vec<f64>,
    pub friction: f64,
}

/// Solver options: the 3-D problems carry rotations through finite differences, so the step
/// tolerance is looser than the planar default (1e-10); 1e-8 rad or m is far below anything
/// the tracker or the encoders resolve.
fn kkt_options() -> KktOptions {
    KktOptions { max_iterations: 50, step_tol: 1e-8, ..KktOptions::default() }
}

/// Rotation vector of a rotation, accurate near the identity (`scaled_axis` goes through
/// acos of the trace, which loses half the digits for small angles and stalls Newton).
fn log_rotation(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let v = 0.5 * Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
    let s = v.norm();
    let c = 0.5 * (m.trace() - 1.0);
    let theta = s.atan2(c);
    if s < 1e-12 {
        v
    } else {
        v * (theta / s)
    }
}

fn rotation_of(v: &[f64]) -> Rotation3<f64> {
    Rotation3::new(Vector3::new(v[0], v[1], v[2]))
}

impl SpatialHand {
    /// Builds the model from a `kind: spatial` hand file with two phalanges per finger and a
    /// lateral stiffness on a flexure.
    pub fn new(model: &HandModel) -> Result<Self, SimError> {
        if model.kind != HandKind::Spatial {
            return Err(SimError::NotSpatial(model.hand.clone()));
        }
        let mut fingers = Vec::new();
        for (i, f) in model.fingers.iter().enumerate() {
            if f.phalanges.len() != 2 {
                return Err(SimError::Model(format!(
                    "fingers[{i}] ({}): the spatial model needs exactly 2 phalanges, got {}",
                    f.name,
                    f.phalanges.len()
                )));
            }
            let lateral = f.phalanges.iter().rev().find(|p| p.joint == JointKind::Flexure);
            let Some(lat) = lateral.and_then(|p| p.lateral_stiffness_nm_per_rad.map(|k| (k, p))) else {
                return Err(SimError::Model(format!(
                    "fingers[{i}] ({}): the spatial model needs a flexure phalanx with \
                     lateral_stiffness_nm_per_rad (the out-of-plane bend)",
                    f.name
                )));
            };
            let p = &f.phalanges;
            fingers.push(Finger3 {
                base: Vector3::new(f.base_m[0], f.base_m[1], f.base_m[2]),
                azimuth: f.azimuth_rad,
                abduction: f.abduction_motor.map(|m| (m, f.abduction_sign)),
                lengths: [p[0].length_m, p[1].length_m],
                stiffness: [p[0].stiffness_nm_per_rad, p[1].stiffness_nm_per_rad],
                lateral_stiffness: lat.0,
                tendon_r: [p[0].tendon_radius_m, p[1].tendon_radius_m],
                rest: [p[0].rest_rad, p[1].rest_rad],
                limits: [p[0].limits_rad, p[1].limits_rad],
                lateral_limit: lat.1.lateral_limit_rad.unwrap_or(0.3),
                pad_stiffness: f.pad_stiffness_n_per_m.unwrap_or(1500.0),
                pad_shear_stiffness: f.pad_shear_stiffness_n_per_m.unwrap_or(500.0),
                spool_r: model.motors[f.motor].spool_radius_m,
                motor: f.motor,
                pad_fraction: f.pad_fraction,
                pad_half_width: f.pad_half_width_m.unwrap_or(0.01),
            });
        }
        Ok(Self {
            fingers,
            n_motors: model.motors.len(),
            abduction_ratio: model.motors.iter().map(|m| m.spool_radius_m).collect(),
            friction: model.friction,
        })
    }

    pub fn n_fingers(&self) -> usize {
        self.fingers.len()
    }

    pub fn n_motors(&self) -> usize {
        self.n_motors
    }

    /// Number of finger unknowns (q1, q2, β, ρ, σ_s, σ_w per finger).
    pub fn n_joints(&self) -> usize {
        self.fingers.len() * PER_FINGER
    }

    fn azimuth(&self, f: &Finger3, motors: &[f64]) -> f64 {
        match f.abduction {
            Some((m, sign)) if m < motors.len() => f.azimuth + sign * self.abduction_ratio[m] * motors[m],
            _ => f.azimuth,
        }
    }

    fn pad_frame(&self, i: usize, q: &[f64], motors: &[f64]) -> PadFrame {
        let f = &self.fingers[i];
        let qf = &q[i * PER_FINGER..(i + 1) * PER_FINGER];
        let phi = self.azimuth(f, motors);
        let u = Vector3::new(phi.cos(), phi.sin(), 0.0);
        let z = Vector3::z();
        let psi1 = qf[0];
        let joint = f.base + f.lengths[0] * (psi1.cos() * z + psi1.sin() * u);
        let psi2 = qf[0] + qf[1];
        let e0 = psi2.cos() * z + psi2.sin() * u;
        let n0 = -psi2.sin() * z + psi2.cos() * u;
        let h0 = n0.cross(&e0);
        let (sb, cb) = qf[2].sin_cos();
        PadFrame { joint, e: cb * e0 + sb * h0, h: -sb * e0 + cb * h0, n: n0 }
    }

    /// The pad point (on the distal phalanx at its `pad_fraction`) of finger `i`.
    pub fn pad_point(&self, i: usize, q: &[f64], motors: &[f64]) -> [f64; 3] {
        let fr = self.pad_frame(i, q, motors);
        let p = fr.joint + self.fingers[i].pad_fraction * self.fingers[i].lengths[1] * fr.e;
        [p.x, p.y, p.z]
    }

    /// Joint positions of finger `i` from base to tip (for drawing).
    pub fn finger_points(&self, i: usize, q: &[f64], motors: &[f64]) -> Vec<[f64; 3]> {
        let f = &self.fingers[i];
        let fr = self.pad_frame(i, q, motors);
        let tip = fr.joint + f.lengths[1] * fr.e;
        [f.base, fr.joint, tip].iter().map(|p| [p.x, p.y, p.z]).collect()
    }

    /// Joints of the free fingers under tendon tensions `tension_n` (no contact, β = 0).
    pub fn free_joints(&self, tension_n: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; self.n_joints()];
        for (i, f) in self.fingers.iter().enumerate() {
            for j in 0..2 {
                let v = f.rest[j] + tension_n[i] * f.tendon_r[j] / f.stiffness[j];
                q[i * PER_FINGER + j] = v.clamp(f.limits[j][0], f.limits[j][1]);
            }
        }
        q
    }

    /// Tendon displacement of finger `i` from the spring rest (m).
    pub fn tendon_displacement_m(&self, i: usize, q: &[f64]) -> f64 {
        let f = &self.fingers[i];
        (0..2).map(|j| f.tendon_r[j] * (q[i * PER_FINGER + j] - f.rest[j])).sum()
    }

    /// Motor angles holding joints `q` with taut tendons; abduction motors keep `abduction`.
    pub fn motors_for_joints(&self, q: &[f64], abduction: &[f64]) -> Vec<f64> {
        let mut m = abduction.to_vec();
        m.resize(self.n_motors, 0.0);
        for (i, f) in self.fingers.iter().enumerate() {
            m[f.motor] = self.tendon_displacement_m(i, q) / f.spool_r;
        }
        m
    }

    /// (gap, s, w, relative rotation pad → sphere) of contact `i`.
    fn contact_geometry(
        &self,
        i: usize,
        q: &[f64],
        obj: &Pose3,
        motors: &[f64],
        sphere: &Sphere,
    ) -> (f64, f64, f64, Rotation3<f64>) {
        let fr = self.pad_frame(i, q, motors);
        let p = Vector3::from(obj.position_m);
        let d = p - fr.joint;
        let pad = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[fr.e, fr.h, fr.n]));
        let rel = pad.inverse() * rotation_of(&obj.rotation_rad);
        (d.dot(&fr.n) - sphere.radius_m, d.dot(&fr.e), d.dot(&fr.h), rel)
    }

    /// Rolling references of the current configuration.
    pub fn rolling_refs(&self, state: &SpatialState, motors: &[f64], sphere: &Sphere) -> Vec<RollingRef3> {
        (0..self.fingers.len())
            .map(|i| {
                let (_, s, w, rel) = self.contact_geometry(i, &state.q_rad, &state.object, motors, sphere);
                RollingRef3 { s_m: s, w_m: w, rel }
            })
            .collect()
    }

    /// Solves the equilibrium for motor angles `motors_rad`, warm-started at `guess`.
    pub fn equilibrium(
        &self,
        sphere: &Sphere,
        motors_rad: &[f64],
        guess: &SpatialState,
        refs: &[RollingRef3],
    ) -> Result<SpatialEquilibrium, SimError> {
        if motors_rad.len() != self.n_motors {
            return Err(SimError::MotorCount { expected: self.n_motors, got: motors_rad.len() });
        }
        let problem = SphereProblem {
            hand: self,
            sphere: *sphere,
            motors: motors_rad,
            refs,
            fixed: None,
            tensions: None,
        };
        let mut x0 = guess.q_rad.clone();
        x0.extend(guess.object.position_m);
        x0.extend(guess.object.rotation_rad);
        let sol = kkt::solve(&problem, &x0, None, &kkt_options())?;
        Ok(self.assemble(&problem, &sol))
    }

    /// Grasp closure: the sphere is held at `object` while the tendons pull with `tension_n`;
    /// returns the joints at contact.
    pub fn close_on_fixed_object(
        &self,
        sphere: &Sphere,
        object: Pose3,
        motors_rad: &[f64],
        tension_n: &[f64],
        guess_q: &[f64],
    ) -> Result<Vec<f64>, SimError> {
        let problem = SphereProblem {
            hand: self,
            sphere: *sphere,
            motors: motors_rad,
            refs: &[],
            fixed: Some(object),
            tensions: Some(tension_n),
        };
        Ok(kkt::solve(&problem, guess_q, None, &kkt_options())?.x)
    }

    fn assemble(&self, p: &SphereProblem, sol: &kkt::KktSolution) -> SpatialEquilibrium {
        let nq = self.n_joints();
        let q = sol.x[..nq].to_vec();
        let object = Pose3 {
            position_m: [sol.x[nq], sol.x[nq + 1], sol.x[nq + 2]],
            rotation_rad: [sol.x[nq + 3], sol.x[nq + 4], sol.x[nq + 5]],
        };
        let mut contacts = Vec::new();
        let mut tensions = Vec::new();
        let mut stability = f64::INFINITY;
        for (i, f) in self.fingers.iter().enumerate() {
            let l = &sol.multipliers[i * 4..i * 4 + 4];
            let (tension, normal) = (-l[0], -l[1]);
            let tangential = [-l[2], -l[3]];
            let (_, s, w, _) = self.contact_geometry(i, &q, &object, p.motors, &p.sphere);
            tensions.push(tension);
            contacts.push(ContactForce3 { normal_n: normal, tangential_n: tangential, s_m: s, w_m: w });
            let len = f.lengths[1];
            let mut margin =
                (s / len).min((len - s) / len).min((f.pad_half_width - w.abs()) / f.pad_half_width);
            if normal <= 0.0 || tension < 0.0 {
                margin = margin.min(-1.0);
            } else {
                let mu_fn = self.friction * normal;
                let ft = (tangential[0].powi(2) + tangential[1].powi(2)).sqrt();
                margin = margin.min((mu_fn - ft) / mu_fn);
            }
            for j in 0..2 {
                let qj = q[i * PER_FINGER + j];
                let [lo, hi] = f.limits[j];
                margin = margin.min((qj - lo).min(hi - qj) / (hi - lo));
            }
            let b = q[i * PER_FINGER + 2];
            margin = margin.min((f.lateral_limit - b.abs()) / f.lateral_limit);
            stability = stability.min(margin);
        }
        if sol.reduced_hessian_min_eig.is_nan() || sol.reduced_hessian_min_eig <= 0.0 {
            stability = stability.min(-1.0);
        }
        SpatialEquilibrium {
            state: SpatialState { q_rad: q, object },
            contacts,
            tendon_tension_n: tensions,
            reduced_hessian_min_eig: sol.reduced_hessian_min_eig,
            stability,
        }
    }
}

/// The constrained energy problem of the hand and sphere.
struct SphereProblem<'a> {
    hand: &'a SpatialHand,
    sphere: Sphere,
    motors: &'a [f64],
    refs: &'a [RollingRef3],
    /// Grasp closure mode: sphere fixed, tendon loads given, only contacts constrained.
    fixed: Option<Pose3>,
    tensions: Option<&'a [f64]>,
}

impl SphereProblem<'_> {
    fn object(&self, x: &[f64]) -> Pose3 {
        match self.fixed {
            Some(o) => o,
            None => {
                let nq = self.hand.n_joints();
                Pose3 {
                    position_m: [x[nq], x[nq + 1], x[nq + 2]],
                    rotation_rad: [x[nq + 3], x[nq + 4], x[nq + 5]],
                }
            }
        }
    }
}

impl EqualityProblem for SphereProblem<'_> {
    fn dim(&self) -> usize {
        self.hand.n_joints() + if self.fixed.is_some() { 0 } else { 6 }
    }

    fn n_constraints(&self) -> usize {
        self.hand.fingers.len() * if self.fixed.is_some() { 1 } else { 4 }
    }

    fn energy_gradient(&self, x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        for (i, f) in self.hand.fingers.iter().enumerate() {
            let o = i * PER_FINGER;
            for j in 0..2 {
                g[o + j] = f.stiffness[j] * (x[o + j] - f.rest[j]);
                if let Some(t) = self.tensions {
                    g[o + j] -= t[i] * f.tendon_r[j];
                }
            }
            g[o + 2] = f.lateral_stiffness * x[o + 2];
            g[o + 3] = f.pad_stiffness * x[o + 3];
            g[o + 4] = f.pad_shear_stiffness * x[o + 4];
            g[o + 5] = f.pad_shear_stiffness * x[o + 5];
        }
    }

    fn energy_hessian(&self, _x: &[f64], h: &mut DMatrix<f64>) {
        h.fill(0.0);
        for (i, f) in self.hand.fingers.iter().enumerate() {
            let o = i * PER_FINGER;
            h[(o, o)] = f.stiffness[0];
            h[(o + 1, o + 1)] = f.stiffness[1];
            h[(o + 2, o + 2)] = f.lateral_stiffness;
            h[(o + 3, o + 3)] = f.pad_stiffness;
            h[(o + 4, o + 4)] = f.pad_shear_stiffness;
            h[(o + 5, o + 5)] = f.pad_shear_stiffness;
        }
    }

    fn constraints(&self, x: &[f64], c: &mut [f64]) {
        let obj = self.object(x);
        let q = &x[..self.hand.n_joints()];
        for (i, f) in self.hand.fingers.iter().enumerate() {
            let (gap, s, w, rel) = self.hand.contact_geometry(i, q, &obj, self.motors, &self.sphere);
            let gap = gap + q[i * PER_FINGER + 3];
            if self.fixed.is_some() {
                c[i] = gap;
                continue;
            }
            let r = &self.refs[i];
            let delta = log_rotation(&(rel * r.rel.inverse()));
            let big_r = self.sphere.radius_m;
            c[4 * i] = self.hand.tendon_displacement_m(i, q) - f.spool_r * self.motors[f.motor];
            c[4 * i + 1] = gap;
            let o = i * PER_FINGER;
            c[4 * i + 2] = (s - r.s_m) - big_r * delta.y - q[o + 4];
            c[4 * i + 3] = (w - r.w_m) + big_r * delta.x - q[o + 5];
        }
    }

    fn max_step(&self, i: usize) -> f64 {
        let nq = self.hand.n_joints();
        if i < nq && i % PER_FINGER >= 3 {
            0.002
        } else if i < nq || i >= nq + 3 {
            0.2
        } else {
            0.01
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::grasp::grasp_start_spatial;
    use crate::adaptive::hand_model::HandModel;

    fn hand() -> (HandModel, SpatialHand) {
        let m = HandModel::load_named(&HandModel::default_dir(), "model_o").unwrap();
        let h = SpatialHand::new(&m).unwrap();
        (m, h)
    }

    /// The multipliers are forces: they balance on the free sphere (no gravity).
    #[test]
    fn contact_forces_balance_and_motors_move_the_sphere() {
        let (m, h) = hand();
        let sphere = Sphere { radius_m: 0.02 };
        let g = grasp_start_spatial(&h, &sphere, m.grasp_preload_n).unwrap();
        assert!(g.equilibrium.stability > 0.0, "{}", g.equilibrium.stability);
        // One exploration step (0.04 rad), references re-anchored as the explorer does.
        let mut motors = g.motors_rad.clone();
        motors[0] += 0.04;
        motors[1] -= 0.02;
        motors[3] += 0.03;
        let eq = h.equilibrium(&sphere, &motors, &g.equilibrium.state, &g.refs).unwrap();
        let mut f = Vector3::zeros();
        let mut tq = Vector3::zeros();
        let mut scale = 0.0;
        let p = Vector3::from(eq.state.object.position_m);
        for (i, c) in eq.contacts.iter().enumerate() {
            let fr = h.pad_frame(i, &eq.state.q_rad, &motors);
            let fi = c.normal_n * fr.n + c.tangential_n[0] * fr.e + c.tangential_n[1] * fr.h;
            f += fi;
            tq += (-sphere.radius_m * fr.n).cross(&fi);
            scale += sphere.radius_m * fi.norm();
        }
        assert!(f.norm() < 1e-6, "net force {f:?}");
        // Rolling is imposed to first order in the rotation since the reference, so the
        // torques balance up to that approximation.
        assert!(tq.norm() < 0.05 * scale, "net torque {tq:?} against {scale}");
        let moved = (p - Vector3::from(g.equilibrium.state.object.position_m)).norm();
        assert!(moved > 2e-4, "sphere moved {moved} m");
        for (i, t) in eq.tendon_tension_n.iter().enumerate() {
            assert!(*t > 0.0, "tendon {i}: {t}");
            let u = h.tendon_displacement_m(i, &eq.state.q_rad);
            assert!((u - h.fingers[i].spool_r * motors[h.fingers[i].motor]).abs() < 1e-9);
        }
    }

    #[test]
    fn planar_hand_is_refused() {
        let m = HandModel::load_named(&HandModel::default_dir(), "t42_pp").unwrap();
        assert!(matches!(SpatialHand::new(&m), Err(SimError::NotSpatial(_))));
    }
}
