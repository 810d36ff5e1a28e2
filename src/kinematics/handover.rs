//! The hand-over of an object from one hand to the other (seed Sec. II and VI): where the
//! object goes and the joints of both arms there.
//!
//! - **fixed**: the seed's hand-over pose of `config/cell_geometry.yaml` (`handover`): the object
//!   goes there, the holding arm brings it with the grasp it has, the receiving arm takes it
//!   with its grasp;
//! - **flexible** (the seed's proposed fix for its failures at 90 deg): only the hands' relative
//!   pose is fixed (by the two grasps); the object's pose is searched around the fixed one
//!   (positions on a grid, rotations about world z, nearest the fixed pose first), and with it
//!   both arms' redundancy (IK restarts from different seeds for each arm).
//!
//! A candidate holds when both arms' IK converge and each arm is clear of the box, the
//! environment and the other arm at its hand-over posture ([`Cell::check_in`], the hands at
//! the scene's postures).
//!
//! The two grasps fix the hands' relative pose (for each turn of the receiver's grasp), so a
//! collision of one hand with the other is the same wherever the object goes: the search
//! drops that turn at the first such collision, and stops when no turn is left.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::cell::{Cell, Infeasible, SceneState, Side};
use super::ik::{IkSolver, IkStatus, IkTarget};
use super::trac_ik_protocol::random_configurations;

/// How the hand-over pose is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum HandoverMode {
    Fixed,
    Flexible,
}

/// The two grasps of a hand-over.
#[derive(Debug, Clone)]
pub struct HandoverGrasps {
    pub holder: Side,
    /// The object in the holding hand's grasp frame (as it is held).
    pub holder_tool_from_object: Isometry3<f64>,
    /// The receiving hand's grasp frame on the object (its prototype); the object is the same
    /// turned by each of `receiver_turns_rad` about its z axis (an oval jar: 0 and pi).
    pub object_from_receiver_tool: Isometry3<f64>,
    pub receiver_turns_rad: Vec<f64>,
}

/// The search of a flexible hand-over.
#[derive(Debug, Clone)]
pub struct FlexibleSearch {
    /// Offsets of the object's position from the fixed pose along world x, y, z (m).
    pub offsets_m: [Vec<f64>; 3],
    /// Rotations of the object about world z from the fixed pose (rad) ...
    pub yaws_rad: Vec<f64>,
    /// ... after tilting it about world x and y by these (rad).
    pub tilts_rad: Vec<f64>,
    /// IK seeds per arm and candidate: the arm's given seed, then random restarts.
    pub restarts: usize,
    /// Search around this object pose instead of the fixed one (where the holder has the
    /// object now, say: a hand-over without a long carry first).
    pub around: Option<Isometry3<f64>>,
    /// The most any of the holder's joints may turn to get there (rad): a holder carrying a
    /// hanging object should not swing it round.
    pub max_holder_travel_rad: Option<f64>,
    /// Candidates to pass over first (of [`candidates`]' order): a search resumed after a
    /// hand-over it found was refused, at its [`Handover::tried`] + 1.
    pub skip: usize,
}

impl Default for FlexibleSearch {
    fn default() -> Self {
        let steps = |n: i32, d: f64| (-n..=n).map(|k| k as f64 * d).collect::<Vec<_>>();
        FlexibleSearch {
            offsets_m: [steps(1, 0.05), steps(1, 0.05), steps(1, 0.05)],
            yaws_rad: (0..12).map(|k| k as f64 * std::f64::consts::PI / 6.0).collect(),
            tilts_rad: steps(2, std::f64::consts::PI / 4.0),
            restarts: 1,
            around: None,
            max_holder_travel_rad: None,
            skip: 0,
        }
    }
}

/// A hand-over that holds.
#[derive(Debug, Clone)]
pub struct Handover {
    pub world_from_object: Isometry3<f64>,
    pub holder_q: Vec<f64>,
    pub receiver_q: Vec<f64>,
    /// The turn of the receiver's grasp about the object's axis (of `receiver_turns_rad`).
    pub receiver_turn_rad: f64,
    /// Candidate object poses tried before this one.
    pub tried: usize,
}

/// Why no hand-over holds: how often each reason stopped a candidate, most frequent first
/// (a collision's reason names the two links).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("no hand-over pose holds ({tried} tried): {}", summary(.reasons))]
pub struct NoHandover {
    pub tried: usize,
    pub reasons: Vec<(String, usize)>,
}

