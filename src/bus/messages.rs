//! Message types shared by many nodes, and the two diagnostic skills every node can serve.

use serde::{Deserialize, Serialize};

use super::codec::Message;
use super::skill::Skill;

/// Joint positions, velocities and efforts of one kinematic group (an arm, a hand).
///
/// Units: radians, radians per second, newton metres (prismatic joints: metres, m/s, newtons).
/// `stamp_ns` is the publisher's clock (UNIX time in nanoseconds, or simulated time in a
/// lockstep simulation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct JointState {
    pub stamp_ns: u64,
    pub seq: u64,
    pub names: Vec<String>,
    pub position_rad: Vec<f64>,
    pub velocity_rad_s: Vec<f64>,
    pub effort_nm: Vec<f64>,
}
impl Message for JointState {
    const TYPE_NAME: &'static str = "ambidex.JointState";
}

/// An event for the statechart, published on `ambidex/<cell>/events/<source>/<name>`.
///
/// `data_json` is the event's data as JSON text (statechart `event.data`); the envelope stays
/// binary while the data can take any shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BusEvent {
    pub name: String,
    pub source: String,
    pub t_unix_ns: u64,
    pub data_json: String,
}
impl Message for BusEvent {
    const TYPE_NAME: &'static str = "ambidex.BusEvent";
}

/// `bus.echo`: answers at once with the goal's sequence number. Used by `ambidex bus bench`
/// to measure the bare skill round trip.
pub struct Echo;
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EchoGoal {
    pub seq: u64,
}
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EchoFeedback {}
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EchoResult {
    pub seq: u64,
}
impl Message for EchoGoal {
    const TYPE_NAME: &'static str = "ambidex.EchoGoal";
}
impl Message for EchoFeedback {
    const TYPE_NAME: &'static str = "ambidex.EchoFeedback";
}
impl Message for EchoResult {
    const TYPE_NAME: &'static str = "ambidex.EchoResult";
}
impl Skill for Echo {
    const NAME: &'static str = "bus.echo";
    type Goal = EchoGoal;
    type Feedback = EchoFeedback;
    type Result = EchoResult;
}

/// `bus.count`: counts from 1 to `to`, one feedback per `period_ms`, then returns the count.
/// A long-running, cancellable skill for checking feedback, cancel and timeouts end to end.
pub struct Count;
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CountGoal {
    pub to: u32,
    pub period_ms: u64,
}
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CountFeedback {
    pub n: u32,
}
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CountResult {
    pub counted: u32,
}
impl Message for CountGoal {
    const TYPE_NAME: &'static str = "ambidex.CountGoal";
}
impl Message for CountFeedback {
    const TYPE_NAME: &'static str = "ambidex.CountFeedback";
}
impl Message for CountResult {
    const TYPE_NAME: &'static str = "ambidex.CountResult";
}
impl Skill for Count {
    const NAME: &'static str = "bus.count";
    type Goal = CountGoal;
    type Feedback = CountFeedback;
    type Result = CountResult;
}

/// `bus.stream`: publishes `count` [`JointState`] messages of `joints` joints on the serving
/// node's `stream` topic, at `hz` (0 = as fast as possible), then reports what it sent.
/// `ambidex bus bench` measures stream jitter and throughput with it.
pub struct Stream;
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StreamGoal {
    pub hz: f64,
    pub count: u32,
    #[serde(default = "default_joints")]
    pub joints: u32,
    /// Every message delivered, batched, the publisher waiting for room (a throughput test);
    /// default: latest-state delivery, which drops under congestion.
    #[serde(default)]
    pub every: bool,
}
fn default_joints() -> u32 {
    7
}
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StreamFeedback {}
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StreamResult {
    pub sent: u32,
    pub key: String,
    pub elapsed_s: f64,
}
impl Message for StreamGoal {
    const TYPE_NAME: &'static str = "ambidex.StreamGoal";
}
impl Message for StreamFeedback {
    const TYPE_NAME: &'static str = "ambidex.StreamFeedback";
}
impl Message for StreamResult {
    const TYPE_NAME: &'static str = "ambidex.StreamResult";
}
impl Skill for Stream {
    const NAME: &'static str = "bus.stream";
    type Goal = StreamGoal;
    type Feedback = StreamFeedback;
    type Result = StreamResult;
}

/// An 8-bit grey camera image, row-major, `stride_bytes` per row. Published by the simulated
/// camera on `ambidex/<cell>/sim/camera`; the vision node reads it (`--source bus`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GrayFrame {
    /// Capture time, seconds (simulated time in lockstep, else UNIX time).
    pub t_s: f64,
    pub width: u32,
    pub height: u32,
    pub stride_bytes: u32,
    pub data: Vec<u8>,
}
impl Message for GrayFrame {
    const TYPE_NAME: &'static str = "ambidex.GrayFrame";
}

/// A tracked object's pose in the camera frame, published by the vision node on
/// `ambidex/<cell>/vision/objects/<object>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectPoseMsg {
    pub t_s: f64,
    pub object: String,
    pub visible: bool,
    /// `camera_from_object`: translation in metres.
    pub position_m: [f64; 3],
    /// `camera_from_object`: rotation as a unit quaternion (x, y, z, w).
    pub quaternion_xyzw: [f64; 4],
}
impl Message for ObjectPoseMsg {
    const TYPE_NAME: &'static str = "vision.ObjectPose";
}
