//! `ambidex node arm`, the robot server, as a process: on the kinematic arms and on the arms
//! of `ambidex node sim`.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use ambidex::bus::skill::{CallOptions, GoalEvent, SkillClient};
use ambidex::kinematics::cell::{Cell, Infeasible, Side};
use ambidex::wire::arm::{self as wire, ArmSide};
use ambidex::wire::topics;

use crate::common::*;

fn root() -> &'static std::path::Path {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn goal(q: &[f64]) -> wire::MoveJointsGoal {
    wire::MoveJointsGoal { side: ArmSide::Right, q_rad: q.to_vec(), speed_scale: Some(0.5) }
}

/// A clear goal for the right arm, some way from rest.
const REACH: [f64; 7] = [1.2, 0.5, 0.0, 1.3, 0.0, 0.6, 0.0];

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kinematic_arms_move_refuse_and_cancel() {
    let port = port();
    let _arm = spawn("arm1", port, &["node", "arm"]);
    let bus = bus("arm1", port).await;
    wait_skill(&bus, "arm.move_joints").await;
    let client = SkillClient::new(&bus, "test");
    let opts = CallOptions::timeout(Duration::from_secs(60));

    let r = client.call::<wire::MoveJoints>(&goal(&REACH), opts.clone()).await.unwrap();
    assert_eq!(r.side, ArmSide::Right);
    assert!(r.joint_error_rad < 1e-9 && r.tool_error_m < 1e-9, "{r:?}");
    for (a, b) in r.q_rad.iter().zip(REACH) {
        assert!((a - b).abs() < 1e-9);
    }

    // Outside a joint's limits: refused before anything moves, naming the joint.
    let mut far = REACH;
    far[1] = 3.0;
    let e = client.call::<wire::MoveJoints>(&goal(&far), opts.clone()).await.unwrap_err();
    assert_eq!(e.kind(), "rejected", "{e}");
    assert!(
        e.to_string().contains("unreachable: joint `right_j2` goal 3.000 rad is outside its limits"),
        "{e}"
    );
    // Malformed: a bad goal.
    let e = client.call::<wire::MoveJoints>(&goal(&REACH[..3]), opts.clone()).await.unwrap_err();
    assert_eq!(e.kind(), "bad_goal", "{e}");

    // A cancel decelerates along the path: the motion fails `cancelled`, and the arm rests on
    // the segment between where it started and its goal.
    let cell = Cell::load(root()).unwrap();
    let rest = cell.arm(Side::Right).rest_q.clone();
    let mut g = client
        .start::<wire::Retract>(
            &wire::RetractGoal { side: ArmSide::Right, speed_scale: Some(0.3), back_off_m: None },
            opts.clone(),
        )
        .await
        .unwrap();
    loop {
        match g.next().await.unwrap().unwrap() {
            GoalEvent::Feedback(f) if f.progress > 0.2 => break,
            GoalEvent::Feedback(_) => continue,
            GoalEvent::Done(r) => panic!("finished before the cancel: {r:?}"),
        }
    }
    g.cancel().await;
    let e = g.result().await.unwrap_err();
    assert!(e.is_cancelled(), "{e}");
    // From where it stopped, the arm takes the next goal.
    let r = client.call::<wire::MoveJoints>(&goal(&REACH), opts.clone()).await.unwrap();
    assert!(r.duration_s > 0.0);
    // arm.stop with nothing moving stops nothing.
    let s = client.call::<wire::Stop>(&wire::StopGoal { side: None }, opts.clone()).await.unwrap();
    assert!(s.stopped.is_empty(), "{s:?}");
    // A second motion while one runs is refused.
    let _moving = client
        .start::<wire::Retract>(
            &wire::RetractGoal { side: ArmSide::Right, speed_scale: Some(0.2), back_off_m: None },
            opts.clone(),
        )
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(200)).await;
    let e = client.call::<wire::MoveJoints>(&goal(&rest), opts.clone()).await.unwrap_err();
    assert!(e.to_string().contains("the right arm is busy with goal"), "{e}");
    let s = client.call::<wire::Stop>(&wire::StopGoal { side: Some(ArmSide::Right) }, opts).await.unwrap();
    assert_eq!(s.stopped, vec![ArmSide::Right]);
}