fn summary(reasons: &[(String, usize)]) -> String {
    let mut parts: Vec<String> = reasons.iter().take(3).map(|(why, n)| format!("{n} x {why}")).collect();
    if reasons.len() > 3 {
        parts.push(format!("{} other reasons", reasons.len() - 3));
    }
    parts.join("; ")
}

/// The fixed hand-over pose of the object (its frame) in the world.
pub fn fixed_pose(cell: &Cell) -> Isometry3<f64> {
    let h = &cell.geometry.handover;
    Isometry3::from_parts(
        Translation3::new(h.jar_position_m[0], h.jar_position_m[1], h.jar_position_m[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), h.jar_yaw_rad),
    )
}

/// Candidate object poses of `mode`, nearest the fixed pose first.
pub fn candidates(cell: &Cell, mode: HandoverMode, search: &FlexibleSearch) -> Vec<Isometry3<f64>> {
    if mode == HandoverMode::Fixed {
        return vec![fixed_pose(cell)];
    }
    let fixed = search.around.unwrap_or_else(|| fixed_pose(cell));
    let mut out = Vec::new();
    for &dx in &search.offsets_m[0] {
        for &dy in &search.offsets_m[1] {
            for &dz in &search.offsets_m[2] {
                for &yaw in &search.yaws_rad {
                    for (tx, ty) in tilts(&search.tilts_rad) {
                        // A turn of 1 rad costs like 0.1 m; the yaw the shorter way round.
                        let turn = yaw.sin().atan2(yaw.cos()).abs() + tx.abs() + ty.abs();
                        let cost = (dx * dx + dy * dy + dz * dz).sqrt() + 0.1 * turn;
                        let rotation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), tx)
                            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), ty)
                            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
                            * fixed.rotation;
                        let position = fixed.translation.vector + Vector3::new(dx, dy, dz);
                        out.push((cost, Isometry3::from_parts(Translation3::from(position), rotation)));
                    }
                }
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.into_iter().map(|(_, p)| p).collect()
}

/// Tilts about x alone and about y alone (and none).
fn tilts(t: &[f64]) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0)];
    for &a in t.iter().filter(|a| **a != 0.0) {
        out.push((a, 0.0));
        out.push((0.0, a));
    }
    out
}

