//! The jar task's skills in one process, on the simulated world, without the bus: the robot
//! server's planner and hand-over plan, the hand server's grasp routine and grip hold, the
//! arms streamed at the hand's control period as the robot server streams them. The scene
//! the planner sees is the world's ground truth (vision's part is tested on the bus); what it
//! tests is whether the physics of each step holds.

use ambidex::arm::handover::{plan_handover, receiver_aim, HandoverPlan, HandoverRequest};
use ambidex::arm::planner::{prototype_grasp, GraspPlan, GraspTarget, Planner};
use ambidex::arm::scene::SceneInputs;
use ambidex::arm::trajectory::Trajectory;
use ambidex::hand::backend::HandBackend;
use ambidex::hand::cycle::{ukr_cycle, CycleParams};
use ambidex::hand::grasp::{grasp, open, GraspOutcome, GraspPrototype, GraspSet, GripHold, RoutineConfig};
use ambidex::hand::posture::HandPosture;
use ambidex::hand::sim_backend::finger_index_of_reading;
use ambidex::hand::ukr::UkrManifold;
use ambidex::hand::HandModel;
use ambidex::kinematics::cell::{Cell, Side};
use ambidex::kinematics::handover::HandoverMode;
use ambidex::kinematics::symmetry::Strategy;
use ambidex::sim::{GroundTruth, Scenario, World};
use nalgebra::{Isometry3, Vector3};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn hand_group(side: Side) -> &'static str {
    match side {
        Side::Right => "right_hand",
        Side::Left => "left_hand",
    }
}

fn arm_group(side: Side) -> &'static str {
    match side {
        Side::Right => "right_arm",
        Side::Left => "left_arm",
    }
}

/// One hand of the world, commanded and read; stepping it steps the world alone.
struct HandOf<'w> {
    w: &'w mut World,
    group: &'static str,
}

impl HandBackend for HandOf<'_> {
    fn command(&mut self, posture: HandPosture) {
        self.w.set_joint_targets(self.group, &posture.q_rad).expect("a finite hand posture");
    }
    fn measured(&self) -> HandPosture {
        self.w
            .joint_states()
            .into_iter()
            .find(|g| g.group == self.group)
            .and_then(|g| HandPosture::from_slice(&g.position_rad))
            .expect("the hand's joints")
    }
    fn fingertip_forces_n(&self) -> [f64; 5] {
        let mut f = [0.0; 5];
        for r in self.w.fingertip_forces() {
            if let Some(k) = finger_index_of_reading(&r.name, self.group) {
                f[k] = r.pressure_n;
            }
        }
        f
    }
    fn step(&mut self, dt_s: f64) {
        let until = self.w.time_s() + dt_s;
        self.w.run_until(until);
    }
}

/// The cell's two arms and hands on the hand-over scenario's world.
pub struct Rig {
    pub w: World,
    pub cell: Arc<Cell>,
    pub planner: Planner,
    pub grasps: GraspSet,
    pub cfg: RoutineConfig,
    /// The grip each hand keeps (after a grasp that held, until its next skill).
    pub holds: [Option<GripHold>; 2],
    /// Each arm's commanded posture, and the motion it follows (its start time, s).
    pub arm_q: [Vec<f64>; 2],
    motions: [Option<(f64, Trajectory)>; 2],
    /// The planner's view: the objects where they are, what each hand reached for or carries.
    pub inputs: SceneInputs,
    pub approach_m: f64,
    pub speed_scale: f64,
    /// `arm.upright`'s `lean_rad`: the chart's 20 deg, or `RIG_UPRIGHT_LEAN_DEG`.
    pub upright_lean_rad: f64,
    pub trace: bool,
    /// The first arm set-point the world refused.
    pub refused: Option<String>,
    /// The lid's (turns, rise m) every 0.1 s of simulated time, as vision's gauge would
    /// report them (the test takes them).
    pub lid_samples: Vec<(f64, f64)>,
}

/// A hand of the rig as the grasp routine sees it: stepping it steps the whole rig (the other
/// hand's grip, both arms' motions).
struct RigHand<'r> {
    rig: &'r mut Rig,
    side: Side,
}

impl HandBackend for RigHand<'_> {
    fn command(&mut self, posture: HandPosture) {
        HandOf { w: &mut self.rig.w, group: hand_group(self.side) }.command(posture)
    }
    fn measured(&self) -> HandPosture {
        // A read needs no &mut: the view is built on a shared borrow's copy of the readings.
        let states = self.rig.w.joint_states();
        states
            .into_iter()
            .find(|g| g.group == hand_group(self.side))
            .and_then(|g| HandPosture::from_slice(&g.position_rad))
            .expect("the hand's joints")
    }
    fn fingertip_forces_n(&self) -> [f64; 5] {
        self.rig.forces_n(self.side)
    }
    fn step(&mut self, dt_s: f64) {
        self.rig.tick(dt_s);
    }
}

