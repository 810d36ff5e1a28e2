//! Quasistatic model of a planar adaptive hand (T42 variants, P3) holding a disc.
//!
//! Joints are pins, or flexures: with `flexure_length_m` a flexure bends with constant
//! curvature over its length (the smooth-curvature model of Odhner and Dollar at its lowest
//! order: one coordinate, the bend angle, energy ½ k φ² with k = EI / L), so the phalanx after it
//! both turns and shifts; without it the flexure is lumped into a pin at the phalanx base.
//!
//! Unknowns: the finger joint angles q (flexion, rad) and the object pose (x_m, y_m, theta_rad)
//! in the hand frame (origin at the palm centre, +y towards the fingertips). The equilibrium
//! minimises the joint spring energy V(q) = ½ Σ k (q − q_rest)² subject to, per finger:
//! - tendon: Σ r_j q_j = r_spool θ_motor (motor position control, tendon taut),
//! - contact: the disc touches the inner side of the distal phalanx,
//! - rolling: the disc rolls on the phalanx without slip (holonomic for a disc on a line).
//!
//! The Lagrange multipliers are the tendon tensions and the normal and tangential contact
//! forces. An equilibrium is stable when the reduced Hessian is positive definite, every normal
//! force pushes, every tendon pulls, every tangential force lies inside the friction cone and the
//! contacts stay on the phalanges; [`Equilibrium::stability`] is the smallest normalised margin.

use super::hand_model::{HandKind, HandModel, JointKind, Side};
use super::kkt::{self, EqualityProblem, KktOptions};
use nalgebra::DMatrix;
use std::f64::consts::FRAC_PI_2;

/// Planar object pose in the hand frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Pose2 {
    pub x_m: f64,
    pub y_m: f64,
    pub theta_rad: f64,
}

/// A cylinder seen end-on: a disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    pub radius_m: f64,
}

/// The rolling reference of one contact: where on the phalanx it was, and the disc angle
/// relative to the phalanx, when rolling started (re-anchored after a slip).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RollingRef {
    pub s_m: f64,
    pub rel_rad: f64,
}

/// Hand + object configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarState {
    /// Joint flexion angles, finger by finger, proximal first.
    pub q_rad: Vec<f64>,
    pub object: Pose2,
}

/// Forces and margins at one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// Normal force pushing the object (N, > 0 when pressing).
    pub normal_n: f64,
    /// Tangential force along the phalanx (N).
    pub tangential_n: f64,
    /// Contact location along the distal phalanx from its joint (m).
    pub s_m: f64,
    /// Contact point in the hand frame (m).
    pub point_m: [f64; 2],
    /// Whether rolling (no slip) was enforced.
    pub rolling: bool,
}

/// A solved equilibrium.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    pub state: PlanarState,
    pub contacts: Vec<ContactForce>,
    /// Tendon tensions (N), finger by finger.
    pub tendon_tension_n: Vec<f64>,
    pub reduced_hessian_min_eig: f64,
    /// Smallest normalised margin (friction cone, contact on the pad, joint limits), negative
    /// when a condition of a stable grasp fails.
    pub stability: f64,
}

#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SimError {
    #[error("hand '{0}' is not planar")]
    NotPlanar(String),
    #[error("hand '{0}' is not spatial")]
    NotSpatial(String),
    #[error("hand model: {0}")]
    Model(String),
    #[error("expected {expected} motor positions, got {got}")]
    MotorCount { expected: usize, got: usize },
    #[error("equilibrium solver failed: {0}")]
    Solver(#[from] kkt::KktError),
}

/// Precomputed finger data.
#[derive(Debug, Clone)]
struct FingerGeom {
    base: [f64; 2],
    /// −1 for a left finger (flexes clockwise), +1 for a right finger.
    sign: f64,
    lengths: Vec<f64>,
    stiffness: Vec<f64>,
    tendon_r: Vec<f64>,
    rest: Vec<f64>,
    limits: Vec<[f64; 2]>,
    /// Length of each joint's constant-curvature flexure (0 for pins and lumped flexures).
    flexure_length: Vec<f64>,
    spool_r: f64,
    motor: usize,
    q_offset: usize,
}