/// The stale-joint-state deadman of the tests that are not about it: the debug build's
/// simulated world, on a loaded 2-core machine, has gone 332 ms without a joint state
/// (the default is 300 ms; `a_silent_world_trips_the_deadman_into_a_protective_stop` keeps it).
const SLOW_SIM_DEADMAN_MS: &str = "1500";

/// The simulated world (no camera) and the robot server on it in cell `cell` (with
/// [`SLOW_SIM_DEADMAN_MS`]), and a bus once the server serves `skill`: the world, the server,
/// the bus and the port.
async fn sim_and_arm(cell: &str, skill: &str) -> (Proc, Proc, ambidex::bus::Bus, u16) {
    let port = port();
    let sim = spawn(cell, port, &["node", "sim", "--camera-hz", "0"]);
    let arm = spawn(cell, port, &["node", "arm", "--sim-world", "--deadman-ms", SLOW_SIM_DEADMAN_MS]);
    let bus = bus(cell, port).await;
    wait_skill(&bus, skill).await;
    (sim, arm, bus, port)
}

/// On the simulated world: every joint sample the simulated arms report during a reach and a
/// retract is inside the joint limits and the security box; a goal in collision or outside the
/// box is refused before the arm moves.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn simulated_arms_stay_within_limits_and_the_box() {
    let (_sim, _arm, bus, _port) = sim_and_arm("arm2", "arm.move_joints").await;
    let me = ambidex::bus::Node::join(&bus, "test").await.unwrap();
    let samples = record_arm_samples(&me).await;
    let client = SkillClient::new(&bus, "test");
    let opts = CallOptions::timeout(Duration::from_secs(120));
    let r = client.call::<wire::MoveJoints>(&goal(&REACH), opts.clone()).await.unwrap();
    assert!(r.joint_error_rad <= 0.02, "{r:?}");
    // Refused goals leave the arm where it is.
    let mut down = REACH;
    down[1] = 1.6;
    down[3] = 2.5;
    let e = client.call::<wire::MoveJoints>(&goal(&down), opts.clone()).await.unwrap_err();
    assert_eq!(e.kind(), "rejected", "{e}");
    assert!(e.to_string().contains("unreachable") || e.to_string().contains("collision_predicted"), "{e}");
    client
        .call::<wire::Retract>(
            &wire::RetractGoal { side: ArmSide::Right, speed_scale: None, back_off_m: None },
            opts,
        )
        .await
        .unwrap();
    assert_samples_inside(&samples.lock().unwrap());
}

type Samples = Arc<Mutex<Vec<(Side, Vec<f64>)>>>;

/// Records every joint state the simulated arms publish.
async fn record_arm_samples(me: &ambidex::bus::Node) -> Samples {
    let samples: Samples = Arc::default();
    for side in [Side::Right, Side::Left] {
        let sub = me.subscribe(&topics::sim_joints(side.arm_group())).await.unwrap();
        let sink = samples.clone();
        tokio::spawn(async move {
            while let Some(r) = sub.recv().await {
                sink.lock().unwrap().push((side, r.msg.position_rad));
            }
        });
    }
    samples
}

/// Every joint state the simulated arms published is inside the joint limits and the box.
fn assert_samples_inside(seen: &[(Side, Vec<f64>)]) {
    let cell = Cell::load(root()).unwrap();
    assert!(seen.len() > 100, "{} samples", seen.len());
    let mut latest = [cell.arm(Side::Right).rest_q.clone(), cell.arm(Side::Left).rest_q.clone()];
    for (side, q) in seen {
        let i = if *side == Side::Right { 0 } else { 1 };
        latest[i] = q.clone();
        for ((x, l), name) in
            q.iter().zip(cell.arm(*side).chain.limits()).zip(cell.arm(*side).chain.joint_names())
        {
            assert!(l.contains(*x), "{name} at {x} outside [{}, {}]", l.lower, l.upper);
        }
        if let Err(Infeasible::OutsideSecurityBox { link }) = cell.check(*side, q, &latest[1 - i]) {
            panic!("the simulated {side} arm's `{link}` left the security box at {q:?}");
        }
    }
}

