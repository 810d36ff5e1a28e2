//! ambidex-vision: the robot's eyes. ArUco/AprilTag marker detection on OpenCV 4.6 (contrib
//! `aruco`), camera calibration files, 6-D marker and object poses, tracking with the events
//! the state machine consumes, frame sources, and the `ambidex vision ...` CLI. The only crate of
//! ambidex that links OpenCV; it knows nothing about the bus (the vision node adapter feeds it
//! frames and publishes its events).
//!
//! Pieces: [`dictionary`] names -> [`detector::Detector`] (corners) -> [`pose::PoseEstimator`]
//! with a [`camera::CameraModel`] and [`objects::ObjectSet`] (object poses) ->
//! [`tracker::ObjectTracker`] (filtered poses, events). [`tracker::Tracker`] bundles them per
//! frame; [`source`] yields frames. [`synth`] renders test images with known poses.

/// A temporary directory removed when the test ends (shared with the test crates).
#[cfg(test)]
#[path = "../../tests/support/tempdir.rs"]
mod tempdir;

pub mod bench;
pub mod calibrate;
pub mod camera;
pub mod cli;
pub mod config;
pub mod detector;
pub mod dictionary;
pub mod draw;
pub mod edge_refine;
pub mod error;
pub mod marker;
pub mod mounting;
pub mod objects;
pub mod pose;
pub mod source;
pub mod synth;
pub mod tracker;

pub use error::VisionError;
