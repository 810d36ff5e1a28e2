//! The shipped hand, arm and cell descriptions, the cell's feasibility test and the reach map.

use std::path::Path;
use std::time::Duration;

use crate::chain_and_ik::counted;
use crate::tempdir;
use ambidex::kinematics::cell::{Cell, Infeasible, Side};
use ambidex::kinematics::reach_map::{self, ReachMapConfig};
use ambidex::kinematics::symmetry::Strategy;
use ambidex::kinematics::{load_urdf_file, IkSolver, IkStatus, IkTarget, JointKind, SerialChain};
use tempdir::TempDir;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shadow_hands_have_24_joints_coupled_and_mirrored() {
    let r = load_urdf_file(root().join("config/robots/shadow_hand_right.urdf")).unwrap();
    let l = load_urdf_file(root().join("config/robots/shadow_hand_left.urdf")).unwrap();
    for m in [&r, &l] {
        let moving: Vec<_> = m.joints.iter().filter(|j| j.kind == JointKind::Revolute).collect();
        assert_eq!(moving.len(), 24);
        for f in ["FF", "MF", "RF", "LF"] {
            let j1 = &m.joints[m.joint_index(&format!("{f}J1")).unwrap()];
            let mimic = j1.mimic.expect("J1 follows J2");
            assert_eq!(m.joints[mimic.master].name, format!("{f}J2"));
        }
    }
    // Fingertips at the zero posture: the left hand is the right one mirrored in x.
    for tip in ["FFtip", "LFtip", "THtip"] {
        let pr = SerialChain::new(&r, "forearm", tip).unwrap();
        let pl = SerialChain::new(&l, "forearm", tip).unwrap();
        let (a, b) = (pr.fk(&vec![0.0; pr.dof()]), pl.fk(&vec![0.0; pl.dof()]));
        let (a, b) = (a.translation.vector, b.translation.vector);
        assert!(
            (a.x + b.x).abs() < 1e-12 && (a.y - b.y).abs() < 1e-12 && (a.z - b.z).abs() < 1e-12,
            "{tip}: {a} vs {b}"
        );
    }
    // Middle finger length from the knuckle: 0.045 + 0.025 + 0.026.
    let mf = SerialChain::new(&r, "palm", "MFtip").unwrap();
    let t = mf.fk(&vec![0.0; mf.dof()]).translation.vector;
    assert!((t.z - (0.099 + 0.096)).abs() < 1e-12);
}

#[test]
fn other_arms_solve_the_trac_ik_protocol() {
    for file in ["iiwa14_like.urdf", "panda_like.urdf"] {
        let m = load_urdf_file(root().join("config/robots").join(file)).unwrap();
        let c = SerialChain::new(&m, "base_link", "flange").unwrap();
        assert_eq!(c.dof(), 7);
        let cfg = counted(200);
        let mut s = IkSolver::new(c, cfg);
        let r = ambidex::kinematics::trac_ik_protocol::run(&mut s, 40, 3);
        assert!(r.success_rate >= 0.95, "{file}: {r:?}");
    }
}

#[test]
fn vendor_urdfs_load_and_solve_the_trac_ik_protocol() {
    // Files as users bring them (pybullet_data's iiwa and Franka's Panda), unchanged.
    for (file, base, tip) in [
        ("vendor/kuka_iiwa14.urdf", "lbr_iiwa_link_0", "lbr_iiwa_link_7"),
        ("vendor/franka_panda.urdf", "panda_link0", "panda_link8"),
    ] {
        let m = load_urdf_file(root().join("config/robots").join(file)).unwrap();
        let c = SerialChain::new(&m, base, tip).unwrap();
        assert_eq!(c.dof(), 7, "{file}");
        let cfg = counted(200);
        let mut s = IkSolver::new(c, cfg);
        let r = ambidex::kinematics::trac_ik_protocol::run(&mut s, 40, 5);
        assert!(r.success_rate >= 0.95, "{file}: {r:?}");
    }
}