impl Rig {
    /// The hand-over scenario at `seed`, a fifth of a second in (`RIG_SCENARIO`: another
    /// scenario file, relative to the repository, to try its physics or jar).
    pub fn at_handover_scenario(seed: u64) -> Rig {
        let file = std::env::var("RIG_SCENARIO").unwrap_or_else(|_| "config/scenarios/handover.yaml".into());
        let mut s = Scenario::load(&root().join(file)).unwrap();
        s.seed = seed;
        Rig::new(&s)
    }

    pub fn new(s: &Scenario) -> Rig {
        let mut w = World::from_scenario(s, root()).unwrap();
        w.run_until(0.2);
        let cell = Arc::new(Cell::load(root()).unwrap());
        let mut planner = Planner::new(cell.clone(), 2.0);
        // As the robot server's default; `RIG_CARRY_ACC` (rad/s^2) tries another.
        let carry = std::env::var("RIG_CARRY_ACC").ok().and_then(|v| v.parse().ok());
        planner.set_carry_acceleration(carry.unwrap_or(ambidex::arm::planner::CARRY_ACCELERATION_RAD_S2));
        // `RIG_GRASPS`: another grasps file (relative to the repository), to try prototypes.
        let grasps_file = std::env::var("RIG_GRASPS").unwrap_or_else(|_| "skills/grasps.yaml".into());
        let grasps = GraspSet::load(&root().join(grasps_file)).unwrap();
        let model = HandModel::load(root().join("config/robots/shadow_hand_right.urdf")).unwrap();
        let cfg = RoutineConfig::new(model.max_speed_rad_s);
        let arm_q = [cell.arm(Side::Right).rest_q.clone(), cell.arm(Side::Left).rest_q.clone()];
        let mut rig = Rig {
            w,
            cell,
            planner,
            grasps,
            cfg,
            holds: [None, None],
            arm_q,
            motions: [None, None],
            inputs: SceneInputs::new(Isometry3::identity()),
            approach_m: 0.06,
            speed_scale: 0.5,
            upright_lean_rad: std::env::var("RIG_UPRIGHT_LEAN_DEG")
                .ok()
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(20.0)
                .to_radians(),
            trace: std::env::var_os("RIG_TRACE").is_some(),
            refused: None,
            lid_samples: Vec::new(),
        };
        rig.see();
        rig
    }

    pub fn truth(&self) -> GroundTruth {
        self.w.ground_truth()
    }

    pub fn proto(&self, name: &str) -> GraspPrototype {
        self.grasps.get(name).unwrap().clone()
    }

    pub fn forces_n(&self, side: Side) -> [f64; 5] {
        let mut f = [0.0; 5];
        for r in self.w.fingertip_forces() {
            if let Some(k) = finger_index_of_reading(&r.name, hand_group(side)) {
                f[k] = r.pressure_n;
            }
        }
        f
    }

    /// The planner's inputs from the world: the jar and lid where they are, both hands'
    /// postures.
    pub fn see(&mut self) {
        let gt = self.w.ground_truth();
        self.inputs.object_at("jar", gt.world_from_jar);
        self.inputs.object_at("lid", gt.world_from_lid);
        for g in self.w.joint_states() {
            for side in Side::BOTH {
                if g.group == hand_group(side) {
                    self.inputs.hand_seen(side, &g.names, &g.position_rad);
                }
            }
        }
        self.planner.scene = self.inputs.scene(&self.cell);
    }

