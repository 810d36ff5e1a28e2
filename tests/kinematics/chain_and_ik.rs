//! FK, Jacobian and IK on the shipped PA-10 and on synthetic chains.

use std::time::Duration;

use ambidex::kinematics::{
    load_urdf_file, load_urdf_str, trac_ik_protocol, Frame, IkConfig, IkSolver, IkStatus, IkTarget,
    NullSpaceObjective, SerialChain,
};
use nalgebra::{Isometry3, Unit, Vector3};

/// An IK budget counted in restarts, not in wall time: a debug build on a loaded machine gets
/// the same attempts as a release build alone (speed is the benchmarks' business).
pub(crate) fn counted(max_restarts: usize) -> IkConfig {
    IkConfig { timeout: Duration::from_secs(600), max_restarts, ..IkConfig::default() }
}

fn pa10() -> SerialChain {
    let m = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/config/robots/pa10.urdf")).unwrap();
    SerialChain::new(&m, "base_link", "flange").unwrap()
}

/// Central differences of FK: linear velocity of the tip and the rotation vector of dR R^T.
fn check_jacobian(chain: &SerialChain, q: &[f64]) {
    let mut ws = chain.workspace();
    chain.fk_jacobian(q, &mut ws);
    let h = 1e-6;
    for i in 0..chain.dof() {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[i] += h;
        qm[i] -= h;
        let (fp, fm) = (chain.fk_frame(&qp), chain.fk_frame(&qm));
        let v = (fp.pos - fm.pos) / (2.0 * h);
        let w = Frame::log_rotation(&(fp.rot * fm.rot.transpose())) / (2.0 * h);
        let c = ws.jacobian[i];
        for k in 0..3 {
            assert!((c[k] - v[k]).abs() < 1e-6, "col {i} row {k}: {} vs {}", c[k], v[k]);
            assert!((c[3 + k] - w[k]).abs() < 1e-6, "col {i} row {}: {} vs {}", 3 + k, c[3 + k], w[k]);
        }
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let c = pa10();
    for q in trac_ik_protocol::random_configurations(&c, 20, 7) {
        check_jacobian(&c, &q);
        // fk_jacobian and fk agree.
        let mut ws = c.workspace();
        let f = c.fk_jacobian(&q, &mut ws);
        assert!((f.pos - c.fk_frame(&q).pos).norm() < 1e-15);
    }
}

const TREE: &str = r#"<robot name="t">
  <link name="torso"/><link name="a1"/><link name="a2"/><link name="b1"/><link name="b2"/><link name="b3"/>
  <joint name="ja1" type="revolute"><parent link="torso"/><child link="a1"/><origin xyz="0.1 0.2 0.3" rpy="0.3 0.1 -0.2"/><axis xyz="0 1 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="ja2" type="prismatic"><parent link="a1"/><child link="a2"/><origin xyz="0 0 0.3" rpy="0.5 0 0"/><axis xyz="1 0 0"/><limit lower="-0.2" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="jb1" type="continuous"><parent link="torso"/><child link="b1"/><origin xyz="0 -0.2 0.3" rpy="0 0.4 0"/><axis xyz="1 0 0"/></joint>
  <joint name="jb2" type="revolute"><parent link="b1"/><child link="b2"/><origin xyz="0 0 0.25"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="jb3" type="revolute"><parent link="b2"/><child link="b3"/><origin xyz="0.1 0 0.1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/><mimic joint="jb2" multiplier="-0.7" offset="0.2"/></joint>
</robot>"#;

#[test]
fn jacobian_of_up_and_down_chain_with_prismatic_and_mimic() {
    let m = load_urdf_str(TREE, "tree.urdf").unwrap();
    let c = SerialChain::new(&m, "a2", "b3").unwrap();
    assert_eq!(c.joint_names(), ["ja2", "ja1", "jb1", "jb2"]);
    for q in trac_ik_protocol::random_configurations(&c, 10, 3) {
        check_jacobian(&c, &q);
    }
}

#[test]
fn chain_errors_name_the_problem() {
    let m = load_urdf_str(TREE, "tree.urdf").unwrap();
    let e = SerialChain::new(&m, "torso", "nope").unwrap_err();
    assert!(e.to_string().contains("nope"));
    let c = SerialChain::new(&m, "torso", "a2").unwrap();
    assert!(c.check_dof(3).is_err());
    let e = SerialChain::new(&m, "torso", "torso").unwrap_err();
    assert!(e.to_string().contains("no moving joint"));
}

#[test]
fn trac_ik_protocol_small_sample_succeeds() {
    // Success within counted restarts (speed: the bench).
    let cfg = counted(200);
    let mut s = IkSolver::new(pa10(), cfg);
    let r = trac_ik_protocol::run(&mut s, 300, 11);
    assert!(r.success_rate >= 0.99, "{r:?}");
}

#[test]
fn position_only_and_free_axis_targets() {
    let c = pa10();
    let mid = c.mid_configuration();
    let mut s = IkSolver::new(c.clone(), counted(200));
    let p = Vector3::new(0.4, -0.3, 0.5);
    let r = s.solve(&IkTarget::Position(p), &mid).unwrap();
    assert_eq!(r.status, IkStatus::Converged);
    assert!((c.fk(&r.q).translation.vector - p).norm() < 1e-5 * 3f64.sqrt());

    // Free rotation about the tip z axis: any spin about z is fine, the z direction is not.
    let target = Isometry3::new(Vector3::new(0.5, 0.2, 0.4), Vector3::new(2.5, 0.3, 0.0));
    let axis = Unit::new_normalize(Vector3::z());
    let r = s.solve(&IkTarget::FreeAxis { base_from_tip: target, tip_axis: axis }, &mid).unwrap();
    assert_eq!(r.status, IkStatus::Converged);
    let got = c.fk(&r.q);
    assert!((got.translation.vector - target.translation.vector).norm() < 2e-5);
    let (za, zb) = (got.rotation * Vector3::z(), target.rotation * Vector3::z());
    assert!(za.angle(&zb) < 2e-5);
}

#[test]
fn statuses_unreachable_limits_timeout() {
    let c = pa10();
    let mid = c.mid_configuration();
    let mut s = IkSolver::new(c.clone(), IkConfig::default());
    let r = s.solve(&IkTarget::Position(Vector3::new(3.0, 0.0, 0.5)), &mid).unwrap();
    assert_eq!(r.status, IkStatus::Unreachable);
    assert!(r.position_error_m > 1.0);

    // A one-joint arm limited to [0, 0.5] rad asked for 1.0 rad: reachable only beyond limits.
    let one = load_urdf_str(
        r#"<robot name="o"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint></robot>"#,
        "one.urdf",
    )
    .unwrap();
    let oc = SerialChain::new(&one, "a", "b").unwrap();
    let target = oc.fk(&[1.0]);
    let mut so = IkSolver::new(oc, IkConfig { timeout: Duration::from_millis(1), ..IkConfig::default() });
    let r = so.solve(&IkTarget::Pose(target), &[0.2]).unwrap();
    assert_eq!(r.status, IkStatus::Limits);

    let mut st = IkSolver::new(
        c.clone(),
        IkConfig { timeout: Duration::ZERO, max_iterations: 2, ..IkConfig::default() },
    );
    let q = [1.0, 0.8, -0.5, 1.2, 0.3, -0.9, 0.4];
    let r = st.solve(&IkTarget::Pose(c.fk(&q)), &mid).unwrap();
    assert_eq!(r.status, IkStatus::Timeout);
    assert!(r.max_component_error > 1e-5);

    let bad = IkTarget::Position(Vector3::new(f64::NAN, 0.0, 0.0));
    assert!(s.solve(&bad, &mid).is_err());
    assert!(s.solve(&IkTarget::Position(Vector3::zeros()), &[0.0; 3]).is_err());
}

#[test]
fn null_space_rest_posture_pulls_towards_rest_without_moving_the_tip() {
    let c = pa10();
    let mid = c.mid_configuration();
    let rest = vec![0.0, 0.5, 0.0, 1.2, 0.0, 0.6, 0.0];
    let target = IkTarget::Pose(c.fk(&[0.9, 0.4, 1.3, 1.0, -0.8, 0.7, 0.2]));
    let dist = |q: &[f64]| q.iter().zip(&rest).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    let mut plain = IkSolver::new(c.clone(), counted(200));
    let a = plain.solve(&target, &mid).unwrap();
    let mut with_rest = IkSolver::new(
        c.clone(),
        IkConfig {
            null_space: vec![NullSpaceObjective::RestPosture { q_rest: rest.clone(), gain: 0.5 }],
            max_iterations: 200,
            ..counted(200)
        },
    );
    let b = with_rest.solve(&target, &mid).unwrap();
    assert_eq!(a.status, IkStatus::Converged);
    assert_eq!(b.status, IkStatus::Converged);
    assert!(dist(&b.q) < dist(&a.q), "rest objective: {} vs {}", dist(&b.q), dist(&a.q));
}

#[test]
fn null_space_elbow_objective_moves_the_elbow_towards_its_target() {
    let c = pa10();
    let mid = c.mid_configuration();
    let q_goal = [0.4, 0.6, 0.3, 1.2, -0.4, 0.7, 0.1];
    let target = IkTarget::Pose(c.fk(&q_goal));
    let elbow_goal = Vector3::new(0.3, 0.3, 0.4);
    let elbow_dist = |q: &[f64]| (c.joint_frame(q, 3).pos - elbow_goal).norm();
    let mut plain = IkSolver::new(c.clone(), counted(200));
    let a = plain.solve(&target, &mid).unwrap();
    let cfg = IkConfig {
        max_iterations: 300,
        null_space: vec![NullSpaceObjective::JointPosition { var: 3, base_point_m: elbow_goal, gain: 2.0 }],
        ..counted(200)
    };
    let mut with_elbow = IkSolver::new(c.clone(), cfg);
    let b = with_elbow.solve(&target, &mid).unwrap();
    assert_eq!(a.status, IkStatus::Converged);
    assert_eq!(b.status, IkStatus::Converged);
    assert!(elbow_dist(&b.q) < elbow_dist(&a.q), "elbow: {} vs {}", elbow_dist(&b.q), elbow_dist(&a.q));
}

#[test]
fn cli_bench_and_solve_run_and_reject_bad_input() {
    use ambidex::kinematics::budget_clock::BudgetClock;
    use ambidex::kinematics::cli::{run, BenchArgs, ChainArgs, Command, IkCommand, SolveArgs};
    let urdf = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/config/robots/pa10.urdf"));
    let chain = |tip: &str| ChainArgs { urdf: urdf.clone(), base: "base_link".into(), tip: tip.into() };
    let bench = |tip: &str, samples| {
        Command::Ik(IkCommand::Bench(BenchArgs {
            chain: chain(tip),
            samples,
            timeout_ms: 200.0,
            tol: 1e-5,
            seed: 1,
            clock: BudgetClock::Wall,
            json: true,
        }))
    };
    assert_eq!(run(bench("flange", 5)).unwrap(), 0);
    assert!(run(bench("no_such_link", 5)).unwrap_err().to_string().contains("no_such_link"));
    assert!(run(bench("flange", 0)).is_err());
    let solve_with = |pose: Option<&str>, position: Option<&str>, free_axis: Option<&str>| {
        Command::Ik(IkCommand::Solve(SolveArgs {
            chain: chain("flange"),
            pose: pose.map(String::from),
            position: position.map(String::from),
            free_axis: free_axis.map(String::from),
            seed_q: None,
            timeout_ms: 200.0,
            tol: 1e-5,
            seed: 0,
            json: true,
        }))
    };
    let solve = |pose: &str| solve_with(Some(pose), None, None);
    assert_eq!(run(solve("0.4 0.1 0.6 1 0 0 0")).unwrap(), 0);
    assert_eq!(run(solve("3 0 0.6 0 0 0 1")).unwrap(), 1);
    assert!(run(solve("0.4 0.1")).is_err());
    assert!(run(solve("0.4 0.1 x 0 0 0 1")).is_err());
    assert!(run(solve("0.4 0.1 0.6 0 0 0 0")).is_err());
    // Position only, and a pose free about the tip's z axis.
    assert_eq!(run(solve_with(None, Some("0.4 0.1 0.6"), None)).unwrap(), 0);
    assert_eq!(run(solve_with(None, Some("3 0 0.6"), None)).unwrap(), 1);
    assert!(run(solve_with(None, Some("0.4 0.1"), None)).is_err());
    assert_eq!(run(solve_with(Some("0.4 0.1 0.6 1 0 0 0"), None, Some("0 0 1"))).unwrap(), 0);
    let zero_axis = run(solve_with(Some("0.4 0.1 0.6 1 0 0 0"), None, Some("0 0 0"))).unwrap_err();
    assert!(zero_axis.to_string().contains("--free-axis"), "{zero_axis}");
    assert!(run(solve_with(None, None, None)).is_err());
}
