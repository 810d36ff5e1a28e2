//! Physics of the jar's thread: lids turned by fingertip friction, rise by the pitch, come
//! free after the set turns, and stay put when nothing turns them.

use ambidex::sim::probe::ProbeSpec;
use ambidex::sim::{Scenario, World};
use nalgebra as na;
use std::f64::consts::TAU;
use std::path::Path;

fn world(extra_yaml: &str) -> World {
    let yaml = format!("robot: {{enabled: false}}\n{extra_yaml}");
    let s = Scenario::parse(&yaml, Path::new("test.yaml")).expect("test scenario");
    World::from_scenario(&s, Path::new(env!("CARGO_MANIFEST_DIR"))).expect("world")
}

thread_local! {
    /// Largest fingertip force seen while rubbing (N).
    static PEAK_N: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

/// Three fingertips (thumb and two fingers) around the lid rim at 120 deg.
struct Rub {
    probes: [usize; 3],
    /// Anchor radius when pressing and when released (m).
    r_press_m: f64,
    r_free_m: f64,
    /// Anchor arc per stroke (rad).
    stroke_rad: f64,
}

fn tip_spec() -> ProbeSpec {
    tip_spec_with_friction(ProbeSpec::default().friction)
}

fn tip_spec_with_friction(friction: f64) -> ProbeSpec {
    ProbeSpec { friction, radius_m: 0.006, ..ProbeSpec::default() }
}

/// Frame at the lid's mid-height on the axis, with the jar body's orientation (does not turn
/// with the lid). Ground truth gives the lid's underside.
fn lid_axis_frame(w: &World) -> na::Isometry3<f64> {
    let gt = w.ground_truth();
    let jar_from_lid = gt.world_from_jar.inverse() * gt.world_from_lid;
    let mid =
        jar_from_lid.translation.vector + na::Vector3::new(0.0, 0.0, 0.5 * w.scenario().jar.lid_height_m);
    gt.world_from_jar * na::Translation3::from(mid)
}

impl Rub {
    fn new(w: &mut World, press_depth_m: f64) -> Rub {
        Rub::with_tips(w, press_depth_m, tip_spec())
    }

    fn with_tips(w: &mut World, press_depth_m: f64, tip: ProbeSpec) -> Rub {
        let r = w.scenario().jar.lid_radius_m;
        let r_touch = r + tip_spec().radius_m;
        let r_free_m = r_touch + 0.006;
        let mut rub = Rub {
            probes: [0; 3],
            r_press_m: r_touch - press_depth_m,
            r_free_m,
            stroke_rad: 40f64.to_radians(),
        };
        let f = lid_axis_frame(w);
        for i in 0..3 {
            let a = rub.anchor(&f, i, 0.0, r_free_m);
            rub.probes[i] = w.add_probe(&format!("tip{i}"), tip, &a);
        }
        rub
    }

    fn anchor(&self, f: &na::Isometry3<f64>, i: usize, arc_rad: f64, radius_m: f64) -> na::Isometry3<f64> {
        let phi = i as f64 * TAU / 3.0 + arc_rad;
        f * na::Translation3::new(radius_m * phi.cos(), radius_m * phi.sin(), 0.0)
    }

    /// One press-stroke-release-return cycle; returns (lid rim travel, mean fingertip
    /// travel) during the stroke, both in metres.
    fn cycle(&self, w: &mut World) -> (f64, f64) {
        let dt = w.dt_s();
        let steps = |s: f64| (s / dt).round() as usize;
        let frame = lid_axis_frame(w);
        let drive = |w: &mut World, n: usize, f: &dyn Fn(f64) -> (f64, f64)| -> f64 {
            let mut travel = 0.0;
            for k in 1..=n {
                let (arc, rad) = f(k as f64 / n as f64);
                let before: Vec<_> = self.probes.iter().map(|&p| w.probe_tip_m(p).unwrap()).collect();
                for i in 0..3 {
                    w.set_probe_anchor(self.probes[i], &self.anchor(&frame, i, arc, rad)).unwrap();
                }
                w.step();
                let peak = w.fingertip_forces().iter().map(|f| f.pressure_n).fold(0.0, f64::max);
                PEAK_N.with(|c| c.set(c.get().max(peak)));
                for (i, &p) in self.probes.iter().enumerate() {
                    travel += (w.probe_tip_m(p).unwrap() - before[i]).norm() / 3.0;
                }
            }
            travel
        };
        let (rp, rf, d) = (self.r_press_m, self.r_free_m, self.stroke_rad);
        drive(w, steps(0.1), &|s| (0.0, rf + (rp - rf) * s));
        let before = w.ground_truth().lid_turns * TAU;
        let tip_travel = drive(w, steps(0.25), &|s| (d * s, rp));
        let after = w.ground_truth().lid_turns * TAU;
        drive(w, steps(0.1), &|s| (d, rp + (rf - rp) * s));
        drive(w, steps(0.15), &|s| (d * (1.0 - s), rf));
        ((after - before) * w.scenario().jar.lid_radius_m, tip_travel)
    }
}

#[test]
fn fingertip_rub_turns_the_lid_with_near_unit_gear_ratio() {
    let mut w = world("");
    w.run_until(0.3);
    let rub = Rub::new(&mut w, 0.003);
    let (mut lid, mut arc) = (0.0, 0.0);
    let mut max_press = 0.0f64;
    for _ in 0..6 {
        let (l, a) = rub.cycle(&mut w);
        lid += l;
        arc += a;
        max_press = max_press.max(PEAK_N.with(|c| c.get()));
    }
    // The tips press with the spring force (800 N/m x 3 mm), bounded by the 10 N cap.
    assert!(max_press > 1.0 && max_press < 10.5, "fingertip force {max_press} N");
    // Gear ratio = lid rim travel / fingertip travel (1 = no slip).
    let gear = lid / arc;
    let r = w.scenario().jar.lid_radius_m;
    println!("gear ratio {gear:.3} over {:.3} turns, max fingertip force {max_press:.2} N", lid / (TAU * r));
    assert!(gear > 0.85 && gear <= 1.02, "gear ratio {gear}");
    let gt = w.ground_truth();
    assert!(!gt.lid_released);
    // The lid rises by pitch x turns.
    let pitch = w.scenario().jar.thread.pitch_m;
    let expected = pitch * gt.lid_turns;
    println!("rise {:.5} m, pitch x turns {:.5} m", gt.lid_rise_m, expected);
    assert!(
        (gt.lid_rise_m - expected).abs() < 0.05 * expected + 2e-4,
        "rise {} vs {expected}",
        gt.lid_rise_m
    );
}

#[test]
fn lid_comes_free_after_the_set_turns_and_lifts_off() {
    let mut w = world("jar: {thread: {turns_to_release: 0.5}}");
    w.run_until(0.3);
    let rub = Rub::new(&mut w, 0.003);
    let mut cycles = 0;
    while !w.ground_truth().lid_released {
        rub.cycle(&mut w);
        cycles += 1;
        assert!(cycles < 12, "lid not released after {} turns", w.ground_truth().lid_turns);
    }
    let turns = w.ground_truth().lid_turns;
    assert!((0.5..0.6).contains(&turns), "released at {turns} turns");
    // Free: a small upward push lifts it off the jar.
    lift(&mut w, 0.5);
    let gt = w.ground_truth();
    assert!(gt.lid_rise_m > 0.02, "free lid rose only {} m", gt.lid_rise_m);
}

/// Pushes the lid up with `force_n` along the jar axis for 0.3 s.
fn lift(w: &mut World, force_n: f64) {
    w.set_lid_force_world(na::Vector3::new(0.0, 0.0, force_n));
    w.run_until(w.time_s() + 0.3);
    w.set_lid_force_world(na::Vector3::zeros());
}

#[test]
fn threaded_lid_does_not_lift_off() {
    let mut w = world("");
    w.run_until(0.1);
    lift(&mut w, 0.5);
    let gt = w.ground_truth();
    assert!(gt.lid_rise_m.abs() < 5e-4, "threaded lid moved {} m", gt.lid_rise_m);
}

#[test]
fn fingers_that_do_not_touch_do_not_turn_the_lid() {
    let mut w = world("");
    // Negative depth: the tips orbit 3 mm outside the rim.
    w.run_until(0.3);
    let rub = Rub::new(&mut w, -0.003);
    for _ in 0..4 {
        rub.cycle(&mut w);
        let f = w.fingertip_forces();
        assert!(f.iter().all(|f| !f.touches_object), "{f:?}");
    }
    let gt = w.ground_truth();
    assert!(gt.lid_turns.abs() < 1e-3, "lid turned {} turns", gt.lid_turns);
    assert!(gt.lid_rise_m.abs() < 1e-4);
}

/// The thread starts to slip at its static torque whatever the solver's substeps (rapier's
/// `num_solver_iterations`, and the jar's own, `physics.object_solver_iterations`): 0.95 of it
/// holds the lid still for a second, 1.05 of it turns the lid. (The thread reads its torque
/// from the joint's impulse, which depends on the substep.)
#[test]
fn static_torque_threshold_is_the_same_at_any_substep_count() {
    let tau_s = Scenario::default().jar.thread.static_torque_nm;
    for (cell, object) in [(1, 1), (4, 4), (4, 12), (12, 12), (2, 20)] {
        let mut w =
            world(&format!("physics: {{solver_iterations: {cell}, object_solver_iterations: {object}}}"));
        w.run_until(0.1);
        w.apply_lid_torque(0.95 * tau_s);
        w.run_until(1.1);
        let held = w.ground_truth().lid_turns;
        assert!(
            held.abs() < 1e-4,
            "{cell}/{object} substeps: 0.95 x static torque turned the lid {held} turns"
        );
        w.apply_lid_torque(1.05 * tau_s);
        w.run_until(1.3);
        let turned = w.ground_truth().lid_turns - held;
        assert!(
            turned > 0.05,
            "{cell}/{object} substeps: 1.05 x static torque turned it only {turned} turns"
        );
    }
}

#[test]
fn thread_sticks_below_static_torque_and_slips_above() {
    let tau_s = Scenario::default().jar.thread.static_torque_nm;
    let mut w = world("");
    w.run_until(0.1);
    w.apply_lid_torque(0.6 * tau_s);
    w.run_until(1.1);
    assert!(w.ground_truth().lid_turns.abs() < 1e-3, "stuck lid turned {}", w.ground_truth().lid_turns);
    w.apply_lid_torque(2.0 * tau_s);
    w.run_until(1.6);
    let turned = w.ground_truth().lid_turns;
    assert!(turned > 0.05, "lid turned only {turned} turns above the static torque");
    // Tightening past the seat is impossible.
    let mut w = world("");
    w.apply_lid_torque(-5.0 * tau_s);
    w.run_until(0.5);
    let gt = w.ground_truth();
    assert!(gt.lid_turns.abs() < 1e-3 && gt.lid_rise_m.abs() < 2e-4, "{gt:?}");
}

#[test]
fn slippery_fingertips_slide_over_a_stuck_lid() {
    // Same press (3 tips, ~3 N each) on a lid of friction 0.2 against a 0.05 N m static
    // thread; rapier averages the two coefficients (0.1 for tips of friction 0, 0.6 for
    // tips of friction 1), so the tips' friction can carry at most ~0.03 N m and ~0.18 N m on
    // the 3.4 cm lid. The slippery tips slide over the lid, the grippy ones turn it.
    let gear = |friction: f64| {
        let mut w = world("jar: {friction: 0.2, thread: {static_torque_nm: 0.05, dynamic_torque_nm: 0.04}}");
        w.run_until(0.3);
        let rub = Rub::with_tips(&mut w, 0.003, tip_spec_with_friction(friction));
        let (mut lid, mut tip) = (0.0, 0.0);
        for _ in 0..3 {
            let (l, t) = rub.cycle(&mut w);
            lid += l;
            tip += t;
        }
        lid / tip
    };
    let (slippery, grippy) = (gear(0.0), gear(1.0));
    println!("gear ratio against a 0.05 N m thread: slippery {slippery:.3}, grippy {grippy:.3}");
    assert!(slippery < 0.1, "slippery tips turned the lid: {slippery}");
    assert!(grippy > slippery + 0.3, "grippy {grippy} vs slippery {slippery}");
}