    /// One control period: each kept grip adjusts, each arm follows its motion, the world runs.
    pub fn tick(&mut self, dt_s: f64) {
        for side in Side::BOTH {
            if let Some(h) = self.holds[side.index()].as_mut() {
                h.step(&mut HandOf { w: &mut self.w, group: hand_group(side) }, dt_s);
            }
            if let Some((t0, traj)) = &self.motions[side.index()] {
                let q = traj.at(self.w.time_s() - t0);
                match self.w.set_joint_targets(arm_group(side), &q) {
                    Ok(()) => self.arm_q[side.index()] = q,
                    // The world's own check refused it (a protective stop): the arm holds.
                    Err(e) => {
                        if self.trace {
                            let other = self.arm_q[side.other().index()].clone();
                            let stale = self.planner.check(side, &q, &other);
                            self.see();
                            let fresh = self.planner.check(side, &q, &other);
                            eprintln!(
                                "REFUSED {e}\n  planner at plan time: {stale:?}\n  planner now: {fresh:?}"
                            );
                        }
                        self.refused.get_or_insert(e.to_string());
                        self.motions[side.index()] = None;
                    }
                }
            }
        }
        let until = self.w.time_s() + dt_s;
        self.w.run_until(until);
        if (self.w.time_s() * 10.0).fract() < dt_s * 10.0 {
            let t = self.w.ground_truth();
            self.lid_samples.push((t.lid_turns, t.lid_rise_m));
        }
        if self.trace && (self.w.time_s() * 10.0).fract() < dt_s * 10.0 {
            let t = self.w.ground_truth();
            let (in_left, _) = self.in_palm(Side::Left, &t.world_from_jar, [0.0, 0.0, 0.045]);
            let (_, axis_in_right) = self.in_palm(Side::Right, &t.world_from_jar, [0.0, 0.0, 0.045]);
            eprintln!(
                "TRACE {:.2} jar {:.3?} in left palm {:.3?} axis in right palm {:.2?} tilt {:.1} R {:.1?} L {:.1?}",
                t.time_s,
                t.world_from_jar.translation.vector.as_slice(),
                in_left.as_slice(),
                axis_in_right.as_slice(),
                t.jar_tilt_deg(),
                self.forces_n(Side::Right),
                self.forces_n(Side::Left)
            );
            // With `RIG_SNAP` too, a snapshot every 0.1 s while an arm moves (after
            // `RIG_SNAP_AFTER` s of simulated time, if set).
            let after: f64 = std::env::var("RIG_SNAP_AFTER").ok().and_then(|v| v.parse().ok()).unwrap_or(0.0);
            if self.motions.iter().any(Option::is_some) && t.time_s >= after {
                self.snap(&format!("t{:05.2}", t.time_s));
            }
        }
    }

    pub fn wait(&mut self, seconds: f64) {
        let until = self.w.time_s() + seconds;
        while self.w.time_s() < until {
            self.tick(self.cfg.control_period_s);
        }
    }

    /// Arm `side` follows `traj` to its end, then settles for `settle_s`.
    pub fn follow(&mut self, side: Side, traj: Trajectory, settle_s: f64) {
        let d = traj.duration_s();
        if self.trace {
            eprintln!("TRACE {:.2} {side} arm moves for {d:.2} s", self.w.time_s());
        }
        self.motions[side.index()] = Some((self.w.time_s(), traj));
        self.wait(d + settle_s);
        if let Some((_, t)) = self.motions[side.index()].take() {
            self.arm_q[side.index()] = t.end().to_vec();
        }
    }

    /// Where the grasp frame of hand `side` is (world).
    pub fn tool(&self, side: Side) -> Isometry3<f64> {
        let palm_link = match side {
            Side::Right => "right_palm",
            Side::Left => "left_palm",
        };
        self.w.link_pose(hand_group(side), palm_link).expect("the cell hand's palm")
            * self.cell.palm_from_grasp(side)
    }

    /// `arm.reach_grasp` of `object` by prototype `proto` at `point` (object frame), as the
    /// robot server plans it (Eq. 1 about a symmetric object's axis), the arm settling 1 s.
    pub fn reach_grasp(
        &mut self,
        side: Side,
        object: &str,
        proto: &str,
        point: [f64; 3],
        symmetric: bool,
    ) -> Result<GraspPlan, String> {
        self.see();
        self.inputs.set_grasped(side, Some(object));
        self.planner.scene = self.inputs.scene(&self.cell);
        let (object_from_tool, tool_palm_normal) =
            prototype_grasp(&self.proto(proto).palm_from_object, point, &self.cell.palm_from_grasp(side));
        let target = GraspTarget {
            world_from_object: self.inputs.world_pose(object).unwrap(),
            object_from_tool,
            tool_palm_normal,
            symmetric,
            strategy: if symmetric { Strategy::Search } else { Strategy::Classic },
            approach_m: self.approach_m,
            line_step_m: 0.01,
            goal_seed: None,
        };
        let (me, other) = (self.arm_q[side.index()].clone(), self.arm_q[side.other().index()].clone());
        let plan = self
            .planner
            .plan_grasp(side, &target, &me, &other, self.speed_scale)
            .map_err(|e| e.to_string())?;
        self.follow(side, plan.traj.clone(), 1.0);
        Ok(plan)
    }