/// Both arms at a hand-over of `mode`: IK of the holder (seeded at `holder_seed`) and of the
/// receiver (at `receiver_seed`, where it is now), each checked against the other where it
/// would be, and the holder also against the receiver where it waits (the holder moves first),
/// in `scene` (the hands at their postures: the holder's closed on what it holds).
#[allow(clippy::too_many_arguments)]
pub fn solve(
    cell: &Cell,
    scene: &SceneState,
    solvers: [&mut IkSolver; 2],
    grasps: &HandoverGrasps,
    mode: HandoverMode,
    search: &FlexibleSearch,
    holder_seed: &[f64],
    receiver_seed: &[f64],
) -> Result<Handover, NoHandover> {
    let [holder_ik, receiver_ik] = solvers;
    let receiver = grasps.holder.other();
    let attempts = if mode == HandoverMode::Fixed { 1 } else { 1 + search.restarts };
    let mut reasons: std::collections::BTreeMap<String, usize> = Default::default();
    let poses = candidates(cell, mode, search);
    // Turns whose hands collide with each other (wherever the object is), with the reason.
    let mut hands_collide: Vec<Option<String>> = vec![None; grasps.receiver_turns_rad.len()];
    let mut tried = search.skip.min(poses.len());
    for world_from_object in &poses[tried..] {
        if hands_collide.iter().all(Option::is_some) {
            break;
        }
        tried += 1;
        let holder_tool = world_from_object * grasps.holder_tool_from_object.inverse();
        let mut why = None;
        'attempts: for attempt in 0..attempts {
            holder_ik.reseed(tried as u64 * 31 + attempt as u64);
            let seed_of = |ik: &IkSolver, given: &[f64], salt: u64| {
                if attempt == 0 {
                    given.to_vec()
                } else {
                    random_configurations(ik.chain(), 1, tried as u64 * 131 + attempt as u64 * 17 + salt)
                        .remove(0)
                }
            };
            let seed = seed_of(holder_ik, holder_seed, 0);
            let Some(holder_q) = converged(holder_ik, &IkTarget::Pose(holder_tool), &seed) else {
                why.get_or_insert_with(|| format!("the {} arm cannot hold the object there", grasps.holder));
                continue;
            };
            let travel = holder_q.iter().zip(holder_seed).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            if search.max_holder_travel_rad.is_some_and(|m| travel > m) {
                why.get_or_insert_with(|| {
                    format!(
                        "the {} arm would turn a joint by {travel:.2} rad to hold the object there",
                        grasps.holder
                    )
                });
                continue;
            }
            // The holder goes there first, while the receiver waits where it is.
            if let Err(e) = cell.check_in(scene, grasps.holder, &holder_q, receiver_seed) {
                why.get_or_insert_with(|| format!("with the {receiver} arm where it waits: {e}"));
                continue;
            }
            for (t, &turn) in grasps.receiver_turns_rad.iter().enumerate() {
                if hands_collide[t].is_some() {
                    continue;
                }
                let receiver_tool = world_from_object
                    * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn)
                    * grasps.object_from_receiver_tool;
                receiver_ik.reseed(tried as u64 * 31 + attempt as u64 + 7);
                let seed = seed_of(receiver_ik, receiver_seed, 1);
                let Some(receiver_q) = converged(receiver_ik, &IkTarget::Pose(receiver_tool), &seed) else {
                    why.get_or_insert_with(|| format!("the {receiver} arm cannot reach its grasp there"));
                    continue;
                };
                let clear = cell
                    .check_in(scene, grasps.holder, &holder_q, &receiver_q)
                    .and_then(|_| cell.check_in(scene, receiver, &receiver_q, &holder_q));
                match clear {
                    Ok(_) => {
                        return Ok(Handover {
                            world_from_object: *world_from_object,
                            holder_q,
                            receiver_q,
                            receiver_turn_rad: turn,
                            tried: tried - 1,
                        })
                    }
                    Err(e @ Infeasible::Collision { .. }) if hands_into_each_other(cell, &e) => {
                        hands_collide[t] = Some(e.to_string());
                    }
                    Err(e) => {
                        why.get_or_insert_with(|| e.to_string());
                        continue 'attempts;
                    }
                }
            }
        }
        if let Some(why) = why {
            *reasons.entry(why).or_default() += 1;
        }
    }
    for why in hands_collide.into_iter().flatten() {
        *reasons
            .entry(format!("{why}, wherever the object is (the grasps put the hands there)"))
            .or_default() += 1;
    }
    let mut reasons: Vec<(String, usize)> = reasons.into_iter().collect();
    reasons.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    Err(NoHandover { tried, reasons })
}

/// A collision of a link of one hand with a link of the other.
fn hands_into_each_other(cell: &Cell, e: &Infeasible) -> bool {
    match e {
        Infeasible::Collision { link, with } => {
            let hand = |side: Side, link: &str| cell.is_hand_link(side, link);
            (hand(Side::Right, link) && hand(Side::Left, with))
                || (hand(Side::Left, link) && hand(Side::Right, with))
        }
        Infeasible::OutsideSecurityBox { .. } => false,
    }
}

