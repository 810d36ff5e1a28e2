//! The simulated world: physics of the arms, the hands, the jar and its threaded
//! lid, the person who presents the jar, a camera and touch, on rapier3d.
//!
//! - [`scenario`]: scenario files with located errors.
//! - [`world`]: the [`World`] that steps everything; the API a node wraps.
//! - [`jar`] and [`thread`]: the oval jar body and the round lid on a helical thread with
//!   stiction, released after a set number of turns.
//! - [`person`]: holds the jar compliantly, moves it on a schedule, lets go.
//! - [`probe`]: minimal compliant fingertips for physics tests.
//! - [`touch`]: fingertip forces from the contact graph.
//! - [`articulation`], [`hand`], [`robot`]: URDF robots (read by the kinematics' loader) as
//!   position-controlled impulse joints; the Shadow hand's coupling and fingertips; the cell of
//!   `config/cell_geometry.yaml` and its URDF: table, frame, two arms and their hands, in the
//!   cell's world frame (origin on the table top, x towards the person, z up), the frame the
//!   kinematics and the reach map use.
//! - [`safety`]: the arms' safety controller (security box, table, frame, other arm).
//! - [`camera`], [`render`]: OpenCV camera model and the marker renderer; [`snapshot`]: views
//!   of every collider for a person to look at.
//! - [`aruco`]: the `DICT_4X4_50` marker codes.
//! - [`script`], [`cli`]: scripted runs and the `ambidex sim` commands; [`node`]: the bus-free
//!   core of `ambidex node sim` over a [`node::SimBus`] trait.

pub mod articulation;
pub mod aruco;
pub mod bus_adapter;
pub mod camera;
pub mod cli;
pub mod convert;
pub mod error;
pub mod hand;
pub mod jar;
pub mod node;
pub mod objects;
pub mod person;
pub mod probe;
pub mod render;
pub mod robot;
pub mod safety;
pub mod scenario;
pub mod script;
pub mod snapshot;
pub mod thread;
pub mod touch;
pub mod world;

pub use error::SimError;
pub use render::GrayImage;
pub use scenario::Scenario;
pub use world::{GroundTruth, World};
