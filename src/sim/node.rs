//! The core of `ambidex node sim`, free of any bus: a driver loop over a [`SimBus`] trait
//! that the lead implements over Zenoh.
//!
//! Each cycle the driver takes the joint commands that arrived, advances the world (one step
//! per lockstep request, or as many steps as wall time allows in real time), then publishes
//! joint states, fingertip forces and ground truth every step, and a camera frame at the
//! camera rate. The world is deterministic, so lockstep runs are reproducible for a seed.

use super::render::GrayImage;
use super::robot::JointGroupState;
use super::touch::FingertipForce;
use super::world::{GroundTruth, World};
use std::time::{Duration, Instant};

/// A joint command from the bus.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCommand {
    pub group: String,
    pub q_rad: Vec<f64>,
}

/// What the simulation node needs from the bus.
pub trait SimBus {
    /// Joint commands received since the last call.
    fn take_joint_commands(&mut self) -> Vec<JointCommand>;
    /// In lockstep: how many steps have been requested since the last call (blocking until
    /// at least one is, or returning 0 to stop). Unused in real time.
    fn wait_step_requests(&mut self) -> u64;
    /// Whether the node should stop (real time).
    fn stop_requested(&mut self) -> bool;
    fn publish_joint_states(&mut self, time_s: f64, states: &[JointGroupState]);
    fn publish_fingertip_forces(&mut self, time_s: f64, forces: &[FingertipForce]);
    fn publish_ground_truth(&mut self, truth: &GroundTruth);
    fn publish_camera_frame(&mut self, time_s: f64, frame: &GrayImage);
    /// A command was rejected (unknown group, wrong length): report it, keep running.
    fn report_error(&mut self, message: &str);
}

/// How the node paces the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pacing {
    /// Step only on request (tests, batch scenarios).
    Lockstep,
    /// Follow the wall clock.
    RealTime,
}

/// Runs the node until the bus says stop; returns the number of steps taken.
pub fn run_node(world: &mut World, bus: &mut dyn SimBus, pacing: Pacing, camera_hz: f64) -> u64 {
    let frame_every_s = if camera_hz > 0.0 { 1.0 / camera_hz } else { f64::INFINITY };
    let mut next_frame_s = 0.0;
    let mut steps = 0u64;
    let start = Instant::now();
    loop {
        let n = match pacing {
            Pacing::Lockstep => {
                let n = bus.wait_step_requests();
                if n == 0 {
                    return steps;
                }
                n
            }
            Pacing::RealTime => {
                if bus.stop_requested() {
                    return steps;
                }
                let due = (start.elapsed().as_secs_f64() / world.dt_s()) as u64;
                if due <= steps {
                    std::thread::sleep(Duration::from_secs_f64(world.dt_s() * 0.5));
                    continue;
                }
                due - steps
            }
        };
        for _ in 0..n {
            for c in bus.take_joint_commands() {
                if let Err(e) = world.set_joint_targets(&c.group, &c.q_rad) {
                    bus.report_error(&e.to_string());
                }
            }
            world.step();
            for stop in world.take_safety_stops() {
                bus.report_error(&stop);
            }
            steps += 1;
            let t = world.time_s();
            bus.publish_joint_states(t, &world.joint_states());
            bus.publish_fingertip_forces(t, world.fingertip_forces());
            bus.publish_ground_truth(&world.ground_truth());
            if t + 1e-9 >= next_frame_s {
                let frame = world.render_camera();
                bus.publish_camera_frame(t, &frame);
                next_frame_s += frame_every_s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Scenario;
    use std::path::Path;

    #[derive(Default)]
    struct FakeBus {
        requests: Vec<u64>,
        commands: Vec<JointCommand>,
        states: usize,
        frames: usize,
        errors: Vec<String>,
    }

    impl SimBus for FakeBus {
        fn take_joint_commands(&mut self) -> Vec<JointCommand> {
            std::mem::take(&mut self.commands)
        }
        fn wait_step_requests(&mut self) -> u64 {
            self.requests.pop().unwrap_or(0)
        }
        fn stop_requested(&mut self) -> bool {
            true
        }
        fn publish_joint_states(&mut self, _: f64, _: &[JointGroupState]) {
            self.states += 1;
        }
        fn publish_fingertip_forces(&mut self, _: f64, _: &[FingertipForce]) {}
        fn publish_ground_truth(&mut self, t: &GroundTruth) {
            assert!(t.ground_truth);
        }
        fn publish_camera_frame(&mut self, _: f64, f: &GrayImage) {
            assert_eq!(f.data.len(), (f.width * f.height) as usize);
            self.frames += 1;
        }
        fn report_error(&mut self, m: &str) {
            self.errors.push(m.to_string());
        }
    }

    #[test]
    fn lockstep_steps_on_request_and_reports_bad_commands() {
        let s = Scenario::parse("robot: {enabled: false}", Path::new("t.yaml")).unwrap();
        let mut w = World::from_scenario(&s, Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
        let mut bus = FakeBus {
            requests: vec![5, 20],
            commands: vec![JointCommand { group: "nope".into(), q_rad: vec![0.0] }],
            ..Default::default()
        };
        let n = run_node(&mut w, &mut bus, Pacing::Lockstep, 50.0);
        assert_eq!(n, 25);
        assert_eq!(bus.states, 25);
        // 25 steps at 500 Hz = 50 ms: frames at 0 (first step), 20 ms and 40 ms.
        assert_eq!(bus.frames, 3);
        assert_eq!(bus.errors.len(), 1);
        assert!(bus.errors[0].contains("nope"));
    }
}