/// The planar hand, ready for simulation.
#[derive(Debug, Clone)]
pub struct PlanarHand {
    fingers: Vec<FingerGeom>,
    n_joints: usize,
    n_motors: usize,
    pub friction: f64,
    pad_fraction: Vec<f64>,
}

/// Chord of a constant-curvature arc of length `l` that starts at angle `psi0` and turns by
/// `phi` (the smooth-curvature flexure model at order zero).
fn arc_chord(psi0: f64, phi: f64, l: f64) -> [f64; 2] {
    if phi.abs() < 1e-6 {
        let m = psi0 + 0.5 * phi;
        return [l * m.cos(), l * m.sin()];
    }
    [l / phi * ((psi0 + phi).sin() - psi0.sin()), l / phi * (psi0.cos() - (psi0 + phi).cos())]
}

/// Walks finger `f` at joints `q`: for every phalanx the point where its rigid part would
/// start if it reached back to the joint (the joint itself for a pin; for a flexure of length
/// L, the end of the bent flexure moved back by L along the phalanx, so that positions along
/// the phalanx keep their meaning), and its absolute angle.
fn phalanx_frames(f: &FingerGeom, q: &[f64]) -> Vec<([f64; 2], f64)> {
    let mut p = f.base;
    let mut psi = FRAC_PI_2;
    let mut out = Vec::with_capacity(f.lengths.len());
    for (j, qj) in q.iter().enumerate() {
        let phi = f.sign * qj;
        let lf = f.flexure_length[j];
        let c = arc_chord(psi, phi, lf);
        psi += phi;
        let origin = [p[0] + c[0] - lf * psi.cos(), p[1] + c[1] - lf * psi.sin()];
        out.push((origin, psi));
        p = [origin[0] + f.lengths[j] * psi.cos(), origin[1] + f.lengths[j] * psi.sin()];
    }
    out
}

/// Origin (see [`phalanx_frames`]) and absolute angle of the distal phalanx.
fn distal_frame(f: &FingerGeom, q: &[f64]) -> ([f64; 2], f64) {
    *phalanx_frames(f, q).last().expect("fingers have phalanges")
}

impl PlanarHand {
    pub fn new(model: &HandModel) -> Result<Self, SimError> {
        if model.kind != HandKind::Planar {
            return Err(SimError::NotPlanar(model.hand.clone()));
        }
        let mut off = 0;
        let fingers: Vec<FingerGeom> = model
            .fingers
            .iter()
            .map(|f| {
                let g = FingerGeom {
                    base: [f.base_m[0], f.base_m[1]],
                    sign: match f.side {
                        Some(Side::Right) => 1.0,
                        _ => -1.0,
                    },
                    lengths: f.phalanges.iter().map(|p| p.length_m).collect(),
                    stiffness: f.phalanges.iter().map(|p| p.stiffness_nm_per_rad).collect(),
                    tendon_r: f.phalanges.iter().map(|p| p.tendon_radius_m).collect(),
                    rest: f.phalanges.iter().map(|p| p.rest_rad).collect(),
                    limits: f.phalanges.iter().map(|p| p.limits_rad).collect(),
                    flexure_length: f
                        .phalanges
                        .iter()
                        .map(|p| {
                            if p.joint == JointKind::Flexure {
                                p.flexure_length_m.unwrap_or(0.0)
                            } else {
                                0.0
                            }
                        })
                        .collect(),
                    spool_r: model.motors[f.motor].spool_radius_m,
                    motor: f.motor,
                    q_offset: off,
                };
                off += g.lengths.len();
                g
            })
            .collect();
        Ok(Self {
            n_joints: off,
            n_motors: model.motors.len(),
            friction: model.friction,
            pad_fraction: model.fingers.iter().map(|f| f.pad_fraction).collect(),
            fingers,
        })
    }

