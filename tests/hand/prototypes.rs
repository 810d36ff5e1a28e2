//! Grasp prototypes on the kinematic hand: a power grasp on a cylinder holds with at least
//! three fingers, a grasp on nothing fails with a reason, every shipped prototype holds its
//! nominal object, fingers stop on the surface, and grasps.yaml errors are located.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use ambidex::hand::backend::{ContactObject, ContactShape, DEFAULT_CONTACT_STIFFNESS_N_PER_M};
use ambidex::hand::grasp::{grasp, open, GraspSet, RoutineConfig};
use ambidex::hand::{Finger, HandBackend, HandError, HandModel, HandPosture, KinematicHand};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn model() -> HandModel {
    HandModel::load(root().join("config/robots/shadow_hand_right.urdf")).unwrap()
}

fn grasps() -> GraspSet {
    GraspSet::load(&root().join("skills/grasps.yaml")).unwrap()
}

fn hand_with(proto_name: &str, with_object: bool) -> (KinematicHand, ambidex::hand::grasp::GraspPrototype) {
    let set = grasps();
    let proto = set.get(proto_name).unwrap().clone();
    let mut hand = KinematicHand::new(model(), HandPosture::ZERO);
    if with_object {
        hand = hand.with_object(ContactObject {
            palm_from_object: proto.palm_from_object,
            shape: proto.object.expect("prototype names its object"),
            stiffness_n_per_m: DEFAULT_CONTACT_STIFFNESS_N_PER_M,
        });
    }
    (hand, proto)
}

#[test]
fn power_grasp_on_a_cylinder_touches_with_at_least_three_fingers() {
    let (mut hand, proto) = hand_with("power", true);
    let cfg = RoutineConfig::new(hand.model().max_speed_rad_s);
    let mut feedback = 0;
    let o = grasp(&mut hand, &proto, &cfg, &AtomicBool::new(false), &mut |_| feedback += 1).unwrap();
    assert!(o.success, "{o:?}");
    assert!(o.touching.len() >= 3, "{o:?}");
    assert!(o.touching.iter().all(|c| c.force_n >= proto.force_threshold_n));
    assert!(feedback > 10);
    // The fingers stopped on the surface: no fingertip centre deeper than its pad.
    let obj = hand.object.unwrap();
    for f in Finger::ALL {
        let d = obj.signed_distance_m(&hand.model().fingertip_m(&hand.measured(), f));
        assert!(d >= hand.fingertip_radius_m - 1e-6, "{f:?} at {d}");
    }
    // Per-finger stop: the touching fingers stopped short of the target.
    for c in &o.touching {
        let j = c.finger.joints();
        let m = hand.measured();
        assert!(
            j.clone().any(|k| (m.q_rad[k] - proto.target.q_rad[k]).abs() > 0.05),
            "{:?} closed fully",
            c.finger
        );
    }
    // Opening releases the contact.
    open(&mut hand, &proto.pre_shape, &cfg, &AtomicBool::new(false)).unwrap();
    assert!(hand.fingertip_forces_n().iter().all(|f| *f == 0.0), "{:?}", hand.fingertip_forces_n());
}

#[test]
fn the_squeeze_presses_harder_than_the_touch_and_spares_fingers_that_touch_nothing() {
    let (mut touch_only, mut proto) = hand_with("power", true);
    assert!(proto.squeeze_rad > 0.0, "power squeezes");
    let cfg = RoutineConfig::new(touch_only.model().max_speed_rad_s);
    let squeezed =
        grasp(&mut hand_with("power", true).0, &proto, &cfg, &AtomicBool::new(false), &mut |_| {}).unwrap();
    proto.squeeze_rad = 0.0;
    let touched = grasp(&mut touch_only, &proto, &cfg, &AtomicBool::new(false), &mut |_| {}).unwrap();
    assert!(squeezed.success && touched.success);
    for c in &touched.touching {
        let f = squeezed.forces_n[c.finger.index()];
        assert!(f > 2.0 * c.force_n, "{:?}: {f} N squeezed against {} N touched", c.finger, c.force_n);
    }
    // On nothing, no finger touched, so the squeeze moves none: the same outcome.
    let (mut empty, proto) = hand_with("power", false);
    let o = grasp(&mut empty, &proto, &cfg, &AtomicBool::new(false), &mut |_| {}).unwrap();
    assert!(!o.success && o.forces_n.iter().all(|f| *f == 0.0), "{o:?}");
}

#[test]
fn grasp_on_nothing_fails_with_a_reason() {
    let (mut hand, proto) = hand_with("power", false);
    let cfg = RoutineConfig::new(hand.model().max_speed_rad_s);
    let o = grasp(&mut hand, &proto, &cfg, &AtomicBool::new(false), &mut |_| {}).unwrap();
    assert!(!o.success);
    assert!(o.touching.is_empty());
    assert_eq!(
        o.reason.as_deref(),
        Some("closed fully, only 0 of 3 required fingers touched (threshold 1.00 N)")
    );
    // It really closed to the target.
    assert!(hand.measured().max_abs_diff(&proto.target.clamped(&hand.model().limits)) < 1e-3);
}

