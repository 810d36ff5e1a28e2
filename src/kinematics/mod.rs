//! Robot models and kinematics: URDF files into kinematic trees ([`urdf_loader`],
//! [`robot_model`]), serial chains between any two links with allocation-free forward
//! kinematics and geometric Jacobians ([`chain`]), inverse kinematics with weighted-least-norm
//! joint-limit avoidance ([`ik`], [`weighted_least_norm`]).

pub mod budget_clock;
pub mod cell;
pub mod chain;
pub mod cli;
pub mod collision;
pub mod error;
pub mod frame;
pub mod handover;
pub mod ik;
pub mod reach_map;
pub mod robot_model;
pub mod shadow_hand;
pub mod symmetry;
pub mod trac_ik_protocol;
pub mod urdf_loader;
pub mod weighted_least_norm;

pub use cell::Side;
pub use chain::{ChainWorkspace, SerialChain};
pub use error::{KinematicsError, Location, UrdfError};
pub use frame::Frame;
pub use ik::{IkConfig, IkResult, IkSolver, IkStatus, IkTarget, NullSpaceObjective};
pub use robot_model::{Joint, JointKind, JointLimits, Link, RobotModel};
pub use urdf_loader::{load_urdf_file, load_urdf_str};
