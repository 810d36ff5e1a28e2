//! `ambidex arm bench`: what a reach costs the robot server before the arm moves.
//!
//! - `plan_ms`: `arm.reach_grasp`'s plan for the lid of the jar held at the cell's hand-over
//!   pose (precision prototype, Eq. 1): IK of the grasp and of the straight approach line, the
//!   trajectory from rest, and the whole-path check in the scene with the jar, the lid and the
//!   person's hand, per repeat;
//! - `check_us`: one check of the whole cell's configuration (both arms and hands against the
//!   box, the environment, the objects and each other).
//!
//! On one thread; use a release build for figures.

use std::sync::Arc;
use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::planner::{prototype_grasp, GraspTarget, Planner};
use super::scene::SceneInputs;
use crate::hand::grasp::GraspSet;
use crate::kinematics::cell::{Cell, Side};
use crate::kinematics::symmetry::Strategy;

#[derive(Debug, Clone, serde::Serialize)]
pub struct ArmBench {
    pub build: &'static str,
    pub repeats: usize,
    pub plan_ms_p50: f64,
    pub plan_ms_p90: f64,
    /// Postures the whole-path check looked at in one plan (its steps grow with the margin).
    pub path_samples: usize,
    /// The same path at the fixed step that keeps every point within the clearance.
    pub fixed_step_samples: usize,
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
    let world_from_jar = Isometry3::from_parts(
        Translation3::new(h.jar_position_m[0], h.jar_position_m[1], h.jar_position_m[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), h.jar_yaw_rad),
    );
    let world_from_lid = world_from_jar * Translation3::new(0.0, 0.0, 0.09);
    let mut inputs = SceneInputs::new(Isometry3::identity());
    inputs.object_at("jar", world_from_jar);
    inputs.object_at("lid", world_from_lid);
    inputs.set_grasped(Side::Right, Some("lid"));
    planner.scene = inputs.scene(&cell);
    let grasps = GraspSet::load(&root.join(crate::hand::grasp::GRASPS_FILE))?;
    let precision = grasps
        .prototypes
        .iter()
        .find(|g| g.name == "precision")
        .ok_or_else(|| anyhow::anyhow!("no `precision` grasp prototype"))?;
    let (object_from_tool, tool_palm_normal) =
        prototype_grasp(&precision.palm_from_object, [0.0, 0.0, 0.01], &cell.palm_from_grasp(Side::Right));
    let target = GraspTarget {
        world_from_object: world_from_lid,
        object_from_tool,
        tool_palm_normal,
        symmetric: true,
        strategy: Strategy::Eq1,
        approach_m: 0.06,
        line_step_m: 0.01,
        goal_seed: None,
    };
    let repeats = repeats.max(1);
    let mut plan_ms = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let t0 = Instant::now();
        let plan = planner.plan_grasp(Side::Right, &target, &rest, &left, 0.5)?;
        plan_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        last = Some(plan.traj);
    }
    let traj = last.expect("one repeat");
    let path_samples = planner.check_path(Side::Right, &traj, &left)?;
    let fixed_step_samples = traj.samples(planner.check_step_rad(Side::Right)).len();
    let mut check_us = Vec::with_capacity(repeats * 10);
    let reach = traj.end().to_vec();
    for _ in 0..repeats * 10 {
        let t0 = Instant::now();
        let a = cell.check_in(&planner.scene, Side::Right, &reach, &left).is_ok();
        let b = cell.check_in(&planner.scene, Side::Left, &left, &reach).is_ok();
        check_us.push(t0.elapsed().as_secs_f64() * 1e6);
        std::hint::black_box((a, b));
    }
    Ok(ArmBench {
        build: if cfg!(debug_assertions) { "debug" } else { "release" },
        repeats,
        plan_ms_p50: percentile(&mut plan_ms.clone(), 0.5),
        plan_ms_p90: percentile(&mut plan_ms, 0.9),
        path_samples,
        fixed_step_samples,
        trajectory_s: traj.duration_s(),
        check_us_p50: percentile(&mut check_us.clone(), 0.5),
        check_us_p90: percentile(&mut check_us, 0.9),
    })
}
