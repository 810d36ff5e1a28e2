//! `ambidex arm bench`: what a reach costs the robot server before the arm moves.
//!
//! - `plan_ms`: IK for the lid of the jar at the cell's hand-over pose (a free-axis pose with
//!   Eq. 1), the trajectory from rest, and the whole-path check, per repeat;
//! - `check_us`: one check of the whole cell's configuration (both arms and hands against the
//!   box, the environment and each other).
//!
//! On one thread; use a release build for figures.

use std::sync::Arc;
use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::planner::{Planner, PoseTarget};
use crate::kinematics::cell::{Cell, Side};
use crate::kinematics::symmetry::Strategy;

#[derive(Debug, Clone, serde::Serialize)]
pub struct ArmBench {
    pub build: &'static str,
    pub repeats: usize,
    pub plan_ms_p50: f64,
    pub plan_ms_p90: f64,
    /// Samples the whole-path check looked at in one plan.
    pub path_samples: usize,
    pub trajectory_s: f64,
    pub check_us_p50: f64,
    pub check_us_p90: f64,
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// Runs the benchmark on the cell below `root`.
pub fn run(root: &std::path::Path, repeats: usize) -> anyhow::Result<ArmBench> {
    let cell = Arc::new(Cell::load(root)?);
    let mut planner = Planner::new(cell.clone(), 2.0);
    let rest = cell.arm(Side::Right).rest_q.clone();
    let left = cell.arm(Side::Left).rest_q.clone();
    let h = &cell.geometry.handover;
    let lid = Isometry3::from_parts(
        Translation3::new(
            h.jar_position_m[0],
            h.jar_position_m[1],
            h.jar_position_m[2] + cell.geometry.jar.lid_height_m,
        ),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), h.jar_yaw_rad),
    );
    let tool = lid * Isometry3::rotation(Vector3::y() * cell.geometry.grasp.pitch_rad);
    let repeats = repeats.max(1);
    let mut plan_ms = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let t0 = Instant::now();
        let q = planner.solve_pose(
            Side::Right,
            &tool,
            PoseTarget::FreeAxis(Vector3::z_axis()),
            Strategy::Eq1,
            &rest,
            &left,
        )?;
        let traj = planner.plan_joints(Side::Right, &rest, &q, &left, 0.5)?;
        plan_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        last = Some(traj);
    }
    let traj = last.expect("one repeat");
    let path_samples = traj.samples(planner.check_step_rad(Side::Right)).len();
    let mut check_us = Vec::with_capacity(repeats * 10);
    let reach = traj.end().to_vec();
    for _ in 0..repeats * 10 {
        let t0 = Instant::now();
        let a = cell.check(Side::Right, &reach, &left).is_ok();
        let b = cell.check(Side::Left, &left, &reach).is_ok();
        check_us.push(t0.elapsed().as_secs_f64() * 1e6);
        std::hint::black_box((a, b));
    }
    Ok(ArmBench {
        build: if cfg!(debug_assertions) { "debug" } else { "release" },
        repeats,
        plan_ms_p50: percentile(&mut plan_ms.clone(), 0.5),
        plan_ms_p90: percentile(&mut plan_ms, 0.9),
        path_samples,
        trajectory_s: traj.duration_s(),
        check_us_p50: percentile(&mut check_us.clone(), 0.5),
        check_us_p90: percentile(&mut check_us, 0.9),
    })
}