/// `arm.reach_grasp` on the simulated arms: the right hand to the precision grasp on the lid of
/// the jar the simulated person presents, back to rest, and again; every joint state inside
/// the limits and the box.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn simulated_arm_reaches_for_the_lid_the_person_presents() {
    let (_sim, _arm, bus, _port) = sim_and_arm("arm6", "arm.reach_grasp").await;
    let me = ambidex::bus::Node::join(&bus, "test").await.unwrap();
    let samples = record_arm_samples(&me).await;
    let client = SkillClient::new(&bus, "test");
    let opts = CallOptions::timeout(Duration::from_secs(120));
    // The default scenario's person holds the jar at the hand-over pose, turned 90 deg; its lid
    // sits 9 cm up the jar's axis.
    let lid = wire::WorldPose {
        position_m: [0.45, 0.0, 0.29],
        quaternion_xyzw: Some([0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2]),
    };
    let goal = wire::ReachGraspGoal {
        side: ArmSide::Right,
        object: "lid".into(),
        grasp: "precision".into(),
        pose: Some(lid),
        grasp_point_m: Some([0.0, 0.0, 0.01]),
        strategy: wire::IkStrategy::Eq1,
        approach_m: None,
        speed_scale: None,
    };
    let r = client.call::<wire::ReachGrasp>(&goal, opts.clone()).await.unwrap();
    assert!(r.joint_error_rad <= 0.02 && r.tool_error_m < 0.02, "{r:?}");
    client
        .call::<wire::Retract>(
            &wire::RetractGoal { side: ArmSide::Right, speed_scale: None, back_off_m: None },
            opts.clone(),
        )
        .await
        .unwrap();
    // And again. (The hand-over of the jar, which needs a hand holding it, runs on the
    // simulated world in tests/sim/jar_handover.rs, and over the bus on the kinematic arms
    // below: here the person still holds the jar stiffly, and a hand-over where it is would
    // press the left hand against it.)
    let r = client.call::<wire::ReachGrasp>(&goal, opts).await.unwrap();
    assert!(r.joint_error_rad <= 0.02 && r.tool_error_m < 0.02, "{r:?}");
    assert_samples_inside(&samples.lock().unwrap());
}

