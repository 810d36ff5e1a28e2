//! The `ambidex sim` command line: run a scenario with a script of joint targets, render a
//! camera frame, benchmark the cell. `Command` is a `clap::Subcommand`; the binary dispatches
//! `ambidex sim ...` to [`run`].

use super::render::GrayImage;
use super::scenario::Scenario;
use super::script::{run_script, Script};
use super::world::World;
use crate::kinematics::cell::Side;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `ambidex sim` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Run a scenario driven by a script of joint targets and print what happened.
    #[command(
        long_about = "Run a scenario driven by a script of joint targets and print what happened.\n\n\
        Example: ambidex sim run config/scenarios/power_grasp.yaml --script config/scenarios/scripts/power_grasp.yaml --json"
    )]
    Run {
        /// Scenario YAML (config/scenarios/*.yaml).
        #[arg(value_parser = crate::assets::path_arg)]
        scenario: PathBuf,
        /// Script YAML: duration_s, sample_every_s, commands [{at_s, group, q_rad} | {at_s, let_go}].
        #[arg(value_parser = crate::assets::path_arg, long)]
        script: PathBuf,
        /// Print the full report as JSON (default: a short summary).
        #[arg(long)]
        json: bool,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Write camera frames as PGM into this directory, every --frame-every-s.
        #[arg(long)]
        frames: Option<PathBuf>,
        #[arg(long, default_value_t = 0.5)]
        frame_every_s: f64,
        /// Write the world at the script's end as PNG: the jar and what holds it from four
        /// sides, every collider coloured by what it belongs to (not the camera's view).
        #[arg(long)]
        snapshot: Option<PathBuf>,
    },
    /// Render one camera frame of a scenario (after --at-s of physics) as PGM.
    #[command(long_about = "Render one camera frame of a scenario as a binary PGM.\n\n\
        Example: ambidex sim render config/scenarios/handover.yaml --out /tmp/frame.pgm")]
    Render {
        #[arg(value_parser = crate::assets::path_arg)]
        scenario: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 0.0)]
        at_s: f64,
        /// Also print the markers' true corner pixels (OpenCV order) and poses as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Benchmark the full cell: physics realtime factor on one core and render time per frame.
    #[command(long_about = "Benchmark the full cell (two arms, two hands, jar, person): the physics \
        realtime factor on one core at the scenario's rate and the time to render one 1280x720 frame.\n\n\
        Example: ambidex sim bench --json")]
    Bench {
        /// Scenario (default: the built-in default cell).
        #[arg(value_parser = crate::assets::path_arg, long)]
        scenario: Option<PathBuf>,
        /// Simulated seconds to time.
        #[arg(long, default_value_t = 4.0)]
        seconds: f64,
        #[arg(long, default_value_t = 30)]
        frames: usize,
        #[arg(long)]
        json: bool,
    },
}

pub(crate) fn repo_root() -> PathBuf {
    // Scenario paths (URDFs, camera.yaml) are relative to the asset root.
    crate::assets::root()
}

fn write_pgm(path: &Path, img: &GrayImage) -> anyhow::Result<()> {
    std::fs::write(path, img.to_pgm()).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}

