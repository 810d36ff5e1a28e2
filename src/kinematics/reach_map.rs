//! The seed's Fig. 7 experiment on our cell: jar positions on a grid over the table, rotations
//! about the jar's symmetry axis every 30 degrees, heights 0 / 15 / 30 cm; for each pose, can the
//! right arm pick the lid (IK converged within limits, inside the security box, clear of table,
//! frame and the left arm at rest) and then bring the jar to the fixed hand-over pose with the
//! same grasp. The grasp is `object_from_tool` = a pitch about y on the hand's `grasp` frame: palm
//! facing down onto the lid, fingers along the (normalised) object x axis, pitched down by
//! `grasp.pitch_rad` of `config/cell_geometry.yaml`.

use std::path::Path;
use std::time::Duration;

use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3};
use plotters::prelude::*;

use super::cell::{Cell, Side};
use super::handover::{self, FlexibleSearch, HandoverGrasps, HandoverMode};
use super::ik::{IkConfig, IkSolver, IkStatus, IkTarget, NullSpaceObjective};
use super::symmetry::{eq1_frame, rotate_about_object_z, Strategy};

#[derive(Debug, Clone)]
pub struct ReachMapConfig {
    /// Jar positions (world, table top), metres.
    pub xs_m: Vec<f64>,
    pub ys_m: Vec<f64>,
    pub heights_m: Vec<f64>,
    pub rotation_step_deg: f64,
    /// Candidate angles of the `search` strategy over the full turn.
    pub search_steps: usize,
    pub ik_timeout: Duration,
    pub ik_max_restarts: usize,
    /// Gain of the IK's null-space pull towards the rest posture (0: none).
    pub rest_gain: f64,
    pub seed: u64,
    /// How the hand-over is judged: `None`, the holding arm alone at the fixed hand-over pose
    /// (the left arm at rest); else both arms, the left taking the jar with its grasp.
    pub handover: Option<HandoverCheck>,
}

/// The hand-over of both arms, for the map.
#[derive(Debug, Clone)]
pub struct HandoverCheck {
    pub mode: HandoverMode,
    /// The left hand's grasp frame in the jar frame (its prototype), and the jar's turns about
    /// its axis that are the same jar.
    pub jar_from_receiver_tool: Isometry3<f64>,
    pub receiver_turns_rad: Vec<f64>,
    pub search: FlexibleSearch,
    /// The hands' postures at the hand-over (the right closed on the lid).
    pub scene: super::cell::SceneState,
}

impl HandoverCheck {
    /// The left hand takes the jar with a prototype whose object frame is `palm_from_object`
    /// (its palm frame), put at `grasp_point_m` of the jar; the hands' postures (24 joints in
    /// the canonical order of [`super::shadow_hand::JOINT_NAMES`]) are `holding_q` for the
    /// right, closed on the lid, and `receiving_q` for the left, open.
    pub fn new(
        cell: &Cell,
        mode: HandoverMode,
        palm_from_object: &Isometry3<f64>,
        grasp_point_m: [f64; 3],
        holding_q: &[f64],
        receiving_q: &[f64],
    ) -> Self {
        let [x, y, z] = grasp_point_m;
        let scene = super::cell::SceneState {
            hand_q: [cell.hand_q(Side::Right, holding_q), cell.hand_q(Side::Left, receiving_q)],
            ..Default::default()
        };
        HandoverCheck {
            mode,
            jar_from_receiver_tool: Translation3::new(x, y, z)
                * palm_from_object.inverse()
                * cell.palm_from_grasp(Side::Left),
            // The oval jar is the same turned half a turn.
            receiver_turns_rad: vec![0.0, std::f64::consts::PI],
            search: FlexibleSearch::default(),
            scene,
        }
    }
}