/// `arm.reach_grasp` with the lid where the vision node reports it (camera frame): the hand
/// ends on the precision grasp; an unknown prototype, an object never seen and an unreachable
/// pose fail with their reasons.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kinematic_arm_reaches_for_the_lid_that_vision_reports() {
    use ambidex::bus::pubsub::Delivery;
    use ambidex::wire::vision::ObjectPose;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    let port = port();
    let _arm = spawn("arm3", port, &["node", "arm"]);
    let bus = bus("arm3", port).await;
    wait_skill(&bus, "arm.reach_grasp").await;
    let client = SkillClient::new(&bus, "test");
    let opts = CallOptions::timeout(Duration::from_secs(60));
    let reach = |object: &str, grasp: &str, pose: Option<wire::WorldPose>| wire::ReachGraspGoal {
        side: ArmSide::Right,
        object: object.into(),
        grasp: grasp.into(),
        pose,
        grasp_point_m: Some([0.0, 0.0, 0.01]),
        strategy: wire::IkStrategy::Eq1,
        approach_m: None,
        speed_scale: Some(1.0),
    };

    let e =
        client.call::<wire::ReachGrasp>(&reach("lid", "precision", None), opts.clone()).await.unwrap_err();
    assert_eq!(e.kind(), "rejected", "{e}");
    assert!(e.to_string().contains("`lid` has not been seen on vision/objects/lid"), "{e}");
    let e = client.call::<wire::ReachGrasp>(&reach("lid", "pinchh", None), opts.clone()).await.unwrap_err();
    assert_eq!(e.kind(), "bad_goal", "{e}");
    assert!(
        e.to_string().contains("unknown grasp prototype `pinchh`") && e.to_string().contains("precision"),
        "{e}"
    );

    // The vision node's sightings, in the simulated world's camera frame.
    let world_from_camera = ambidex::sim::scenario::CameraSpec::default().pose.isometry();
    let world_from_jar = Isometry3::from_parts(
        Translation3::new(0.46, 0.01, 0.2),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 1.7),
    );
    let world_from_lid = world_from_jar * Translation3::new(0.0, 0.0, 0.09);
    let me = ambidex::bus::Node::join(&bus, "vision").await.unwrap();
    let mut publishers = Vec::new();
    for (object, pose) in [("jar", world_from_jar), ("lid", world_from_lid)] {
        let p = me.publisher_on(&topics::vision_object(object), Delivery::Latest).await.unwrap();
        let camera_from_object = world_from_camera.inverse() * pose;
        let q = camera_from_object.rotation.coords;
        let msg = ObjectPose {
            t_s: 0.0,
            object: object.into(),
            visible: true,
            position_m: camera_from_object.translation.vector.into(),
            quaternion_xyzw: [q[0], q[1], q[2], q[3]],
        };
        publishers.push((p, msg));
    }
    for _ in 0..10 {
        for (p, msg) in &publishers {
            p.put(msg).await.unwrap();
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let r = client.call::<wire::ReachGrasp>(&reach("lid", "precision", None), opts.clone()).await.unwrap();
    let cell = Cell::load(root()).unwrap();
    let tool = cell.arm(Side::Right).chain.fk(&r.q_rad);
    // The grasp frame where the precision prototype puts it on the lid, its object frame 1 cm
    // above the lid's underside, turned about the lid's axis (Eq. 1): the same height and
    // distance from the axis, the same tilt of the tool's axes against the lid's.
    let grasps = ambidex::hand::grasp::GraspSet::load(&root().join("skills/grasps.yaml")).unwrap();
    let precision = grasps.prototypes.iter().find(|g| g.name == "precision").unwrap();
    let want = Translation3::new(0.0, 0.0, 0.01)
        * precision.palm_from_object.inverse()
        * cell.palm_from_grasp(Side::Right);
    let got = world_from_lid.inverse() * tool;
    let (p, w) = (got.translation.vector, want.translation.vector);
    assert!((p.z - w.z).abs() < 1e-3 && (p.xy().norm() - w.xy().norm()).abs() < 1e-3, "{p} vs {w}");
    for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
        assert!(((got.rotation * axis).z - (want.rotation * axis).z).abs() < 1e-3);
    }
    assert!(r.tool_error_m < 1e-6, "{r:?}");

    // Handing the jar to the left hand's power grasp: refused before anything moves, with how
    // many poses were tried and why they fail.
    let handover = wire::HandoverGoal {
        holder: ArmSide::Right,
        object: "jar".into(),
        mode: wire::HandoverKind::Flexible,
        grasp: "power".into(),
        grasp_point_m: None,
        speed_scale: Some(1.0),
    };
    let e = client.call::<wire::Handover>(&handover, opts.clone()).await.unwrap_err();
    assert_eq!(e.kind(), "rejected", "{e}");
    // The two grasps put the hands into each other wherever the jar is.
    assert!(e.to_string().contains("unreachable: no hand-over pose holds ("), "{e}");
    assert!(e.to_string().contains("wherever the object is (the grasps put the hands there)"), "{e}");
    let e = client
        .call::<wire::Handover>(
            &wire::HandoverGoal { grasp: "grip".into(), ..handover.clone() },
            opts.clone(),
        )
        .await
        .unwrap_err();
    assert_eq!(e.kind(), "bad_goal", "{e}");

    // Far beyond the arms: refused before it moves, from where it is.
    let far = wire::WorldPose { position_m: [3.0, 0.0, 0.3], quaternion_xyzw: None };
    let e = client
        .call::<wire::ReachGrasp>(&reach("lid", "precision", Some(far)), opts.clone())
        .await
        .unwrap_err();
    assert_eq!(e.kind(), "rejected", "{e}");
    assert!(e.to_string().contains("unreachable: no joint configuration reaches the grasp"), "{e}");

    // The left hand's wrap grasp, the jar where the flexible search puts it: both arms move,
    // and end with the hands in the relative pose of the two grasps.
    let wrap = wire::HandoverGoal { grasp: "wrap".into(), mode: wire::HandoverKind::Flexible, ..handover };
    let before = cell.arm(Side::Right).chain.fk(&r.q_rad);
    let h = client.call::<wire::Handover>(&wrap, opts.clone()).await.unwrap();
    assert_eq!(h.mode, wire::HandoverKind::Flexible);
    assert!(h.holder.tool_error_m < 1e-3 && h.receiver.tool_error_m < 1e-3, "{h:?}");
    let right = cell.arm(Side::Right).chain.fk(&h.holder.q_rad);
    let left = cell.arm(Side::Left).chain.fk(&h.receiver.q_rad);
    let proto = grasps.prototypes.iter().find(|g| g.name == "wrap").unwrap();
    let jar_from_left = Translation3::new(0.0, 0.0, 0.045)
        * proto.palm_from_object.inverse()
        * cell.palm_from_grasp(Side::Left);
    let right_from_jar = before.inverse() * world_from_jar;
    let want = right_from_jar * jar_from_left;
    let half_turn = right_from_jar
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
        * jar_from_left;
    let got = right.inverse() * left;
    let off = |w: &Isometry3<f64>| {
        ((got.translation.vector - w.translation.vector).norm(), got.rotation.angle_to(&w.rotation))
    };
    let (d, a) = if off(&want).0 < off(&half_turn).0 { off(&want) } else { off(&half_turn) };
    assert!(d < 2e-3 && a < 0.01, "the hands {d} m and {a} rad off the two grasps' relative pose");
    cell.check(Side::Right, &h.holder.q_rad, &h.receiver.q_rad).unwrap();
    cell.check(Side::Left, &h.receiver.q_rad, &h.holder.q_rad).unwrap();
}

