//! The cap-turning cycle on the kinematic hand: cycles and feedback, the velocity-limited
//! approach, the speed check, and a cancel that stops within one control period.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::hand_common;
use hand_common::model;

use ambidex::hand::cycle::{ukr_cycle, CycleParams};
use ambidex::hand::demos::{self, SynthConfig};
use ambidex::hand::grasp::RoutineConfig;
use ambidex::hand::node::cycle_params;
use ambidex::hand::skills::HandSkills;
use ambidex::hand::ukr::{UkrConfig, UkrManifold};
use ambidex::hand::{HandBackend, HandError, HandPosture, KinematicHand};
use ambidex::wire::hand::UkrCycleGoal;

fn manifold() -> UkrManifold {
    let set = demos::synthesize(
        &model(),
        &SynthConfig { sequences_per_radius: 1, radii_m: vec![0.02, 0.025, 0.03], ..SynthConfig::default() },
    )
    .unwrap();
    UkrManifold::train(&set, &UkrConfig { iterations: 10, ..UkrConfig::default() }, &mut |_, _, _| {})
        .unwrap()
}

/// Wraps a backend: counts commands and steps, raises the cancel flag after `cancel_at` steps
/// (as another thread would) and records how many commands came after it.
struct Probe {
    inner: KinematicHand,
    cancel: Arc<AtomicBool>,
    cancel_at: usize,
    steps: usize,
    commands: usize,
    commands_after_cancel: usize,
    max_step_rad: f64,
}

impl HandBackend for Probe {
    fn command(&mut self, posture: HandPosture) {
        self.commands += 1;
        if self.cancel.load(Ordering::SeqCst) {
            self.commands_after_cancel += 1;
        }
        self.inner.command(posture);
    }
    fn measured(&self) -> HandPosture {
        self.inner.measured()
    }
    fn fingertip_forces_n(&self) -> [f64; 5] {
        self.inner.fingertip_forces_n()
    }
    fn step(&mut self, dt_s: f64) {
        let before = self.inner.measured();
        self.inner.step(dt_s);
        self.max_step_rad = self.max_step_rad.max(self.inner.measured().max_abs_diff(&before));
        self.steps += 1;
        if self.steps == self.cancel_at {
            self.cancel.store(true, Ordering::SeqCst);
        }
    }
}

fn probe(cancel: Arc<AtomicBool>, cancel_at: usize) -> Probe {
    Probe {
        inner: KinematicHand::new(model(), HandPosture::ZERO),
        cancel,
        cancel_at,
        steps: 0,
        commands: 0,
        commands_after_cancel: 0,
        max_step_rad: 0.0,
    }
}

#[test]
fn cycles_run_with_feedback_per_cycle_within_speed_limits() {
    let ukr = manifold();
    let cancel = Arc::new(AtomicBool::new(false));
    let mut hand = probe(cancel.clone(), usize::MAX);
    let cfg = RoutineConfig::new(model().max_speed_rad_s);
    let mut fb = Vec::new();
    let o = ukr_cycle(&mut hand, &ukr, &CycleParams::new(0.025, 0.25, 2), &cfg, &cancel, &mut |f| {
        fb.push(f.clone())
    })
    .unwrap();
    assert_eq!(o.cycles_done, 2);
    assert_eq!(fb.iter().map(|f| f.cycle).collect::<Vec<_>>(), vec![1, 2]);
    assert_eq!(o.commands, 800); // 2 cycles at 0.25 Hz, 100 Hz
    assert!(hand.max_step_rad <= 2.0 * cfg.control_period_s + 1e-9, "{}", hand.max_step_rad);
    // The latent radius is below the real one's (the squeeze).
    assert!(o.latent_radius_m < ukr.latent_radius_for(0.025));
    // The hand ends where the manifold's cycle starts again.
    let end = ukr.eval(ukr.time_at_phase(2.0 * std::f64::consts::TAU), o.latent_radius_m);
    assert!(hand.measured().max_abs_diff(&end) < 0.05);
}

#[test]
fn cancel_stops_the_cycle_within_one_control_period() {
    let ukr = manifold();
    let cfg = RoutineConfig::new(model().max_speed_rad_s);
    for cancel_at in [3, 150, 377] {
        let cancel = Arc::new(AtomicBool::new(false));
        let mut hand = probe(cancel.clone(), cancel_at);
        let e = ukr_cycle(&mut hand, &ukr, &CycleParams::new(0.025, 0.25, 5), &cfg, &cancel, &mut |_| {})
            .unwrap_err();
        match e {
            HandError::Cancelled { elapsed_s } => {
                assert!((elapsed_s - cancel_at as f64 * cfg.control_period_s).abs() < 1e-9, "{elapsed_s}")
            }
            other => panic!("{other}"),
        }
        assert_eq!(hand.commands_after_cancel, 0, "cancel at step {cancel_at}");
        assert_eq!(hand.steps, cancel_at, "no step after the one that saw the cancel");
    }
}

#[test]
fn too_fast_a_cycle_is_refused_and_skills_serve_goals() {
    let ukr = manifold();
    let cfg = RoutineConfig::new(model().max_speed_rad_s);
    let cancel = AtomicBool::new(false);
    let mut hand = KinematicHand::new(model(), HandPosture::ZERO);
    let e = ukr_cycle(&mut hand, &ukr, &CycleParams::new(0.025, 50.0, 1), &cfg, &cancel, &mut |_| {})
        .unwrap_err();
    assert!(e.to_string().contains("rad/s") && e.to_string().contains("at most"), "{e}");

    let mut skills = HandSkills {
        hand: Box::new(KinematicHand::new(model(), HandPosture::ZERO)),
        grasps: ambidex::hand::grasp::GraspSet::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("skills/grasps.yaml"),
        )
        .unwrap(),
        manifold: Some(ukr),
        config: cfg,
        hold: None,
    };
    let goal: UkrCycleGoal =
        serde_json::from_str(r#"{"radius_m": 0.025, "speed": 0.2, "cycles": 1}"#).unwrap();
    let r = skills.run_ukr_cycle(&cycle_params(&goal), &cancel, &mut |_| {}).unwrap();
    assert_eq!(r.cycles_done, 1);
    let g = skills.run_grasp("power", &cancel, &mut |_| {}).unwrap();
    assert!(!g.success && g.reason.is_some());
    let o = skills.run_open(None, &cancel).unwrap();
    assert!(o.posture.max_abs_diff(&HandPosture::ZERO) < 1e-3);
}