/// Runs a `sim` subcommand; returns the process exit code.
pub fn run(cmd: Command) -> anyhow::Result<i32> {
    let root = repo_root();
    match cmd {
        Command::Run { scenario, script, json, seed, frames, frame_every_s, snapshot } => {
            let mut s = Scenario::load(&scenario)?;
            if let Some(seed) = seed {
                s.seed = seed;
            }
            let script = Script::load(&script)?;
            let mut world = World::from_scenario(&s, &root)?;
            if let Some(dir) = &frames {
                std::fs::create_dir_all(dir)?;
            }
            let mut frame_err = None;
            let report =
                run_script(&mut world, &script, frames.as_ref().map(|_| frame_every_s), |t, img| {
                    if let Some(dir) = &frames {
                        if let Err(e) = write_pgm(&dir.join(format!("frame_{:08.3}.pgm", t)), &img) {
                            frame_err.get_or_insert(e);
                        }
                    }
                })?;
            if let Some(e) = frame_err {
                return Err(e);
            }
            if let Some(path) = &snapshot {
                world
                    .snapshot_of_jar()
                    .save_png(path)
                    .map_err(|e| anyhow::anyhow!("cannot write the snapshot {e}"))?;
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                let gt = &report.final_state.ground_truth;
                let p = gt.world_from_jar.translation.vector;
                println!(
                    "{}: {} steps at {} Hz; lid {:.3} turns (released: {}), rise {:.4} m; jar at [{:.3}, {:.3}, {:.3}] m, tilted {:.1} deg; person holding: {}; max fingertip pressure {:.2} N",
                    s.name,
                    report.steps,
                    report.physics_rate_hz,
                    gt.lid_turns,
                    gt.lid_released,
                    gt.lid_rise_m,
                    p.x,
                    p.y,
                    p.z,
                    gt.jar_tilt_deg(),
                    gt.person_holding,
                    report.max_fingertip_pressure_n
                );
                for stop in &report.safety_stops {
                    println!("  {stop}");
                }
            }
            Ok(0)
        }
        Command::Render { scenario, out, at_s, json } => {
            let mut world = World::from_scenario_file(&scenario, &root)?;
            world.run_until(at_s);
            let img = world.render_camera();
            write_pgm(&out, &img)?;
            if json {
                let markers: Vec<_> = world
                    .marker_views()
                    .iter()
                    .map(|m| {
                        serde_json::json!({
                            "id": m.id,
                            "size_m": m.size_m,
                            "world_from_marker": m.world_from_marker,
                            "corners_px": world.renderer().marker_corners_px(m)
                                .map(|c| c.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>()),
                        })
                    })
                    .collect();
                let report = serde_json::json!({
                    "image": out,
                    "width": img.width,
                    "height": img.height,
                    "time_s": world.time_s(),
                    "ground_truth": true,
                    "markers": markers,
                });
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                println!("wrote {} ({}x{})", out.display(), img.width, img.height);
            }
            Ok(0)
        }
        Command::Bench { scenario, seconds, frames, json } => {
            let s = match scenario {
                Some(p) => Scenario::load(&p)?,
                None => Scenario { name: "default cell".into(), ..Scenario::default() },
            };
            let b = bench(&s, &root, seconds, frames)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&b)?);
            } else {
                println!(
                    "{} bodies, {} joints at {} Hz: realtime factor {:.2} ({:.3} ms/step); render {:.2} ms/frame ({}x{})",
                    b.bodies, b.joints, b.physics_rate_hz, b.realtime_factor, b.step_ms, b.render_ms, b.width, b.height
                );
            }
            Ok(0)
        }
    }
}

/// Benchmark figures.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchReport {
    pub scenario: String,
    pub physics_rate_hz: f64,
    pub bodies: usize,
    pub joints: usize,
    pub simulated_s: f64,
    pub wall_s: f64,
    pub realtime_factor: f64,
    pub step_ms: f64,
    pub render_ms: f64,
    pub width: u32,
    pub height: u32,
    pub threads: usize,
}

/// Times the physics (hands cycling between open and closed, arms between their start posture
/// and one 0.2 rad away, so the safety controller checks them) and the renderer.
pub fn bench(s: &Scenario, root: &Path, seconds: f64, frames: usize) -> anyhow::Result<BenchReport> {
    let mut world = World::from_scenario(s, root)?;
    let groups = world.groups();
    let arm_start: Vec<(String, Vec<f64>)> = world
        .joint_states()
        .into_iter()
        .filter(|g| Side::of_arm_group(&g.group).is_some())
        .map(|g| (g.group, g.position_rad))
        .collect();
    let steps = (seconds / world.dt_s()).round() as usize;
    let t0 = Instant::now();
    for k in 0..steps {
        if k % 250 == 0 {
            // Alternate open and half-closed hand postures so the joints move.
            let closed = (k / 250) % 2 == 1;
            for g in &groups {
                if g.ends_with("_hand") {
                    let mut q = vec![0.0; 24];
                    if closed {
                        for i in [3, 4, 5, 7, 8, 9, 11, 12, 13, 16, 17, 18] {
                            q[i] = 0.8;
                        }
                    }
                    world.set_joint_targets(g, &q)?;
                }
            }
            for (g, start) in &arm_start {
                let q: Vec<f64> = start
                    .iter()
                    .zip([0.2, 0.1, 0.0, 0.2, 0.0, 0.1, 0.0])
                    .map(|(q, d)| if closed { q + d } else { *q })
                    .collect();
                world.set_joint_targets(g, &q)?;
            }
        }
        world.step();
    }
    let wall = t0.elapsed().as_secs_f64();
    let sim = steps as f64 * world.dt_s();
    let mut render_s = 0.0;
    let mut w = 0;
    let mut h = 0;
    for _ in 0..frames.max(1) {
        let t = Instant::now();
        let img = world.render_camera();
        render_s += t.elapsed().as_secs_f64();
        w = img.width;
        h = img.height;
        std::hint::black_box(&img);
    }
    let (bodies, joints) = world.counts();
    Ok(BenchReport {
        scenario: s.name.clone(),
        physics_rate_hz: s.physics.rate_hz,
        bodies,
        joints,
        simulated_s: sim,
        wall_s: wall,
        realtime_factor: sim / wall,
        step_ms: 1e3 * wall / steps.max(1) as f64,
        render_ms: 1e3 * render_s / frames.max(1) as f64,
        width: w,
        height: h,
        threads: 1,
    })
}