#[test]
fn every_shipped_prototype_holds_its_object_and_cancel_stops() {
    for name in ["power", "pinch", "precision", "lid", "wrap", "cup"] {
        let (mut hand, proto) = hand_with(name, true);
        let cfg = RoutineConfig::new(hand.model().max_speed_rad_s);
        let o = grasp(&mut hand, &proto, &cfg, &AtomicBool::new(false), &mut |_| {}).unwrap();
        assert!(o.success, "{name}: {o:?}");
    }
    let (mut hand, proto) = hand_with("power", true);
    let cfg = RoutineConfig::new(hand.model().max_speed_rad_s);
    let e = grasp(&mut hand, &proto, &cfg, &AtomicBool::new(true), &mut |_| {}).unwrap_err();
    assert!(matches!(e, HandError::Cancelled { .. }), "{e}");
    assert!(grasps()
        .get("hook")
        .unwrap_err()
        .to_string()
        .contains("have: cup, lid, pinch, power, precision, wrap"));
}

#[test]
fn a_sphere_stops_a_single_finger_with_a_spring_force() {
    let m = model();
    let mut bent = HandPosture::ZERO;
    bent.set("FFJ3", 1.2);
    let tip = m.fingertip_m(&bent, Finger::Index);
    let sphere = ContactObject {
        palm_from_object: Isometry3::from_parts(Translation3::from(tip), UnitQuaternion::identity()),
        shape: ContactShape::Sphere { radius_m: 0.01 },
        stiffness_n_per_m: 500.0,
    };
    let mut hand = KinematicHand::new(m, HandPosture::ZERO).with_object(sphere);
    hand.command(bent);
    for _ in 0..200 {
        hand.step(0.01);
    }
    let f = hand.fingertip_forces_n();
    assert!(f[Finger::Index.index()] > 1.0, "{f:?}");
    assert_eq!(f[Finger::Thumb.index()], 0.0);
    assert!(hand.measured().q_rad[3] < 1.2 - 0.05);
}

fn located(text: &str) -> (usize, usize, String) {
    match GraspSet::parse(text, Path::new("g.yaml")) {
        Err(HandError::Parse { line, column, reason, .. }) => (line, column, reason),
        other => panic!("expected a located error, got {other:?}"),
    }
}

const GOOD: &str = "prototypes:
  power:
    fingers: [thumb, index, middle]
    pre_shape_deg: {THJ4: 30}
    target_deg: {FFJ3: 80, MFJ3: 80}
    palm_from_object: {xyz_m: [0, -0.05, 0.1]}
    force_threshold_n: 1.0
    min_touching_fingers: 2
";

#[test]
fn grasps_yaml_errors_are_located() {
    let set = GraspSet::parse(GOOD, Path::new("g.yaml")).unwrap();
    assert!((set.get("power").unwrap().target.get("FFJ3").unwrap() - 80f64.to_radians()).abs() < 1e-12);

    let (line, col, reason) = located(&GOOD.replace("MFJ3: 80", "MFJ9: 80"));
    assert_eq!(line, 5);
    assert!(col > 10, "column {col}");
    assert!(reason.contains("unknown joint `MFJ9`") && reason.contains("WRJ2"), "{reason}");

    let (line, _, reason) = located(&GOOD.replace("thumb, index", "thumb, pointer"));
    assert_eq!(line, 3);
    assert!(reason.contains("pointer") && reason.contains("index"), "{reason}");

    let (line, _, reason) = located(&GOOD.replace("    min_touching_fingers: 2\n", ""));
    assert!(line >= 2 && reason.contains("min_touching_fingers"), "{reason}");

    let (line, _, reason) = located(&GOOD.replace("min_touching_fingers: 2", "min_touching_fingers: 5"));
    assert_eq!(line, 2);
    assert!(reason.contains("prototype `power`") && reason.contains("between 1 and the 3"), "{reason}");

    let (_, _, reason) =
        located(&GOOD.replace("force_threshold_n: 1.0", "force_threshold_n: 1.0\n    speed: 3"));
    assert!(reason.contains("unknown field `speed`"), "{reason}");

    let (line, _, reason) =
        located(&GOOD.replace("force_threshold_n: 1.0", "force_threshold_n: 1.0\n    squeeze_deg: 90"));
    assert_eq!(line, 2);
    assert!(reason.contains("squeeze_deg") && reason.contains("90"), "{reason}");

    // A kept grip counted lost after no time at all.
    let (_, _, reason) =
        located(&GOOD.replace("force_threshold_n: 1.0", "force_threshold_n: 1.0\n    lost_after_s: 0"));
    assert!(reason.contains("lost_after_s") && reason.contains("positive"), "{reason}");
    // A kept grip that would open fingers pressing what it must press at least.
    let (_, _, reason) =
        located(&GOOD.replace("force_threshold_n: 1.0", "force_threshold_n: 1.0\n    hold_max_n: 1.5"));
    assert!(reason.contains("hold_max_n") && reason.contains("1.5"), "{reason}");
    let set = GraspSet::parse(
        &GOOD.replace(
            "force_threshold_n: 1.0",
            "force_threshold_n: 1.0\n    lost_after_s: 1.5\n    upright: true\n    hold_max_n: 3",
        ),
        Path::new("g.yaml"),
    )
    .unwrap();
    let p = set.get("power").unwrap();
    assert!(p.upright && p.lost_after_s == 1.5 && p.hold_max_n == 3.0);
    assert_eq!(grasps().get("pinch").unwrap().hold_max_n, ambidex::hand::grasp::GRIP_HOLD_MAX_N);
    assert_eq!(grasps().get("pinch").unwrap().lost_after_s, ambidex::hand::grasp::GRIP_LOST_AFTER_S);

    let e = GraspSet::load(Path::new("/nonexistent/grasps.yaml")).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/grasps.yaml"), "{e}");
}
