//! Messages many node families share: joint states and camera frames.

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

crate::wire_messages! { family "ambidex";
    /// Joint positions, velocities and efforts of one kinematic group (an arm, a hand).
    ///
    /// Units: radians, radians per second, newton metres (prismatic joints: metres, m/s,
    /// newtons). `stamp_ns` is the publisher's clock (UNIX time in nanoseconds, or simulated
    /// time in a lockstep simulation).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
    pub struct JointState {
        pub stamp_ns: u64,
        pub seq: u64,
        pub names: Vec<String>,
        pub position_rad: Vec<f64>,
        pub velocity_rad_s: Vec<f64>,
        pub effort_nm: Vec<f64>,
    }

    /// An 8-bit grey camera image, row-major, `stride_bytes` per row. Published by the
    /// simulated camera on `ambidex/<cell>/sim/camera`; the vision node reads it.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct GrayFrame {
        /// Capture time, seconds (simulated time in lockstep, else UNIX time).
        pub t_s: f64,
        pub width: u32,
        pub height: u32,
        pub stride_bytes: u32,
        pub data: Vec<u8>,
    }
}

pub(super) fn register(r: &mut Registry) {
    r.add_type::<JointState>().add_type::<GrayFrame>();
}
