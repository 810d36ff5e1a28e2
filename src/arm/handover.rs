//! The plan of `arm.handover` over the planner, without the bus: where the object is passed
//! (fixed, or searched), and the receiver's grasp there. The robot server runs it with the
//! scene it follows; tests run it on a simulated world in one process.

use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion, Vector3};

use super::planner::{GraspTarget, Planner};
use crate::kinematics::cell::Side;
use crate::kinematics::handover::{FlexibleSearch, Handover, HandoverGrasps, HandoverMode};
use crate::kinematics::symmetry::{upright_about, Strategy};

/// What a hand-over starts from.
#[derive(Debug, Clone)]
pub struct HandoverRequest {
    pub holder: Side,
    pub mode: HandoverMode,
    /// Where the object is now, in the holder's hand (world).
    pub world_from_object: Isometry3<f64>,
    /// The holder's tool pose now (world).
    pub world_from_holder_tool: Isometry3<f64>,
    pub holder_q: Vec<f64>,
    pub receiver_q: Vec<f64>,
    /// The receiver's grasp frame on the object, and its palm's normal in that frame.
    pub object_from_receiver_tool: Isometry3<f64>,
    pub tool_palm_normal: Unit<Vector3<f64>>,
    /// The object is the same turned by each of these about its z axis (an oval jar: 0, pi).
    pub receiver_turns_rad: Vec<f64>,
    pub approach_m: f64,
    pub line_step_m: f64,
    pub speed_scale: f64,
}

/// A hand-over whose receiver has a way to its grasp.
#[derive(Debug, Clone)]
pub struct HandoverPlan {
    pub solved: Handover,
    /// Where the object will be once the holder is there, hanging as it does now (world).
    pub world_from_object: Isometry3<f64>,
}

impl HandoverRequest {
    /// The object upright where it is now: the object hangs in the holder's hand tipped a
    /// little (a jar held by its lid swings under it), and the search places the hand as for
    /// the object upright; the object comes along as it hangs.
    pub fn world_from_upright(&self) -> Isometry3<f64> {
        upright_about(&self.world_from_object, Point3::origin())
    }

    /// The receiver's grasps on the object at `at`: the search's turn `first_turn` first, then
    /// the object's other symmetric turns (a turn clear at the goal may have no clear path).
    pub fn receiver_targets(
        &self,
        at: Isometry3<f64>,
        first_turn: f64,
        goal_seed: Option<&[f64]>,
    ) -> Vec<GraspTarget> {
        let mut order = vec![first_turn];
        order.extend(self.receiver_turns_rad.iter().filter(|t| **t != first_turn));
        order
            .iter()
            .map(|turn| GraspTarget {
                world_from_object: at * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *turn),
                object_from_tool: self.object_from_receiver_tool,
                tool_palm_normal: self.tool_palm_normal,
                symmetric: false,
                strategy: Strategy::Classic,
                approach_m: self.approach_m,
                line_step_m: self.line_step_m,
                goal_seed: goal_seed.map(<[f64]>::to_vec),
            })
            .collect()
    }
}

/// Where the receiver aims its grasp at an object seen at `world_from_object`: there, or, for
/// a grasp made for the object upright (`upright` prototypes), at it upright about where it
/// stands (its frame's origin, a jar's base). It settles into the hand as the holder lets go,
/// and its base is where the hand is to take its weight (about the grasp point, a jar hanging
/// 20 deg tipped had its base 1.5 cm off, and the cup's fingers missed it).
pub fn receiver_aim(world_from_object: &Isometry3<f64>, upright: bool) -> Isometry3<f64> {
    if upright {
        upright_about(world_from_object, Point3::origin())
    } else {
        *world_from_object
    }
}

/// How many hand-overs a search may find whose receiver has no way to its grasp before it
/// gives up.
pub const MAX_REFUSED: usize = 8;

/// The hand-over in the planner's scene (which should hold every object but the one handed
/// over). Flexible: first around where the holder has the object now (the person presented it
/// at the hand-over area), the holder turning no joint by more than a radian (it carries the
/// object hanging); then around the cell's hand-over pose. A pose is taken when the receiver
/// also has a planned way to its grasp there. The error says why the last search failed.
pub fn plan_handover(p: &mut Planner, req: &HandoverRequest) -> Result<HandoverPlan, String> {
    let receiver = req.holder.other();
    let world_from_upright = req.world_from_upright();
    let holder_tool_from_object = req.world_from_holder_tool.inverse() * req.world_from_object;
    let holder_tool_from_upright = req.world_from_holder_tool.inverse() * world_from_upright;
    let grasps = HandoverGrasps {
        holder: req.holder,
        holder_tool_from_object: holder_tool_from_upright,
        object_from_receiver_tool: req.object_from_receiver_tool,
        receiver_turns_rad: req.receiver_turns_rad.clone(),
    };
    // The object hangs from the holder's hand: tilting the hand would not tilt it (it swings
    // back under the grasp, or out of it), so the searches turn it about the vertical only.
    let steps = |n: i32, d: f64| (-n..=n).map(|k| k as f64 * d).collect::<Vec<_>>();
    let searches = match req.mode {
        HandoverMode::Fixed => vec![FlexibleSearch::default()],
        HandoverMode::Flexible => vec![
            FlexibleSearch {
                around: Some(world_from_upright),
                max_holder_travel_rad: Some(1.0),
                offsets_m: [steps(2, 0.025), steps(2, 0.025), steps(2, 0.025)],
                yaws_rad: steps(3, std::f64::consts::PI / 12.0),
                tilts_rad: vec![0.0],
                ..FlexibleSearch::default()
            },
            FlexibleSearch { tilts_rad: vec![0.0], ..FlexibleSearch::default() },
        ],
    };
    let mut last = String::new();
    for search in &searches {
        let mut search = search.clone();
        for _ in 0..MAX_REFUSED {
            let h = match p.solve_handover(&grasps, req.mode, &search, &req.holder_q, &req.receiver_q) {
                Ok(h) => h,
                Err(e) => {
                    last = e.to_string();
                    break;
                }
            };
            let at = h.world_from_object * holder_tool_from_upright.inverse() * holder_tool_from_object;
            let mut why = None;
            for t in req.receiver_targets(at, h.receiver_turn_rad, Some(&h.receiver_q)) {
                match p.plan_grasp(receiver, &t, &req.receiver_q, &h.holder_q, req.speed_scale) {
                    Ok(_) => return Ok(HandoverPlan { solved: h, world_from_object: at }),
                    Err(e) => {
                        why.get_or_insert(e);
                    }
                }
            }
            last = format!(
                "the {receiver} arm has no way to its grasp at the hand-over pose: {}",
                why.map(|e| e.to_string()).unwrap_or_default()
            );
            tracing::debug!(candidate = h.tried, "hand-over refused: {last}");
            // On with the candidates after this one.
            search.skip = h.tried + 1;
        }
    }
    Err(last)
}