/// IK from `seed` (the solver restarts as its configuration says).
fn converged(ik: &mut IkSolver, target: &IkTarget, seed: &[f64]) -> Option<Vec<f64>> {
    match ik.solve(target, seed) {
        Ok(r) if r.status == IkStatus::Converged => Some(r.q),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Cell, [IkSolver; 2]) {
        let cell = Cell::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
        let solver = |side: Side| cell.arm(side).ik_solver(0.2, std::time::Duration::from_millis(20));
        let solvers = [solver(Side::Right), solver(Side::Left)];
        (cell, solvers)
    }

    /// Both arms from their rest postures, hands open, no objects.
    fn solve_from_rest(
        cell: &Cell,
        solvers: [&mut IkSolver; 2],
        grasps: &HandoverGrasps,
        mode: HandoverMode,
        search: &FlexibleSearch,
    ) -> Result<Handover, NoHandover> {
        let rest = |side: Side| cell.arm(side).rest_q.clone();
        solve(
            cell,
            &SceneState::default(),
            solvers,
            grasps,
            mode,
            search,
            &rest(Side::Right),
            &rest(Side::Left),
        )
    }

    /// Grasps that put both hands where they rest when the object is at `object`.
    fn grasps_resting_at(cell: &Cell, object: &Isometry3<f64>) -> HandoverGrasps {
        let tool = |side: Side| cell.arm(side).chain.fk(&cell.arm(side).rest_q);
        HandoverGrasps {
            holder: Side::Right,
            holder_tool_from_object: tool(Side::Right).inverse() * object,
            object_from_receiver_tool: object.inverse() * tool(Side::Left),
            receiver_turns_rad: vec![0.0],
        }
    }

    #[test]
    fn the_fixed_hand_over_is_one_pose_and_holds_where_both_arms_can_be() {
        let (cell, [mut r, mut l]) = setup();
        let fixed = fixed_pose(&cell);
        assert_eq!(candidates(&cell, HandoverMode::Fixed, &FlexibleSearch::default()), vec![fixed]);
        let grasps = grasps_resting_at(&cell, &fixed);
        let rest = |side: Side| cell.arm(side).rest_q.clone();
        let h = solve_from_rest(
            &cell,
            [&mut r, &mut l],
            &grasps,
            HandoverMode::Fixed,
            &FlexibleSearch::default(),
        )
        .unwrap();
        assert_eq!((h.tried, h.world_from_object), (0, fixed));
        for (q, side) in [(&h.holder_q, Side::Right), (&h.receiver_q, Side::Left)] {
            let err = (cell.arm(side).chain.fk(q).translation.vector
                - cell.arm(side).chain.fk(&rest(side)).translation.vector)
                .norm();
            assert!(err < 1e-4, "{side}: {err}");
        }
    }

    /// Where the fixed pose puts the holder's hand out of the security box, the flexible
    /// search finds the pose nearest it that holds; the fixed one fails with its reasons.
    #[test]
    fn the_flexible_hand_over_searches_around_the_fixed_pose() {
        let (cell, [mut r, mut l]) = setup();
        let fixed = fixed_pose(&cell);
        // Grasps that rest both hands when the object is 15 cm nearer the robot than the fixed
        // pose: at the fixed pose the right hand would be 15 cm further out, past the box.
        let nearer = Translation3::new(-0.15, 0.0, 0.0) * fixed;
        let grasps = grasps_resting_at(&cell, &nearer);
        let e = solve_from_rest(
            &cell,
            [&mut r, &mut l],
            &grasps,
            HandoverMode::Fixed,
            &FlexibleSearch::default(),
        )
        .unwrap_err();
        assert_eq!(e.tried, 1);
        assert!(e.to_string().starts_with("no hand-over pose holds (1 tried): 1 x "), "{e}");
        let search = FlexibleSearch {
            offsets_m: [vec![0.0, -0.05, -0.10, -0.15], vec![0.0], vec![0.0]],
            yaws_rad: vec![0.0],
            tilts_rad: vec![],
            restarts: 1,
            around: None,
            max_holder_travel_rad: None,
            skip: 0,
        };
        let h = solve_from_rest(&cell, [&mut r, &mut l], &grasps, HandoverMode::Flexible, &search).unwrap();
        assert!(h.tried >= 1, "the fixed pose itself held");
        let dx = h.world_from_object.translation.x - fixed.translation.x;
        assert!(dx < -0.01, "found {dx} m from the fixed pose");
        cell.check(Side::Right, &h.holder_q, &h.receiver_q).unwrap();
        cell.check(Side::Left, &h.receiver_q, &h.holder_q).unwrap();
    }

    /// Searched around where the holder has the object, the first candidate is that pose, and
    /// it holds where both arms are; a holder that may barely turn its joints finds nothing
    /// round the fixed pose, and says why.
    #[test]
    fn the_search_around_the_holders_pose_and_the_holders_travel_bound() {
        let (cell, [mut r, mut l]) = setup();
        let nearer = Translation3::new(-0.15, 0.0, 0.0) * fixed_pose(&cell);
        let grasps = grasps_resting_at(&cell, &nearer);
        let around = FlexibleSearch { around: Some(nearer), ..FlexibleSearch::default() };
        assert_eq!(candidates(&cell, HandoverMode::Flexible, &around)[0], nearer);
        let h = solve_from_rest(&cell, [&mut r, &mut l], &grasps, HandoverMode::Flexible, &around).unwrap();
        assert_eq!(h.world_from_object, nearer);
        let travel = h
            .holder_q
            .iter()
            .zip(&cell.arm(Side::Right).rest_q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(travel < 1e-3, "the holder moved {travel} rad");
        let still =
            FlexibleSearch { max_holder_travel_rad: Some(0.05), restarts: 0, ..FlexibleSearch::default() };
        let e =
            solve_from_rest(&cell, [&mut r, &mut l], &grasps, HandoverMode::Flexible, &still).unwrap_err();
        assert!(e.to_string().contains("arm would turn a joint by"), "{e}");
    }
}
