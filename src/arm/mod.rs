//! The robot server: both arms of the cell as one node, with checked trajectories, a
//! prediction horizon against the other arm, the security box and a deadman.
//!
//! - [`trajectory`]: joint paths timed by one synchronised trapezoidal profile;
//! - [`planner`]: joint goals (given, or by IK with the seed's redundancy strategies), and the
//!   whole-path check against the scene before anything moves;
//! - [`handover`]: where the object is passed and the receiver's grasp there;
//! - [`scene`]: the hands' postures and the objects seen, as obstacles;
//! - [`mode`]: one arm's operating mode (idle, moving, holding, protective stop, recovering), statig;
//! - [`controller`]: one arm's motion stepped at the control rate, stopping along its path;
//! - [`node`]: `ambidex node arm` on the bus, with the kinematic and simulated-world backends.

pub mod bench;
pub mod controller;
pub mod handover;
pub mod mode;
pub mod node;
pub mod planner;
pub mod rrt;
pub mod scene;
pub mod trajectory;