    /// `hand.grasp`: the hand's kept grip ends, the routine runs (the other hand keeps its
    /// grip, the arms their motions), and a grasp that held is kept.
    pub fn grasp(&mut self, side: Side, proto: &str) -> GraspOutcome {
        let p = self.proto(proto);
        self.holds[side.index()] = None;
        let cfg = self.cfg.clone();
        let out =
            grasp(&mut RigHand { rig: self, side }, &p, &cfg, &AtomicBool::new(false), &mut |_| {}).unwrap();
        if out.success {
            self.holds[side.index()] = Some(GripHold::new(&p, out.commanded.unwrap()));
        }
        out
    }

    /// `hand.ukr_cycle` on hand `side`, one cycle at a time (each ends where the next
    /// starts): the hand's kept grip ends, the other hand keeps its grip;
    /// the world's ground truth after each cycle.
    pub fn ukr_cycle(&mut self, side: Side, params: &CycleParams) -> Result<Vec<GroundTruth>, String> {
        let ukr =
            UkrManifold::load(&root().join("skills/cap_turn/manifold.ukr")).map_err(|e| e.to_string())?;
        self.holds[side.index()] = None;
        let cfg = self.cfg.clone();
        let one = CycleParams { cycles: 1, ..params.clone() };
        let mut turns = Vec::new();
        for _ in 0..params.cycles {
            ukr_cycle(
                &mut RigHand { rig: self, side },
                &ukr,
                &one,
                &cfg,
                &AtomicBool::new(false),
                &mut |_| {},
            )
            .map_err(|e| e.to_string())?;
            turns.push(self.w.ground_truth());
        }
        Ok(turns)
    }

    /// `hand.open` to the prototype's pre-shape (`flat`: to the flat hand, as `hand.open`
    /// without a prototype).
    pub fn open(&mut self, side: Side, proto: &str) {
        let posture =
            if proto == "flat" { ambidex::hand::HandPosture::ZERO } else { self.proto(proto).pre_shape };
        self.holds[side.index()] = None;
        let cfg = self.cfg.clone();
        open(&mut RigHand { rig: self, side }, &posture, &cfg, &AtomicBool::new(false)).unwrap();
    }

    /// `arm.retract`: arm `side` back to rest, carrying nothing.
    pub fn retract(&mut self, side: Side) -> Result<(), String> {
        self.see();
        self.inputs.set_carried(side, None);
        self.planner.scene = self.inputs.scene(&self.cell);
        let rest = self.cell.arm(side).rest_q.clone();
        let (me, other) = (self.arm_q[side.index()].clone(), self.arm_q[side.other().index()].clone());
        let t = self
            .planner
            .plan_retract(side, &me, &rest, &other, self.speed_scale)
            .map_err(|e| e.to_string())?;
        self.follow(side, t, 1.0);
        self.inputs.set_grasped(side, None);
        Ok(())
    }

    /// The marker ids the camera's pixels show now (OpenCV's ArUco detector with the cell's
    /// vision settings), for `RIG_SEE=1`: what vision's gauge can see of the lid.
    #[cfg(feature = "vision")]
    pub fn markers_seen(&mut self) -> Vec<i32> {
        use ambidex_vision::config::VisionConfig;
        use ambidex_vision::detector::Detector;
        use ambidex_vision::source::RawFrame;
        let img = self.w.render_camera();
        let (width, height) = (img.width as usize, img.height as usize);
        let mat = RawFrame::new(img.data, width, height, width, 0.0).unwrap().to_mat().unwrap();
        let cfg = VisionConfig::load(root().join("config/vision.yaml")).unwrap();
        let detector = Detector::new(cfg.detector).unwrap();
        let mut ids: Vec<i32> = detector.detect(&mat).unwrap().iter().map(|d| d.id).collect();
        ids.sort();
        ids
    }

    /// `arm.retract` with `back_off_m`: the hand of arm `side` backs off `distance_m` straight
    /// out of its palm, at `speed_scale`.
    pub fn back_off(&mut self, side: Side, distance_m: f64, speed_scale: f64) -> Result<(), String> {
        self.see();
        let (me, other) = (self.arm_q[side.index()].clone(), self.arm_q[side.other().index()].clone());
        let t = self
            .planner
            .plan_back_off(side, &me, distance_m, &other, speed_scale)
            .map_err(|e| e.to_string())?;
        self.follow(side, t, 1.0);
        Ok(())
    }