/// A commander that dies mid-motion (SIGKILL of `ambidex arm move-joints`) stops the simulated
/// arm short of its goal, measured on the simulated world's joint states: the arm is killed early
/// in a slow motion (0.05 of its velocity limits, about 7 s long), and afterwards it covers less
/// than half of what was left. Alone on 2 cores the arm stays within 0.5 mrad of where it stops
/// from 447 to 463 ms after the kill on; the bound here, [`STILL_AFTER_KILL_BOUND`], is 5.4 times
/// that, so a loaded machine does not fail it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_killed_commander_stops_the_arm_short_of_its_goal() {
    use std::time::Instant;
    let (_sim, arm, bus, port) = sim_and_arm("arm4", "arm.move_joints").await;
    type Seen = Arc<Mutex<Vec<(Instant, Vec<f64>)>>>;
    let seen: Seen = Arc::default();
    let me = ambidex::bus::Node::join(&bus, "test").await.unwrap();
    let sub = me.subscribe(&topics::sim_joints(Side::Right.arm_group())).await.unwrap();
    let sink = seen.clone();
    tokio::spawn(async move {
        while let Some(r) = sub.recv().await {
            sink.lock().unwrap().push((Instant::now(), r.msg.position_rad));
        }
    });
    let cell = Cell::load(root()).unwrap();
    let rest = cell.arm(Side::Right).rest_q.clone();
    let q = REACH.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(",");
    let commander =
        spawn("arm4", port, &["arm", "move-joints", "--side", "right", "--q", &q, "--speed", "0.05"]);
    let to_goal = |q: &[f64]| q.iter().zip(REACH).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // Moving: some joint 0.02 rad from rest.
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let moved = seen
            .lock()
            .unwrap()
            .last()
            .is_some_and(|(_, q)| q.iter().zip(&rest).any(|(a, b)| (a - b).abs() > 0.02));
        if moved {
            break;
        }
        assert!(Instant::now() < deadline, "the arm never moved");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    commander.signal(9);
    let killed = Instant::now();
    let left_at_kill = to_goal(&seen.lock().unwrap().last().unwrap().1);
    // Wait for the server's word that the commander vanished, then for the arm to stay within
    // 0.5 mrad of one posture for 0.5 s.
    let warned = arm.wait_for("vanished", Duration::from_secs(30));
    assert!(warned.is_some_and(|l| l.contains("commander")), "the robot server did not say why it stopped");
    let near = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 5e-4);
    // When the arm last was further than that from where it ended.
    let settled_at = |s: &[(Instant, Vec<f64>)]| {
        let end = &s.last().unwrap().1;
        s.iter().rposition(|(_, q)| !near(q, end)).map(|k| s[k + 1].0).unwrap_or(killed)
    };
    let deadline = Instant::now() + Duration::from_secs(30);
    let samples = loop {
        let after: Vec<_> = seen.lock().unwrap().iter().filter(|(t, _)| *t >= killed).cloned().collect();
        if after.len() > 10
            && after.last().unwrap().0.duration_since(settled_at(&after)) > Duration::from_millis(500)
        {
            break after;
        }
        assert!(Instant::now() < deadline, "the arm did not come to rest within 30 s of the kill");
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    let still_after = settled_at(&samples).duration_since(killed);
    eprintln!("the arm was still {} ms after the commander was killed", still_after.as_millis());
    assert!(still_after <= STILL_AFTER_KILL_BOUND, "still only {still_after:?} after the kill");
    let left_at_end = to_goal(&samples.last().unwrap().1);
    assert!(
        left_at_end > 0.5 * left_at_kill,
        "the stop did not happen: {left_at_kill} rad from the goal at the kill, {left_at_end} rad at rest"
    );
}

