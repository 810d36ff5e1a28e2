//! The Shadow Dexterous Hand: its kinematic model ([`model`]), postures in the canonical
//! 24-joint order with the J1/J2 coupling ([`posture`]), velocity-limited moves
//! ([`trajectory`]), a small backend trait with a kinematic implementation that touches a
//! rigid object ([`backend`]), grasp prototypes and the grasp/open routines ([`grasp`]),
//! synthetic and recorded cap-turning demonstrations ([`demos`]), the structured UKR
//! manifold learnt from them ([`ukr`]) with its evaluation ([`ukr_eval`]), the
//! cap-turning cycle ([`cycle`]), the bus-facing goal/feedback/result types ([`skills`]) and
//! the command line ([`cli`]).
//!
//! Frames: everything geometric is in the palm frame of the URDF (`palm` link): fingers
//! extend along +z, the palm normal is -y, the thumb is on +x for the right hand. Angles are
//! radians unless a name says `_deg`.

pub mod backend;
pub mod bus_sim;
pub mod cli;
pub mod cycle;
pub mod demos;
pub mod error;
pub mod grasp;
pub mod model;
pub mod node;
pub mod plot;
pub mod posture;
pub mod registration;
pub mod sim_backend;
pub mod skills;
pub mod trajectory;
pub mod ukr;
pub mod ukr_eval;

pub use backend::{ContactObject, HandBackend, KinematicHand};
pub use error::HandError;
pub use model::{Finger, HandModel};
pub use posture::{HandPosture, JOINT_NAMES};
pub use trajectory::Trajectory;