    /// `arm.upright`: arm `side` stands the jar its hand holds upright, as vision sees it,
    /// about its point `point` (m).
    pub fn upright(&mut self, side: Side, point: [f64; 3]) -> Result<(), String> {
        self.see();
        self.inputs.set_carried(side, Some("jar"));
        self.planner.scene = self.inputs.scene(&self.cell);
        let at = self.inputs.world_pose("jar").unwrap();
        let (me, other) = (self.arm_q[side.index()].clone(), self.arm_q[side.other().index()].clone());
        let t = self
            .planner
            .plan_upright(side, &me, &other, &at, point.into(), self.upright_lean_rad, self.speed_scale)
            .map_err(|e| e.to_string())?;
        self.follow(side, t, 1.0);
        Ok(())
    }

    /// `arm.handover` (flexible) of the jar held by `holder`, the receiver's grasp by `proto` at
    /// `point`: the holder brings it, then the receiver reaches its grasp where the jar then is.
    pub fn handover(&mut self, holder: Side, proto: &str, point: [f64; 3]) -> Result<HandoverPlan, String> {
        let receiver = holder.other();
        self.see();
        let (object_from_receiver_tool, tool_palm_normal) =
            prototype_grasp(&self.proto(proto).palm_from_object, point, &self.cell.palm_from_grasp(receiver));
        let holder_q = self.arm_q[holder.index()].clone();
        let req = HandoverRequest {
            holder,
            mode: HandoverMode::Flexible,
            world_from_object: self.inputs.world_pose("jar").unwrap(),
            world_from_holder_tool: self.cell.arm(holder).chain.fk(&holder_q),
            holder_q: holder_q.clone(),
            receiver_q: self.arm_q[receiver.index()].clone(),
            object_from_receiver_tool,
            tool_palm_normal,
            receiver_turns_rad: vec![0.0, std::f64::consts::PI],
            approach_m: self.approach_m,
            line_step_m: 0.01,
            speed_scale: self.speed_scale,
        };
        self.inputs.set_carried(holder, Some("jar"));
        self.inputs.set_carried(receiver, Some("jar"));
        self.planner.scene = self.inputs.scene(&self.cell);
        let plan = plan_handover(&mut self.planner, &req)?;
        self.inputs.set_carried(receiver, None);
        let other = self.arm_q[receiver.index()].clone();
        let t = self
            .planner
            .plan_joints_routed(holder, &holder_q, &plan.solved.holder_q, &other, self.speed_scale)
            .map_err(|e| e.to_string())?;
        self.follow(holder, t, 0.5);
        // The receiver's grasp where the jar now is (as fresh sightings give it).
        self.see();
        self.inputs.set_grasped(receiver, Some("jar"));
        self.planner.scene = self.inputs.scene(&self.cell);
        let at = self.inputs.world_pose("jar").unwrap();
        // As the robot server aims.
        let at = receiver_aim(&at, self.proto(proto).upright);
        let (me, other) = (self.arm_q[receiver.index()].clone(), self.arm_q[holder.index()].clone());
        let mut why = None;
        for target in req.receiver_targets(at, plan.solved.receiver_turn_rad, Some(&plan.solved.receiver_q)) {
            match self.planner.plan_grasp(receiver, &target, &me, &other, self.speed_scale) {
                Ok(g) => {
                    self.follow(receiver, g.traj, 1.0);
                    return Ok(plan);
                }
                Err(e) => {
                    why.get_or_insert(e.to_string());
                }
            }
        }
        Err(format!("the {receiver} arm has no way to its grasp on the jar: {}", why.unwrap()))
    }

    /// `RIG_SNAP=DIR`: the world around the jar from the person's side, from the robot's
    /// left and from above, written to `DIR/s<seed>_<label>.png`.
    pub fn snap(&self, label: &str) {
        let Some(dir) = std::env::var_os("RIG_SNAP") else { return };
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        let img = self.w.snapshot_of_jar();
        img.save_png(&dir.join(format!("s{}_{label}.png", self.w.scenario().seed))).unwrap();
    }

    /// The point `point` of the object (in its frame, m) and the object's z axis, in the palm
    /// frame of `side`'s hand.
    pub fn in_palm(
        &self,
        side: Side,
        world_from_object: &Isometry3<f64>,
        point: [f64; 3],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let palm = self.tool(side) * self.cell.palm_from_grasp(side).inverse();
        let o = palm.inverse() * world_from_object;
        ((o * nalgebra::Point3::from(Vector3::from(point))).coords, o.rotation * Vector3::z())
    }

    /// The palm of `side`'s hand from the object `world_from_object` (m): where it sits in it.
    pub fn in_hand_m(&self, side: Side, world_from_object: &Isometry3<f64>) -> Vector3<f64> {
        (self.tool(side).inverse() * world_from_object).translation.vector
    }
}