impl Default for ReachMapConfig {
    fn default() -> Self {
        let grid = |a: f64, n: usize, step: f64| (0..n).map(|i| a + step * i as f64).collect();
        Self {
            xs_m: grid(0.45, 6, 0.1),
            ys_m: grid(-0.75, 9, 0.1),
            heights_m: vec![0.0, 0.15, 0.30],
            rotation_step_deg: 30.0,
            search_steps: 12,
            ik_timeout: Duration::from_millis(3),
            ik_max_restarts: 40,
            rest_gain: 0.2,
            seed: 0,
            handover: None,
        }
    }
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct PoseOutcome {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub rotation_deg: f64,
    pub pick_ok: bool,
    pub handover_ok: bool,
    /// Why picking (or else the hand-over) failed, for the chosen candidate.
    pub failure: Option<String>,
    /// Angle of the chosen tool frame about the jar axis, relative to the jar's x axis.
    pub tool_angle_deg: Option<f64>,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ReachMap {
    pub strategy: Strategy,
    pub total: usize,
    pub pick_ok: usize,
    pub handover_ok: usize,
    pub positions: usize,
    /// (position, height) cells where some rotation can be picked, and where every rotation can.
    pub cells: usize,
    pub cells_pick_any_rotation: usize,
    pub cells_pick_all_rotations: usize,
    pub poses: Vec<PoseOutcome>,
}

struct Candidate {
    pick_ok: bool,
    handover_ok: bool,
    failure: Option<String>,
    angle_rad: f64,
}

/// Joint-limit margin (0..0.5 of the range), manipulability and distance from rest in one
/// number: higher is better.
fn quality(cell: &Cell, q: &[f64]) -> f64 {
    let arm = cell.arm(Side::Right);
    let margin = q
        .iter()
        .zip(arm.chain.limits())
        .map(|(q, l)| ((q - l.lower).min(l.upper - q) / (l.upper - l.lower)).max(0.0))
        .fold(f64::INFINITY, f64::min);
    let mut ws = arm.chain.workspace();
    arm.chain.fk_jacobian(q, &mut ws);
    let mut jjt = Matrix6::<f64>::zeros();
    for c in &ws.jacobian {
        let v = nalgebra::Vector6::from_column_slice(c);
        jjt += v * v.transpose();
    }
    let manipulability = jjt.determinant().max(0.0).sqrt();
    let rest =
        q.iter().zip(&arm.rest_q).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt() / (q.len() as f64).sqrt();
    margin + 2.0 * manipulability - 0.1 * rest
}

pub fn run(cell: &Cell, strategy: Strategy, cfg: &ReachMapConfig) -> ReachMap {
    let right = cell.arm(Side::Right);
    let left_rest = cell.arm(Side::Left).rest_q.clone();
    let rest = right.rest_q.clone();
    let elbow_rest = cell.elbow_position(Side::Right, &rest);
    let ik_cfg = IkConfig {
        timeout: cfg.ik_timeout,
        max_restarts: cfg.ik_max_restarts,
        null_space: if cfg.rest_gain > 0.0 {
            vec![NullSpaceObjective::RestPosture { q_rest: rest.clone(), gain: cfg.rest_gain }]
        } else {
            Vec::new()
        },
        ..IkConfig::default()
    };
    let mut solver = IkSolver::new(right.chain.clone(), ik_cfg.clone());
    let mut left_solver = IkSolver::new(cell.arm(Side::Left).chain.clone(), ik_cfg);
    let h = &cell.geometry.handover;
    let world_from_handover_jar = Isometry3::from_parts(
        Translation3::new(h.jar_position_m[0], h.jar_position_m[1], h.jar_position_m[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), h.jar_yaw_rad),
    );
    let lid = Translation3::new(0.0, 0.0, cell.geometry.jar.lid_height_m);
    // The fixed grasp: the hand's grasp frame on the (normalised) lid frame, pitched about its
    // y axis so the fingers point forward and down and the forearm comes from above.
    let object_from_tool = Isometry3::rotation(Vector3::y() * cell.geometry.grasp.pitch_rad);
    let n_rot = (360.0 / cfg.rotation_step_deg).round().max(1.0) as usize;
    let mut poses = Vec::new();
    let mut pose_index = 0u64;
    // With both arms, the hand-over depends on the pick only through the grasp's turn about
    // the jar's axis (the jar is held by its lid the same way wherever it was picked; only the
    // IK's seed, the pick's joints, differs). A flexible search that finds nothing has tried
    // every candidate from two seeds each: its failure is kept per degree of that turn and not
    // searched again (a success ends its search early, and is not kept).
    let flexible = cfg.handover.as_ref().is_some_and(|h| h.mode == HandoverMode::Flexible);
    let mut handovers: std::collections::HashMap<i64, Result<(), String>> = Default::default();
    for &x in &cfg.xs_m {
        for &y in &cfg.ys_m {
            for &z in &cfg.heights_m {
                for r in 0..n_rot {
                    let phi = (r as f64 * cfg.rotation_step_deg).to_radians();
                    let world_from_jar = Isometry3::from_parts(
                        Translation3::new(x, y, z),
                        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi),
                    );
                    let world_from_lid = world_from_jar * lid;
                    let frames: Vec<Isometry3<f64>> = match strategy {
                        Strategy::Classic => vec![world_from_lid],
                        Strategy::Eq1 => vec![eq1_frame(&world_from_lid, &elbow_rest)],
                        Strategy::Search => {
                            let base = eq1_frame(&world_from_lid, &elbow_rest);
                            (0..cfg.search_steps)
                                .map(|k| {
                                    // 0, +1, -1, +2, ... steps away from Eq. 1's angle.
                                    let s = k.div_ceil(2) as f64;
                                    let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                                    let step = std::f64::consts::TAU / cfg.search_steps as f64;
                                    rotate_about_object_z(&base, sign * s * step)
                                })
                                .collect()
                        }
                    };
                    // Every candidate's pick, then the hand-over of the picks from the best
                    // quality down, until one holds: the same choice as judging them all and
                    // preferring pick + hand-over, then quality (a flexible search is costly).
                    let mut picks = Vec::new();
                    let mut pick_failure = None;
                    for (k, world_from_object) in frames.iter().enumerate() {
                        solver.reseed(cfg.seed ^ (pose_index << 8) ^ k as u64);
                        let world_from_tool = world_from_object * object_from_tool;
                        match pick(cell, &mut solver, &world_from_tool, &rest, &left_rest) {
                            Ok((q, quality)) => {
                                let rel = world_from_jar.inverse() * world_from_object;
                                picks.push((k, world_from_tool, q, quality, rel.rotation.euler_angles().2));
                            }
                            Err(why) => {
                                pick_failure.get_or_insert(why);
                            }
                        }
                    }
                    picks.sort_by(|a, b| b.3.total_cmp(&a.3));
                    let mut best: Option<Candidate> = None;
                    for (k, world_from_tool, q, _, angle_rad) in &picks {
                        let turn_deg = angle_rad.to_degrees().round() as i64;
                        let known = handovers.get(&turn_deg).cloned();
                        let held = known.unwrap_or_else(|| {
                            solver.reseed(cfg.seed ^ (pose_index << 8) ^ (0x80 | *k as u64));
                            handover(
                                cell,
                                [&mut solver, &mut left_solver],
                                world_from_tool,
                                &world_from_jar,
                                &world_from_handover_jar,
                                q,
                                &left_rest,
                                cfg.handover.as_ref(),
                            )
                        });
                        if flexible && held.is_err() {
                            handovers.insert(turn_deg, held.clone());
                        }
                        let c = Candidate {
                            pick_ok: true,
                            handover_ok: held.is_ok(),
                            failure: held.err(),
                            angle_rad: *angle_rad,
                        };
                        let done = c.handover_ok;
                        if done || best.is_none() {
                            best = Some(c);
                        }
                        if done {
                            break;
                        }
                    }
                    let best = best.unwrap_or(Candidate {
                        pick_ok: false,
                        handover_ok: false,
                        failure: pick_failure,
                        angle_rad: 0.0,
                    });
                    poses.push(PoseOutcome {
                        x_m: x,
                        y_m: y,
                        z_m: z,
                        rotation_deg: phi.to_degrees(),
                        pick_ok: best.pick_ok,
                        handover_ok: best.handover_ok,
                        failure: best.failure,
                        tool_angle_deg: best.pick_ok.then(|| best.angle_rad.to_degrees()),
                    });
                    pose_index += 1;
                }
            }
        }
    }
    summarize(strategy, poses, cfg.xs_m.len() * cfg.ys_m.len(), cfg.heights_m.len(), n_rot)
}

/// The right arm's pick of the lid at `world_from_tool` from rest: its joints and quality.
fn pick(
    cell: &Cell,
    solver: &mut IkSolver,
    world_from_tool: &Isometry3<f64>,
    rest: &[f64],
    left_rest: &[f64],
) -> Result<(Vec<f64>, f64), String> {
    let pick = match solver.solve(&IkTarget::Pose(*world_from_tool), rest) {
        Ok(r) if r.status == IkStatus::Converged => r,
        Ok(r) => return Err(format!("pick: ik {:?}", r.status).to_lowercase()),
        Err(e) => return Err(format!("pick: {e}")),
    };
    if let Err(why) = cell.check(Side::Right, &pick.q, left_rest) {
        return Err(format!("pick: {why:?}"));
    }
    let quality = quality(cell, &pick.q);
    Ok((pick.q, quality))
}

/// The hand-over of the jar picked with `world_from_tool` (at `pick_q`): with both arms
/// (`both_arms`), else the right arm alone at the fixed pose, the left at rest.
#[allow(clippy::too_many_arguments)]
fn handover(
    cell: &Cell,
    solvers: [&mut IkSolver; 2],
    world_from_tool: &Isometry3<f64>,
    world_from_jar: &Isometry3<f64>,
    world_from_handover_jar: &Isometry3<f64>,
    pick_q: &[f64],
    left_rest: &[f64],
    both_arms: Option<&HandoverCheck>,
) -> Result<(), String> {
    let [solver, left_solver] = solvers;
    let jar_from_tool = world_from_jar.inverse() * world_from_tool;
    if let Some(h) = both_arms {
        let grasps = HandoverGrasps {
            holder: Side::Right,
            holder_tool_from_object: jar_from_tool.inverse(),
            object_from_receiver_tool: h.jar_from_receiver_tool,
            receiver_turns_rad: h.receiver_turns_rad.clone(),
        };
        return handover::solve(
            cell,
            &h.scene,
            [solver, left_solver],
            &grasps,
            h.mode,
            &h.search,
            pick_q,
            left_rest,
        )
        .map(|_| ())
        .map_err(|e| format!("handover: {e}"));
    }
    let handover_tool = world_from_handover_jar * jar_from_tool;
    match solver.solve(&IkTarget::Pose(handover_tool), pick_q) {
        Ok(r) if r.status == IkStatus::Converged => {
            cell.check(Side::Right, &r.q, left_rest).map_err(|why| format!("handover: {why:?}"))
        }
        Ok(r) => Err(format!("handover: ik {:?}", r.status).to_lowercase()),
        Err(e) => Err(format!("handover: {e}")),
    }
}

fn summarize(
    strategy: Strategy,
    poses: Vec<PoseOutcome>,
    positions: usize,
    heights: usize,
    n_rot: usize,
) -> ReachMap {
    let cells = positions * heights;
    let (mut any, mut all) = (0, 0);
    for chunk in poses.chunks(n_rot) {
        let picked = chunk.iter().filter(|p| p.pick_ok).count();
        any += (picked > 0) as usize;
        all += (picked == chunk.len()) as usize;
    }
    ReachMap {
        strategy,
        total: poses.len(),
        pick_ok: poses.iter().filter(|p| p.pick_ok).count(),
        handover_ok: poses.iter().filter(|p| p.handover_ok).count(),
        positions,
        cells,
        cells_pick_any_rotation: any,
        cells_pick_all_rotations: all,
        poses,
    }
}

/// Draws the map like the seed's Fig. 7, seen from above with the robot at the bottom (world +x
/// up the image, +y to the left): a disc per position, a ring per height (outer z = 0, middle
/// 15 cm, inner 30 cm), a segment per jar rotation (world angle from +x towards +y); green = pick
/// and hand-over, yellow = pick only, white = neither. Red / blue dots: right / left shoulder.
pub fn draw_png(
    map: &ReachMap,
    cfg: &ReachMapConfig,
    shoulders_xy: [(f64, f64); 2],
    path: &Path,
) -> anyhow::Result<()> {
    let (w, h) = (1000u32, 900u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&RGBColor(200, 200, 200))?;
    let (x_min, x_max) = (-0.1f64, cfg.xs_m.iter().cloned().fold(f64::MIN, f64::max) + 0.1);
    let (y_min, y_max) = (
        cfg.ys_m.iter().cloned().fold(f64::MAX, f64::min).min(-0.5) - 0.1,
        cfg.ys_m.iter().cloned().fold(f64::MIN, f64::max).max(0.5) + 0.1,
    );
    let scale = ((w as f64 - 40.0) / (y_max - y_min)).min((h as f64 - 40.0) / (x_max - x_min));
    let to_px = |x: f64, y: f64| ((20.0 + (y_max - y) * scale) as i32, (20.0 + (x_max - x) * scale) as i32);
    let spacing = |v: &[f64]| {
        if v.len() > 1 {
            (v[1] - v[0]).abs()
        } else {
            0.1
        }
    };
    let radius = 0.45 * spacing(&cfg.xs_m).min(spacing(&cfg.ys_m)) * scale;
    let n_rot = (360.0 / cfg.rotation_step_deg).round().max(1.0) as usize;
    let nh = cfg.heights_m.len();
    let half = (cfg.rotation_step_deg * 0.5).to_radians();
    for p in &map.poses {
        let (cx, cy) = to_px(p.x_m, p.y_m);
        let hi = cfg.heights_m.iter().position(|z| (z - p.z_m).abs() < 1e-9).unwrap_or(0);
        let r_out = radius * (nh - hi) as f64 / nh as f64;
        let r_in = radius * (nh - hi - 1) as f64 / nh as f64;
        let phi = p.rotation_deg.to_radians();
        let mut pts = Vec::new();
        let arc = |r: f64, a: f64| {
            // World direction (cos a, sin a) -> image (-sin a, -cos a).
            ((cx as f64 - r * a.sin()) as i32, (cy as f64 - r * a.cos()) as i32)
        };
        for i in 0..=8 {
            pts.push(arc(r_out, phi - half + 2.0 * half * i as f64 / 8.0));
        }
        for i in (0..=8).rev() {
            pts.push(arc(r_in, phi - half + 2.0 * half * i as f64 / 8.0));
        }
        let color = if p.pick_ok && p.handover_ok {
            RGBColor(60, 180, 75)
        } else if p.pick_ok {
            RGBColor(255, 215, 0)
        } else {
            WHITE
        };
        root.draw(&Polygon::new(pts.clone(), color.filled()))?;
        pts.push(pts[0]);
        root.draw(&PathElement::new(pts, BLACK.stroke_width(1)))?;
    }
    let _ = n_rot;
    for ((x, y), c) in shoulders_xy.iter().zip([RED, BLUE]) {
        root.draw(&Circle::new(to_px(*x, *y), 8, c.filled()))?;
    }
    root.present()?;
    Ok(())
}