    pub fn n_joints(&self) -> usize {
        self.n_joints
    }

    pub fn n_motors(&self) -> usize {
        self.n_motors
    }

    pub fn n_fingers(&self) -> usize {
        self.fingers.len()
    }

    /// Joint angles of a free finger pulled by tendon tension `tension_n` (no contact).
    pub fn free_joints(&self, tension_n: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; self.n_joints];
        for (i, f) in self.fingers.iter().enumerate() {
            for j in 0..f.lengths.len() {
                let v = f.rest[j] + tension_n[i] * f.tendon_r[j] / f.stiffness[j];
                q[f.q_offset + j] = v.clamp(f.limits[j][0], f.limits[j][1]);
            }
        }
        q
    }

    /// Tendon displacement pulled in by finger `i` at joints `q`, from the spring rest (m).
    pub fn tendon_displacement_m(&self, i: usize, q: &[f64]) -> f64 {
        let f = &self.fingers[i];
        (0..f.lengths.len()).map(|j| f.tendon_r[j] * (q[f.q_offset + j] - f.rest[j])).sum()
    }

    /// Motor angles that hold joints `q` with taut tendons.
    pub fn motors_for_joints(&self, q: &[f64]) -> Vec<f64> {
        let mut m = vec![0.0; self.n_motors];
        for (i, f) in self.fingers.iter().enumerate() {
            m[f.motor] = self.tendon_displacement_m(i, q) / f.spool_r;
        }
        m
    }

    /// The pad point (on the distal phalanx at `pad_fraction`) of finger `i`.
    pub fn pad_point(&self, i: usize, q: &[f64]) -> [f64; 2] {
        let f = &self.fingers[i];
        let qf = &q[f.q_offset..f.q_offset + f.lengths.len()];
        let (p, psi) = distal_frame(f, qf);
        let s = self.pad_fraction[i] * f.lengths[f.lengths.len() - 1];
        [p[0] + s * psi.cos(), p[1] + s * psi.sin()]
    }

    /// Joint positions of finger `i` from base to tip (for drawing).
    pub fn finger_points(&self, i: usize, q: &[f64]) -> Vec<[f64; 2]> {
        let f = &self.fingers[i];
        let qf = &q[f.q_offset..f.q_offset + f.lengths.len()];
        let mut pts = vec![f.base];
        for (j, (o, psi)) in phalanx_frames(f, qf).into_iter().enumerate() {
            pts.push([o[0] + f.lengths[j] * psi.cos(), o[1] + f.lengths[j] * psi.sin()]);
        }
        pts
    }

    /// Contact geometry of finger `i`: (signed gap, s along the distal phalanx, disc angle
    /// relative to the phalanx, contact point). The inner normal is n = sign · rot90(e).
    fn contact_geometry(&self, i: usize, q: &[f64], obj: &Pose2, disc: &Disc) -> (f64, f64, f64, [f64; 2]) {
        let f = &self.fingers[i];
        let qf = &q[f.q_offset..f.q_offset + f.lengths.len()];
        let (p, psi) = distal_frame(f, qf);
        let e = [psi.cos(), psi.sin()];
        // Inner normal: towards the palm centre side of the phalanx.
        let n = [-f.sign * e[1], f.sign * e[0]];
        let d = [obj.x_m - p[0], obj.y_m - p[1]];
        let gap = d[0] * n[0] + d[1] * n[1] - disc.radius_m;
        let s = d[0] * e[0] + d[1] * e[1];
        let point = [obj.x_m - disc.radius_m * n[0], obj.y_m - disc.radius_m * n[1]];
        (gap, s, obj.theta_rad - psi, point)
    }

    /// Rolling reference for the current configuration.
    pub fn rolling_refs(&self, state: &PlanarState, disc: &Disc) -> Vec<RollingRef> {
        (0..self.fingers.len())
            .map(|i| {
                let (_, s, rel, _) = self.contact_geometry(i, &state.q_rad, &state.object, disc);
                RollingRef { s_m: s, rel_rad: rel }
            })
            .collect()
    }

    /// Solves the equilibrium for motor angles `motors_rad`, warm-started at `guess`.
    /// `rolling[i] = false` lets contact `i` slide freely (a slip step).
    pub fn equilibrium(
        &self,
        disc: &Disc,
        motors_rad: &[f64],
        guess: &PlanarState,
        refs: &[RollingRef],
        rolling: &[bool],
    ) -> Result<Equilibrium, SimError> {
        if motors_rad.len() != self.n_motors {
            return Err(SimError::MotorCount { expected: self.n_motors, got: motors_rad.len() });
        }
        let problem = GraspProblem {
            hand: self,
            disc: *disc,
            motors: motors_rad,
            refs,
            rolling,
            fixed_object: None,
            tensions: None,
        };
        let mut x0 = guess.q_rad.clone();
        x0.extend([guess.object.x_m, guess.object.y_m, guess.object.theta_rad]);
        let sol = kkt::solve(&problem, &x0, None, &KktOptions::default())?;
        Ok(self.assemble(&problem, &sol))
    }

    /// Grasp closure: the object is held at `object` (by the positioning frame) while the
    /// tendons pull with `tension_n`; returns the joint angles at contact.
    pub fn close_on_fixed_object(
        &self,
        disc: &Disc,
        object: Pose2,
        tension_n: &[f64],
        guess_q: &[f64],
    ) -> Result<Vec<f64>, SimError> {
        let problem = GraspProblem {
            hand: self,
            disc: *disc,
            motors: &[],
            refs: &[],
            rolling: &[],
            fixed_object: Some(object),
            tensions: Some(tension_n),
        };
        let sol = kkt::solve(&problem, guess_q, None, &KktOptions::default())?;
        Ok(sol.x)
    }

    fn assemble(&self, p: &GraspProblem, sol: &kkt::KktSolution) -> Equilibrium {
        let nq = self.n_joints;
        let q = sol.x[..nq].to_vec();
        let object = Pose2 { x_m: sol.x[nq], y_m: sol.x[nq + 1], theta_rad: sol.x[nq + 2] };
        let mut contacts = Vec::new();
        let mut tensions = Vec::new();
        let mut stability = f64::INFINITY;
        let mut idx = 0;
        for (i, f) in self.fingers.iter().enumerate() {
            let lam_t = sol.multipliers[idx];
            let lam_n = sol.multipliers[idx + 1];
            let rolling = p.rolling[i];
            let lam_r = if rolling { sol.multipliers[idx + 2] } else { 0.0 };
            idx += if rolling { 3 } else { 2 };
            // ∇V + Jᵀλ = 0: the tendon pulls with T = −λ, the phalanx pushes with −λ_n along
            // the inner normal (the contact constraint is gap = 0 with gap along n).
            let tension = -lam_t;
            let normal = -lam_n;
            let tangential = -lam_r;
            let (_, s, _, point) = self.contact_geometry(i, &q, &object, &p.disc);
            tensions.push(tension);
            contacts.push(ContactForce {
                normal_n: normal,
                tangential_n: tangential,
                s_m: s,
                point_m: point,
                rolling,
            });
            let l = f.lengths[f.lengths.len() - 1];
            let mut margin = (s / l).min((l - s) / l);
            if normal <= 0.0 || tension < 0.0 {
                margin = margin.min(-1.0);
            } else if rolling {
                let mu_fn = self.friction * normal;
                margin = margin.min((mu_fn - tangential.abs()) / mu_fn);
            }
            for j in 0..f.lengths.len() {
                let qj = q[f.q_offset + j];
                let [lo, hi] = f.limits[j];
                margin = margin.min((qj - lo).min(hi - qj) / (hi - lo));
            }
            stability = stability.min(margin);
        }
        if sol.reduced_hessian_min_eig.is_nan() || sol.reduced_hessian_min_eig <= 0.0 {
            stability = stability.min(-1.0);
        }
        Equilibrium {
            state: PlanarState { q_rad: q, object },
            contacts,
            tendon_tension_n: tensions,
            reduced_hessian_min_eig: sol.reduced_hessian_min_eig,
            stability,
        }
    }
}

