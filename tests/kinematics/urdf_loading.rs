//! Real-world URDF quirks load; malformed files are errors naming the element and the reason.

use ambidex::kinematics::{load_urdf_file, load_urdf_str, JointKind, SerialChain, UrdfError};

const REAL_WORLD: &str = r#"<!-- exported by some CAD tool, before the declaration -->
<?xml version="1.0" encoding="utf-8"?>
<robot name="torso" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="torso"/>
  <gazebo reference="torso"><material>Gazebo/Grey</material></gazebo>
  <link name="l_shoulder"/><link name="l_upper"/><link name="l_hand"/>
  <link name="r_shoulder"/><link name="r_upper"/><link name="r_hand"/>
  <link name="r_finger_a"/><link name="r_finger_b"/>
  <joint name="l_mount" type="fixed">
    <parent link="torso"/><child link="l_shoulder"/><origin xyz="0 0.3 1.2" rpy="1.5708 0 0"/>
  </joint>
  <joint name="l_j1" type="revolute">
    <parent link="l_shoulder"/><child link="l_upper"/><axis xyz="0 0 1"/>
    <!-- partial limit: no velocity, no effort -->
    <limit lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="l_j2" type="continuous">
    <parent link="l_upper"/><child link="l_hand"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="r_mount" type="fixed">
    <parent link="torso"/><child link="r_shoulder"/><origin xyz="0 -0.3 1.2" rpy="-1.5708 0 0"/>
  </joint>
  <joint name="r_j1" type="revolute">
    <!-- no limit element at all -->
    <parent link="r_shoulder"/><child link="r_upper"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="r_j2" type="revolute">
    <parent link="r_upper"/><child link="r_hand"/><origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit upper="2.0" effort="10" velocity="1"/>
    <safety_controller soft_lower_limit="-1" soft_upper_limit="1" k_velocity="1"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="r_fa" type="revolute">
    <parent link="r_hand"/><child link="r_finger_a"/><origin xyz="0 0 0.1"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1.57" effort="1" velocity="1"/>
  </joint>
  <joint name="r_fb" type="revolute">
    <parent link="r_finger_a"/><child link="r_finger_b"/><origin xyz="0 0 0.04"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1.57" effort="1" velocity="1"/>
    <mimic joint="r_fa" multiplier="0.5" offset="0.1"/>
  </joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type>
    <joint name="r_j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
  </transmission>
  <vendor:extra xmlns:vendor="http://example.com">anything</vendor:extra>
</robot>
"#;

#[test]
fn real_world_quirks_load() {
    let m = load_urdf_str(REAL_WORLD, "torso.urdf").expect("loads");
    let j = |n: &str| &m.joints[m.joint_index(n).unwrap()];
    assert_eq!(j("l_j1").limits.lower, -1.5);
    assert_eq!(j("l_j1").limits.upper, 1.5);
    assert_eq!(j("l_j2").kind, JointKind::Continuous);
    assert!(!j("l_j2").limits.is_bounded());
    // Missing <limit>: unbounded rather than [0, 0].
    assert!(j("r_j1").limits.lower.is_infinite() && j("r_j1").limits.upper.is_infinite());
    // Partial <limit>: the written side only.
    assert!(j("r_j2").limits.lower.is_infinite());
    assert_eq!(j("r_j2").limits.upper, 2.0);
    let mimic = j("r_fb").mimic.expect("mimic");
    assert_eq!(m.joints[mimic.master].name, "r_fa");
    assert_eq!((mimic.multiplier, mimic.offset), (0.5, 0.1));
    assert_eq!(m.roots().count(), 1);
}

#[test]
fn two_arms_in_one_tree_give_chains_between_any_links() {
    let m = load_urdf_str(REAL_WORLD, "torso.urdf").unwrap();
    let left = SerialChain::new(&m, "torso", "l_hand").unwrap();
    let right = SerialChain::new(&m, "torso", "r_finger_b").unwrap();
    assert_eq!(left.joint_names(), ["l_j1", "l_j2"]);
    // The mimic joint is driven by its master: one variable for both finger joints.
    assert_eq!(right.joint_names(), ["r_j1", "r_j2", "r_fa"]);
    // Hand to hand through the torso: FK equals the composition of the two root chains.
    let across = SerialChain::new(&m, "l_hand", "r_hand").unwrap();
    assert_eq!(across.joint_names(), ["l_j2", "l_j1", "r_j1", "r_j2"]);
    let ql = [0.3, -0.7];
    let qr = [1.1, 0.4];
    let t_l = SerialChain::new(&m, "torso", "l_hand").unwrap().fk(&ql);
    let t_r = SerialChain::new(&m, "torso", "r_hand").unwrap().fk(&qr);
    let t = across.fk(&[ql[1], ql[0], qr[0], qr[1]]);
    let expect = t_l.inverse() * t_r;
    assert!((t.to_homogeneous() - expect.to_homogeneous()).abs().max() < 1e-12);
}