/// 5.4 times the 447-463 ms that the arm takes to be still after its commander's kill, alone on
/// 2 cores (2026-12-24, three runs).
const STILL_AFTER_KILL_BOUND: Duration = Duration::from_millis(2500);

/// The simulated world dies mid-motion: the joint states stop, the deadman stops the arm and
/// latches a protective stop; the next goal is refused saying so until `arm.recover`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_silent_world_trips_the_deadman_into_a_protective_stop() {
    let port = port();
    let sim = spawn("arm5", port, &["node", "sim", "--camera-hz", "0"]);
    let _arm = spawn("arm5", port, &["node", "arm", "--sim-world"]);
    let bus = bus("arm5", port).await;
    wait_skill(&bus, "arm.move_joints").await;
    let client = SkillClient::new(&bus, "test");
    let opts = CallOptions::timeout(Duration::from_secs(60));
    // Slowly (the motion lasts the world's seconds, which a loaded machine may run through in
    // bursts): the kill comes mid-motion.
    let slow = wire::MoveJointsGoal { speed_scale: Some(0.2), ..goal(&REACH) };
    let mut g = client.start::<wire::MoveJoints>(&slow, opts.clone()).await.unwrap();
    loop {
        match g.next().await.unwrap().unwrap() {
            GoalEvent::Feedback(f) if f.progress > 0.1 => break,
            GoalEvent::Feedback(_) => continue,
            GoalEvent::Done(r) => panic!("finished before the world died: {r:?}"),
        }
    }
    sim.signal(9);
    let e = g.result().await.unwrap_err();
    assert_eq!(e.kind(), "aborted", "{e}");
    assert!(e.to_string().contains("deadman: no joint state of the right arm for"), "{e}");
    let e = client
        .call::<wire::Retract>(
            &wire::RetractGoal { side: ArmSide::Right, speed_scale: None, back_off_m: None },
            opts.clone(),
        )
        .await
        .unwrap_err();
    assert_eq!(e.kind(), "rejected", "{e}");
    assert!(
        e.to_string().contains("protective_stop: the right arm stopped for deadman: no joint state"),
        "{e}"
    );
    assert!(e.to_string().contains("call arm.recover"), "{e}");
    // The other arm is not latched; recovering the right one clears it.
    let r =
        client.call::<wire::Recover>(&wire::RecoverGoal { side: ArmSide::Left }, opts.clone()).await.unwrap();
    assert_eq!(r.was, "idle");
    let r = client
        .call::<wire::Recover>(&wire::RecoverGoal { side: ArmSide::Right }, opts.clone())
        .await
        .unwrap();
    assert_eq!(r.was, "protective_stop");
    let r = client.call::<wire::Recover>(&wire::RecoverGoal { side: ArmSide::Right }, opts).await.unwrap();
    assert_eq!(r.was, "idle");
}