#[test]
fn cell_feasibility_sees_the_box_the_table_and_the_rest_posture() {
    let cell = Cell::load(root()).unwrap();
    let right = cell.arm(Side::Right);
    assert_eq!(right.chain.dof(), 7);
    let left_rest = cell.arm(Side::Left).rest_q.clone();
    assert_eq!(cell.check(Side::Right, &right.rest_q, &left_rest), Ok(()));
    assert_eq!(cell.check(Side::Left, &left_rest, &right.rest_q), Ok(()));
    // Hanging straight down: the hand goes through the table.
    let down = vec![0.0; 7];
    match cell.check(Side::Right, &down, &left_rest) {
        Err(Infeasible::Collision { with, .. }) => assert_eq!(with, "table"),
        Err(Infeasible::OutsideSecurityBox { .. }) => {}
        other => panic!("arm through the table: {other:?}"),
    }
    // Swung out sideways (shoulder pitch about the base x axis): the elbow leaves the box.
    let side = vec![0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert!(matches!(cell.check(Side::Right, &side, &left_rest), Err(Infeasible::OutsideSecurityBox { .. })));
    // The cell is one tree with both arms: a chain from one grasp frame to the other.
    let across = SerialChain::new(&cell.model, "right_grasp", "left_grasp").unwrap();
    assert_eq!(across.dof(), 2 * 7 + 4);
    // IK into a pose in front of the robot.
    let target = right.chain.fk(&right.rest_q);
    let mut s = IkSolver::new(right.chain.clone(), counted(200));
    let r = s.solve(&IkTarget::Pose(target), &right.chain.mid_configuration()).unwrap();
    assert_eq!(r.status, IkStatus::Converged);
}

#[test]
fn reach_map_search_picks_whatever_eq1_picks_and_draws() {
    let cell = Cell::load(root()).unwrap();
    let cfg = ReachMapConfig {
        xs_m: vec![0.65, 0.85],
        ys_m: vec![-0.45],
        heights_m: vec![0.0, 0.3],
        rotation_step_deg: 180.0,
        search_steps: 4,
        // Bounded by restarts, not by time, so the debug build gives the same answers.
        ik_timeout: Duration::from_secs(30),
        ik_max_restarts: 3,
        ..ReachMapConfig::default()
    };
    let eq1 = reach_map::run(&cell, Strategy::Eq1, &cfg);
    let search = reach_map::run(&cell, Strategy::Search, &cfg);
    assert_eq!(eq1.total, 2 * 2 * 2);
    assert_eq!(search.total, eq1.total);
    for (a, b) in eq1.poses.iter().zip(&search.poses) {
        assert!(!a.pick_ok || b.pick_ok, "search must keep eq1's picks: {a:?} vs {b:?}");
        assert!(!b.handover_ok || b.pick_ok);
    }
    assert!(search.pick_ok > 0, "{search:?}");
    let json = serde_json::to_value(&search).unwrap();
    assert!(json["poses"].is_array() && json["pick_ok"].is_u64() && json["handover_ok"].is_u64());
    let dir = TempDir::new("reach");
    let png = dir.join("reach.png");
    reach_map::draw_png(&search, &cfg, [(0.0, -0.4), (0.0, 0.4)], &png).unwrap();
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
}

#[test]
fn cell_sees_the_hand_hitting_its_own_upper_arm() {
    let cell = Cell::load(root()).unwrap();
    let left_rest = cell.arm(Side::Left).rest_q.clone();
    // Fold elbow and wrist (all within limits) until the hand comes back to the upper arm.
    let mut hits = Vec::new();
    for i in 0..=12 {
        for k in 0..=12 {
            let j4 = -2.39 + 4.78 * i as f64 / 12.0;
            let j6 = -2.88 + 5.76 * k as f64 / 12.0;
            let q = vec![std::f64::consts::FRAC_PI_2, 0.6, 0.0, j4, 0.0, j6, 0.0];
            if let Err(Infeasible::Collision { link, with }) = cell.check(Side::Right, &q, &left_rest) {
                hits.push((link, with));
            }
        }
    }
    let upper = ["right_link1", "right_link2", "right_link3"];
    assert!(
        hits.iter().any(|(l, w)| upper.contains(&w.as_str()) && !upper.contains(&l.as_str())),
        "no hand / upper-arm collision found: {hits:?}"
    );
}

/// Both arms at the hand-over, the left taking the jar with the `wrap` prototype: the flexible
/// search holds wherever the fixed pose does (that pose is its first candidate) and more, and
/// every pose that does not hold says why.
#[test]
fn the_flexible_hand_over_holds_where_the_fixed_one_does_and_more() {
    use ambidex::hand::grasp::GraspSet;
    use ambidex::kinematics::handover::HandoverMode;
    let cell = Cell::load(root()).unwrap();
    let grasps = GraspSet::load(&root().join("skills/grasps.yaml")).unwrap();
    let (wrap, precision) = (grasps.get("wrap").unwrap(), grasps.get("precision").unwrap());
    let check = |mode| {
        reach_map::HandoverCheck::new(
            &cell,
            mode,
            &wrap.palm_from_object,
            [0.0, 0.0, 0.045],
            &precision.target.q_rad,
            &wrap.pre_shape.q_rad,
        )
    };
    let cfg = |mode| ReachMapConfig {
        xs_m: vec![0.75],
        ys_m: vec![-0.75],
        heights_m: vec![0.15],
        rotation_step_deg: 60.0,
        search_steps: 12,
        ik_timeout: Duration::from_secs(30),
        ik_max_restarts: 3,
        handover: Some(check(mode)),
        ..ReachMapConfig::default()
    };
    let fixed = reach_map::run(&cell, Strategy::Search, &cfg(HandoverMode::Fixed));
    let flexible = reach_map::run(&cell, Strategy::Search, &cfg(HandoverMode::Flexible));
    assert_eq!((fixed.total, flexible.total), (6, 6));
    for (a, b) in fixed.poses.iter().zip(&flexible.poses) {
        assert!(!a.handover_ok || b.handover_ok, "fixed held, flexible not: {a:?} vs {b:?}");
        for p in [a, b] {
            assert_eq!(p.handover_ok, p.failure.is_none(), "{p:?}");
        }
    }
    assert!(
        flexible.handover_ok > fixed.handover_ok,
        "fixed {} flexible {}",
        fixed.handover_ok,
        flexible.handover_ok
    );
    // Where the fixed pose fails because the right hand's fingers (on the lid) meet the left
    // palm, the grasps put the hands there wherever the jar goes: with that one turn of the
    // left hand's grasp, the flexible search stops at its first candidate and says so.
    let one_turn = |mode| {
        let mut c = cfg(mode);
        c.handover.as_mut().unwrap().receiver_turns_rad = vec![0.0];
        c
    };
    let fixed = reach_map::run(&cell, Strategy::Search, &one_turn(HandoverMode::Fixed));
    let flexible = reach_map::run(&cell, Strategy::Search, &one_turn(HandoverMode::Flexible));
    let mut hands = 0;
    for (a, b) in fixed.poses.iter().zip(&flexible.poses) {
        if a.failure.as_deref().is_some_and(|f| f.contains("right_") && f.contains("`left_palm`")) {
            let f = b.failure.as_deref().unwrap_or_default();
            assert!(f.contains("(1 tried)") && f.contains("wherever the object is"), "{f}");
            hands += 1;
        }
    }
    assert!(hands > 0, "{:?}", fixed.poses);
}