/// The constrained energy problem handed to the KKT solver.
struct GraspProblem<'a> {
    hand: &'a PlanarHand,
    disc: Disc,
    motors: &'a [f64],
    refs: &'a [RollingRef],
    rolling: &'a [bool],
    /// Grasp closure mode: object fixed, tendon loads given, only contacts constrained.
    fixed_object: Option<Pose2>,
    tensions: Option<&'a [f64]>,
}

impl EqualityProblem for GraspProblem<'_> {
    fn dim(&self) -> usize {
        self.hand.n_joints + if self.fixed_object.is_some() { 0 } else { 3 }
    }

    fn n_constraints(&self) -> usize {
        if self.fixed_object.is_some() {
            return self.hand.fingers.len();
        }
        self.rolling.iter().map(|r| if *r { 3 } else { 2 }).sum()
    }

    fn energy_gradient(&self, x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        for (i, f) in self.hand.fingers.iter().enumerate() {
            for j in 0..f.lengths.len() {
                let k = f.q_offset + j;
                g[k] = f.stiffness[j] * (x[k] - f.rest[j]);
                if let Some(t) = self.tensions {
                    // Load control: potential −T u of the tendon.
                    g[k] -= t[i] * f.tendon_r[j];
                }
            }
        }
    }

    fn energy_hessian(&self, _x: &[f64], h: &mut DMatrix<f64>) {
        h.fill(0.0);
        for f in &self.hand.fingers {
            for j in 0..f.lengths.len() {
                h[(f.q_offset + j, f.q_offset + j)] = f.stiffness[j];
            }
        }
    }

    fn constraints(&self, x: &[f64], c: &mut [f64]) {
        let nq = self.hand.n_joints;
        let q = &x[..nq];
        let obj = match self.fixed_object {
            Some(o) => o,
            None => Pose2 { x_m: x[nq], y_m: x[nq + 1], theta_rad: x[nq + 2] },
        };
        let mut idx = 0;
        for (i, f) in self.hand.fingers.iter().enumerate() {
            let (gap, s, rel, _) = self.hand.contact_geometry(i, q, &obj, &self.disc);
            if self.fixed_object.is_some() {
                c[idx] = gap;
                idx += 1;
                continue;
            }
            c[idx] = self.hand.tendon_displacement_m(i, q) - f.spool_r * self.motors[f.motor];
            c[idx + 1] = gap;
            idx += 2;
            if self.rolling[i] {
                let r = &self.refs[i];
                // Disc on the inner side: s + σ R Δrel = const (see module docs).
                c[idx] = (s - r.s_m) + f.sign * self.disc.radius_m * (rel - r.rel_rad);
                idx += 1;
            }
        }
    }

    fn max_step(&self, i: usize) -> f64 {
        if i < self.hand.n_joints || i == self.hand.n_joints + 2 {
            0.2
        } else {
            0.01
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::grasp::grasp_start;
    use crate::adaptive::hand_model::HandModel;

    fn hand(name: &str) -> (HandModel, PlanarHand) {
        let m = HandModel::load_named(&HandModel::default_dir(), name).unwrap();
        let h = PlanarHand::new(&m).unwrap();
        (m, h)
    }

    /// The multipliers are forces: on the free object they must balance (no external load).
    #[test]
    fn contact_forces_balance_on_the_object() {
        let (_, h) = hand("t42_pp");
        let disc = Disc { radius_m: 0.025 };
        let g = grasp_start(&h, &disc, 2.0).unwrap();
        let motors = [g.motors_rad[0] + 0.2, g.motors_rad[1] - 0.2];
        let eq = h.equilibrium(&disc, &motors, &g.equilibrium.state, &g.refs, &[true, true]).unwrap();
        let (mut fx, mut fy, mut tz) = (0.0, 0.0, 0.0);
        for (i, c) in eq.contacts.iter().enumerate() {
            let (e, n) = {
                let f = &h.fingers[i];
                let qf = &eq.state.q_rad[f.q_offset..f.q_offset + f.lengths.len()];
                let (_, psi) = distal_frame(f, qf);
                let e = [psi.cos(), psi.sin()];
                (e, [-f.sign * e[1], f.sign * e[0]])
            };
            let f = [c.normal_n * n[0] + c.tangential_n * e[0], c.normal_n * n[1] + c.tangential_n * e[1]];
            fx += f[0];
            fy += f[1];
            let r = [c.point_m[0] - eq.state.object.x_m, c.point_m[1] - eq.state.object.y_m];
            tz += r[0] * f[1] - r[1] * f[0];
        }
        assert!(fx.abs() < 1e-6 && fy.abs() < 1e-6 && tz.abs() < 1e-8, "{fx} {fy} {tz}");
        // A differential motor motion moves the object sideways and turns it.
        assert!((eq.state.object.x_m - g.equilibrium.state.object.x_m).abs() > 0.002);
        assert!(eq.stability > 0.0);
    }

    #[test]
    fn tendon_constraint_holds_and_motor_count_is_checked() {
        let (_, h) = hand("t42_pf");
        let disc = Disc { radius_m: 0.02 };
        let g = grasp_start(&h, &disc, 2.0).unwrap();
        for i in 0..2 {
            let u = h.tendon_displacement_m(i, &g.equilibrium.state.q_rad);
            assert!((u - 0.005 * g.motors_rad[i]).abs() < 1e-9);
        }
        let err = h.equilibrium(&disc, &[0.1], &g.equilibrium.state, &g.refs, &[true, true]).unwrap_err();
        assert!(matches!(err, SimError::MotorCount { expected: 2, got: 1 }));
    }

    #[test]
    fn constant_curvature_flexure_turns_and_shifts_the_phalanx() {
        let c = arc_chord(0.3, 1e-9, 0.01);
        assert!((c[0] - 0.01 * 0.3f64.cos()).abs() < 1e-10 && (c[1] - 0.01 * 0.3f64.sin()).abs() < 1e-10);
        // A quarter circle of arc length 0.01 has radius 0.01 / (π/2); its chord is (r, r).
        let c = arc_chord(0.0, FRAC_PI_2, 0.01);
        let r = 0.01 / FRAC_PI_2;
        assert!((c[0] - r).abs() < 1e-12 && (c[1] - r).abs() < 1e-12, "{c:?}");
        let mut m = HandModel::load_named(&HandModel::default_dir(), "t42_ff").unwrap();
        assert!(m.fingers[0].phalanges.iter().all(|p| p.flexure_length_m.is_some()));
        let curved = PlanarHand::new(&m).unwrap();
        for f in m.fingers.iter_mut() {
            for p in f.phalanges.iter_mut() {
                p.flexure_length_m = None;
            }
        }
        let lumped = PlanarHand::new(&m).unwrap();
        let straight = vec![0.0; curved.n_joints()];
        let tip = |h: &PlanarHand, q: &[f64]| *h.finger_points(0, q).last().unwrap();
        let (a, b) = (tip(&curved, &straight), tip(&lumped, &straight));
        assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
        // Bent, the flexure's arc puts the joint's turn partway along the strip, not at its base:
        // the tip ends up further from the base than with a pin at the base (chord > 0).
        let bent = vec![0.6, 0.6, 0.6, 0.6];
        let (a, b) = (tip(&curved, &bent), tip(&lumped, &bent));
        let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        assert!(d > 1e-3 && d < 0.01, "tips {a:?} vs {b:?}");
    }

    #[test]
    fn spatial_hand_is_refused() {
        let m = HandModel::load_named(&HandModel::default_dir(), "model_o").unwrap();
        assert!(matches!(PlanarHand::new(&m), Err(SimError::NotPlanar(_))));
    }
}