fn expect_invalid(text: &str, element: &str, reason: &str, line: u32) {
    match load_urdf_str(text, "bad.urdf") {
        Err(e @ UrdfError::Invalid { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains(element), "`{msg}` should name {element}");
            assert!(msg.contains(reason), "`{msg}` should say {reason}");
            assert!(msg.starts_with(&format!("bad.urdf:{line}:")), "`{msg}` should be at line {line}");
        }
        other => panic!("expected an Invalid error for {element}, got {other:?}"),
    }
}

fn two_links(joint: &str) -> String {
    format!("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n{joint}\n</robot>")
}

#[test]
fn unknown_parent_link_is_located() {
    let t = two_links(
        r#"<joint name="j" type="revolute"><parent link="nope"/><child link="b"/><axis xyz="0 0 1"/></joint>"#,
    );
    expect_invalid(&t, "<joint name=\"j\">", "<parent link=\"nope\"/> names a link that does not exist", 4);
}

#[test]
fn cycle_is_an_error() {
    let t = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n\
             <joint name=\"root\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n\
             <joint name=\"bc\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n\
             <joint name=\"cb\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>\n</robot>";
    // b gets a second parent: the cycle is caught as "a link has one parent".
    expect_invalid(t, "<joint name=\"cb\">", "a link has one parent", 7);
    let pure = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n\
             <joint name=\"ab\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n\
             <joint name=\"ba\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>\n</robot>";
    match load_urdf_str(pure, "bad.urdf") {
        Err(e) => assert!(e.to_string().contains("cycle"), "{e}"),
        Ok(_) => panic!("a cycle must not load"),
    }
}

#[test]
fn zero_axis_is_located() {
    let t = two_links(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    );
    expect_invalid(&t, "<joint name=\"j\">", "is zero", 4);
}

#[test]
fn nan_is_located() {
    let t = two_links(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 NaN 0"/><axis xyz="0 0 1"/></joint>"#,
    );
    expect_invalid(&t, "<joint name=\"j\">", "non-finite", 4);
    let t = two_links(
        r#"<joint name="k" type="revolute"><parent link="a"/><child link="b"/><axis xyz="nan 0 1"/></joint>"#,
    );
    expect_invalid(&t, "<joint name=\"k\">", "non-finite", 4);
}

#[test]
fn unknown_joint_type_is_located() {
    let t = two_links(r#"<joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint>"#);
    expect_invalid(&t, "<joint name=\"j\">", "unknown joint type `hinge`", 4);
}

#[test]
fn malformed_xml_and_missing_file_are_errors() {
    match load_urdf_str("<robot name=\"r\"><link name=\"a\">\n</robot>", "x.urdf") {
        Err(UrdfError::Xml { location, .. }) => assert_eq!(location.line, 2),
        other => panic!("expected an XML error, got {other:?}"),
    }
    assert!(matches!(load_urdf_file("/nonexistent/robot.urdf"), Err(UrdfError::Io { .. })));
    let t = two_links(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/></joint>"#,
    );
    expect_invalid(&t, "<joint name=\"j\">", "above upper", 4);
    let t = two_links(
        r#"<joint name="j" type="fixed"><parent link="a"/><child link="b"/><mimic joint="ghost"/></joint>"#,
    );
    expect_invalid(&t, "<joint name=\"j\">", "ghost", 4);
}

#[test]
fn shipped_robots_load() {
    let root = env!("CARGO_MANIFEST_DIR");
    let m = load_urdf_file(format!("{root}/config/robots/pa10.urdf")).unwrap();
    let c = SerialChain::new(&m, "base_link", "flange").unwrap();
    assert_eq!(c.dof(), 7);
    // Zero pose: straight up, 0.315 + 0.45 + 0.50 + 0.08 m.
    let t = c.fk(&[0.0; 7]);
    assert!((t.translation.vector - nalgebra::Vector3::new(0.0, 0.0, 1.345)).norm() < 1e-12);
}
