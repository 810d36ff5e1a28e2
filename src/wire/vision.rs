//! The vision node's output: tracked objects' poses on `ambidex/<cell>/vision/objects/<object>`
//! (tracking events go out as statechart events `vision.<object>.visible|lost|moved`).

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

crate::wire_messages! { family "vision";
    /// A tracked object's pose in the camera frame.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ObjectPose {
        pub t_s: f64,
        pub object: String,
        pub visible: bool,
        /// `camera_from_object`: translation in metres.
        pub position_m: [f64; 3],
        /// `camera_from_object`: rotation as a unit quaternion (x, y, z, w).
        pub quaternion_xyzw: [f64; 4],
    }
}

pub(super) fn register(r: &mut Registry) {
    r.add_type::<ObjectPose>();
}
