//! The core of `ambidex node sim`, free of any bus: a driver loop over a [`SimBus`] trait
//! that the lead implements over Zenoh.
//!
//! Each cycle the driver takes the joint commands that arrived, advances the world (one step
//! per step request; up to the earliest time a node that follows the world's clock waits
//! for; or as many steps as wall time allows in real time), then publishes joint states,
//! fingertip forces and ground truth every step, a camera frame at the camera rate, and the
//! world's time after each batch (the clock the robot and hand servers keep). The world is
//! deterministic, so runs paced by step requests are reproducible for a seed.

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
    /// Whether the node should stop (real time, followed).
    fn stop_requested(&mut self) -> bool;
    /// Followed: whether every node the world waits for has said so; an error once it has
    /// waited too long for one (the world then stops).
    fn followers_joined(&mut self) -> Result<bool, String>;
    /// Followed, at simulated time `now_s`: blocks until the world may step past it; returns
    /// the time it may step to (`f64::INFINITY`: no one waits), or `None` to stop.
    fn followers_allow(&mut self, now_s: f64) -> Option<f64>;
    /// The world's time after a batch of steps (s).
    fn publish_time(&mut self, time_s: f64);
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
    /// Step only as far as the nodes that follow the world's clock let it (`ambidex demo`):
    /// each waits for a time after it has sent its set-points for the time before.
    Followed,
    /// Follow the wall clock.
    RealTime,
}

/// Runs the node until the bus says stop; returns the number of steps taken, or why the world
/// could not run (a follower it waits for never came).
pub fn run_node(
    world: &mut World,
    bus: &mut dyn SimBus,
    pacing: Pacing,
    camera_hz: f64,
) -> Result<u64, String> {
    let frame_every_s = if camera_hz > 0.0 { 1.0 / camera_hz } else { f64::INFINITY };
    let mut next_frame_s = 0.0;
    let mut steps = 0u64;
    let start = Instant::now();
    if pacing == Pacing::Followed {
        // The followers wait for a first state before they say what they wait for.
        loop {
            match bus.followers_joined() {
                Ok(true) => break,
                Ok(false) if !bus.stop_requested() => {
                    publish_state(world, bus);
                    bus.publish_time(world.time_s());
                    std::thread::sleep(Duration::from_millis(100));
                }
                Ok(false) => return Ok(steps),
                Err(e) => return Err(e),
            }
        }
    }
    loop {
        let n = match pacing {
            Pacing::Lockstep => {
                let n = bus.wait_step_requests();
                if n == 0 {
                    return Ok(steps);
                }
                n
            }
            Pacing::Followed => {
                if bus.stop_requested() {
                    return Ok(steps);
                }
                let Some(until_s) = bus.followers_allow(world.time_s()) else { return Ok(steps) };
                // No one waits: a control period's worth, then ask again.
                let until_s = if until_s.is_finite() { until_s } else { world.time_s() + 0.01 };
                (((until_s - world.time_s()) / world.dt_s() - 1e-6).ceil().max(1.0)) as u64
            }
            Pacing::RealTime => {
                if bus.stop_requested() {
                    return Ok(steps);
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
            publish_state(world, bus);
            if t + 1e-9 >= next_frame_s {
                let frame = world.render_camera();
                bus.publish_camera_frame(t, &frame);
                next_frame_s += frame_every_s;
            }
        }
        bus.publish_time(world.time_s());
    }
}

fn publish_state(world: &World, bus: &mut dyn SimBus) {
    let t = world.time_s();
    bus.publish_joint_states(t, &world.joint_states());
    bus.publish_fingertip_forces(t, world.fingertip_forces());
    bus.publish_ground_truth(&world.ground_truth());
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
        fn followers_joined(&mut self) -> Result<bool, String> {
            Ok(true)
        }
        fn followers_allow(&mut self, _: f64) -> Option<f64> {
            None
        }
        fn publish_time(&mut self, _: f64) {}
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
        let n = run_node(&mut w, &mut bus, Pacing::Lockstep, 50.0).unwrap();
        assert_eq!(n, 25);
        assert_eq!(bus.states, 25);
        // 25 steps at 500 Hz = 50 ms: frames at 0 (first step), 20 ms and 40 ms.
        assert_eq!(bus.frames, 3);
        assert_eq!(bus.errors.len(), 1);
        assert!(bus.errors[0].contains("nope"));
    }
}
