//! `ambidex vision ...`: detect, marker, calibrate, bench, track. Wired by the lead as
//! `Vision { #[command(subcommand)] cmd: ambidex_vision::cli::Command }` -> `cli::run(cmd)`.

use crate::bench;
use crate::calibrate::{calibrate_folder, Chessboard};
use crate::camera::{repo_path, CameraModel};
use crate::config::VisionConfig;
use crate::detector::{CornerRefinement, Detector, DetectorConfig};
use crate::dictionary::DictionaryName;
use crate::draw::draw_detections;
use crate::marker::{marker_image, write_image};
use crate::objects::ObjectSet;
use crate::pose::PoseEstimator;
use crate::source::{self, read_gray};
use crate::tracker::Tracker;
use anyhow::Context;

/// `println!` that ends the command quietly when stdout is closed (`... | head`).
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write;
        match writeln!(std::io::stdout().lock(), $($t)*) {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(0),
            r => r?,
        }
    }};
}
use opencv::prelude::*;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Detect markers in an image; with a camera file and marker length, their poses too.
    #[command(long_about = "Detect ArUco/AprilTag markers in an image and print them.\n\n\
Corners are in OpenCV's order (top-left, top-right, bottom-right, bottom-left of the printed \
marker), pixels with the top-left pixel's centre at (0,0). Poses (with --camera and \
--marker-length) are camera_from_marker from SOLVEPNP_IPPE_SQUARE, metres.\n\n\
Example:\n  ambidex vision detect photo.png --dict 4x4_50 --camera config/camera.yaml \
--marker-length 0.04 --draw out.png --json")]
    Detect(DetectArgs),
    /// Write a printable marker PNG.
    #[command(long_about = "Write marker ID of dictionary NAME as an image: a black square of \
--px pixels inside a white quiet zone of --margin pixels (default: one marker cell).\n\n\
Example:\n  ambidex vision marker --dict 4x4_50 --id 0 --px 400 -o jar_body_0.png")]
    Marker {
        #[arg(long)]
        dict: String,
        #[arg(long)]
        id: i32,
        #[arg(long, default_value_t = 400)]
        px: i32,
        /// White quiet zone on each side, pixels (default: one cell of the marker).
        #[arg(long)]
        margin: Option<i32>,
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Calibrate a camera from a folder of chessboard images.
    #[command(long_about = "Find a chessboard of COLS x ROWS inner corners in every image of \
the folder, run calibrateCamera and write an OpenCV calibration file.\n\n\
Example:\n  ambidex vision calibrate shots/ --cols 9 --rows 6 --square-m 0.025 -o config/camera.yaml")]
    Calibrate {
        folder: PathBuf,
        #[arg(long)]
        cols: u32,
        #[arg(long)]
        rows: u32,
        #[arg(long)]
        square_m: f64,
        #[arg(short = 'o', long)]
        output: PathBuf,
        /// Hold k3 at 0 (CALIB_FIX_K3): steadier with few or central views.
        #[arg(long)]
        fix_k3: bool,
        #[arg(long)]
        json: bool,
    },
    /// Measure the camera's mounting (world_from_camera) from an image of the table's board.
    #[command(long_about = "Detect the marker board lying in the cell (an objects file whose one \
object is the world: its markers' poses in the world frame, as config/boards/table.yaml) in an \
image from the camera, fit all its corners seen, and print the camera's pose in the world \
(OpenCV camera frame: x right, y down, z forward; xyz_m and fixed-axis rpy_rad, as the cell's \
files write poses). At least two of the board's markers must be seen.\n\n\
Example:\n  ambidex vision calibrate-mounting frame.png --board config/boards/table.yaml \
-o /tmp/mounting.yaml --json")]
    CalibrateMounting {
        image: PathBuf,
        #[arg(long, default_value = "config/boards/table.yaml")]
        board: PathBuf,
        /// Camera calibration and detector parameters.
        #[arg(long, default_value = "config/vision.yaml")]
        config: PathBuf,
        /// Write `world_from_camera: {xyz_m, rpy_rad}` (YAML) here.
        #[arg(short = 'o', long)]
        output: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Time detection and detection + pose on a rendered 1280x720 frame with two markers.
    #[command(long_about = "Render a 1280x720 frame with two 4 cm markers at 0.6 m and time \
detection and detection + pose on one thread, for OpenCV's default detector parameters and for \
those of the config.\n\nExample:\n  ambidex vision bench --json")]
    Bench {
        #[arg(long, default_value_t = 200)]
        iterations: usize,
        #[arg(long, default_value = "config/vision.yaml")]
        config: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Track the objects of config/objects.yaml in a video, image folder or webcam; print events.
    #[command(long_about = "Run the tracker on a source and print one JSON line per event \
(vision.OBJECT.visible / lost / moved). SOURCE is a video file, a folder of images (played at \
--fps) or v4l2:N / /dev/videoN.\n\nExample:\n  ambidex vision track v4l2:0 --max-frames 300")]
    Track {
        source: String,
        #[arg(long, default_value = "config/vision.yaml")]
        config: PathBuf,
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        #[arg(long)]
        max_frames: Option<u64>,
        /// Report moves of this object (as if the robot were reaching for it).
        #[arg(long)]
        reaching: Option<String>,
        /// Also print every object pose per frame.
        #[arg(long)]
        poses: bool,
    },
}

/// Arguments of `ambidex vision detect`.
#[derive(Debug, Clone, clap::Args)]
pub struct DetectArgs {
    pub image: PathBuf,
    /// Dictionary name (4x4_50 ... 7x7_1000, aruco_original, apriltag_16h5 ... apriltag_36h11).
    #[arg(long)]
    pub dict: Option<String>,
    /// OpenCV calibration file (YAML/XML).
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// Marker side (black square), metres.
    #[arg(long)]
    pub marker_length: Option<f64>,
    /// Objects file: also print fused object poses.
    #[arg(long)]
    pub objects: Option<PathBuf>,
    /// Corner refinement: none, subpix, contour, apriltag, edge_fit (overrides the config).
    #[arg(long)]
    pub refine: Option<CornerRefinement>,
    /// Detector parameters (the `detector` section of this file).
    #[arg(long, default_value = "config/vision.yaml")]
    pub config: PathBuf,
    /// Write the image with markers and pose axes drawn.
    #[arg(long)]
    pub draw: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

/// Run `detect` and build its JSON report (`{"markers":[...], "detect_ms":T}` plus
/// `"objects"` with `--objects`); also returns the number of markers found.
pub fn detect_report(args: &DetectArgs) -> anyhow::Result<(Value, usize)> {
    let cfg = load_config(&args.config)?;
    let mut det_cfg: DetectorConfig = cfg.detector;
    if let Some(d) = &args.dict {
        det_cfg.dictionary = DictionaryName::parse(d)?;
    }
    if let Some(r) = args.refine {
        det_cfg.corner_refinement = r;
    }
    if args.marker_length.is_some() != args.camera.is_some() && args.objects.is_none() {
        anyhow::bail!("--camera and --marker-length go together (poses need both)");
    }
    if let Some(l) = args.marker_length {
        anyhow::ensure!(l > 0.0, "--marker-length must be > 0 m, got {l}");
    }
    let cam = match &args.camera {
        Some(p) => Some(CameraModel::load(p)?),
        None if args.objects.is_some() => Some(CameraModel::load(repo_path(&cfg.camera))?),
        None => None,
    };
    let img = read_gray(&args.image)?;
    if let Some(c) = &cam {
        if (img.cols() as u32, img.rows() as u32) != (c.width_px, c.height_px) {
            eprintln!(
                "warning: image is {}x{} but the calibration is for {}x{}",
                img.cols(),
                img.rows(),
                c.width_px,
                c.height_px
            );
        }
    }
    let detector = Detector::new(det_cfg)?;
    let t0 = Instant::now();
    let dets = detector.detect(&img)?;
    let detect_ms = t0.elapsed().as_secs_f64() * 1e3;
    let est = cam.clone().map(PoseEstimator::new).transpose()?;
    let mut markers = Vec::new();
    let mut axes = Vec::new();
    for d in &dets {
        let mut m = json!({
            "id": d.id,
            "corners": d.corners_px.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        });
        if let (Some(est), Some(l)) = (&est, args.marker_length) {
            let mp = est.marker_pose(d, l)?;
            m["pose"] = pose_json(&mp.camera_from_marker, mp.reprojection_rms_px);
            axes.push((mp.camera_from_marker, l * 0.75));
        }
        markers.push(m);
    }
    let mut out = json!({ "markers": markers, "detect_ms": detect_ms });
    if let (Some(est), Some(op)) = (&est, &args.objects) {
        let set = ObjectSet::load(repo_path(op))?;
        let poses = est.object_poses(&dets, &set)?;
        out["objects"] = Value::Array(
            poses
                .iter()
                .map(|p| {
                    axes.push((p.camera_from_object, 0.05));
                    let mut v = pose_json(&p.camera_from_object, p.reprojection_rms_px);
                    v["name"] = json!(p.name);
                    v["marker_ids"] = json!(p.marker_ids);
                    v
                })
                .collect(),
        );
    }
    if let Some(out_path) = &args.draw {
        let drawn = draw_detections(&img, &dets, &axes, cam.as_ref())?;
        write_image(out_path, &drawn)?;
    }
    if dets.is_empty() {
        eprintln!("no markers of {} found in {}", detector.config().dictionary, args.image.display());
    }
    Ok((out, dets.len()))
}

fn load_config(path: &PathBuf) -> anyhow::Result<VisionConfig> {
    let p = repo_path(path);
    if p.is_file() {
        Ok(VisionConfig::load(&p)?)
    } else if path == &PathBuf::from("config/vision.yaml") {
        Ok(VisionConfig::default())
    } else {
        anyhow::bail!("{}: no such config file", path.display())
    }
}

fn pose_json(pose: &nalgebra::Isometry3<f64>, rms: f64) -> Value {
    let t = pose.translation.vector;
    let r = pose.rotation.scaled_axis();
    let q = pose.rotation;
    json!({
        "position_m": [t.x, t.y, t.z],
        "rvec_rad": [r.x, r.y, r.z],
        "quaternion_xyzw": [q.i, q.j, q.k, q.w],
        "reprojection_rms_px": rms,
    })
}

/// Run a vision subcommand; returns the process exit code.
pub fn run(cmd: Command) -> anyhow::Result<i32> {
    match cmd {
        Command::Detect(args) => {
            let (out, n) = detect_report(&args)?;
            if args.json {
                outln!("{}", serde_json::to_string(&out)?);
            } else {
                outln!("{n} marker(s) in {:.2} ms", out["detect_ms"].as_f64().unwrap_or(0.0));
                for m in out["markers"].as_array().into_iter().flatten() {
                    outln!("{m}");
                }
            }
            Ok(0)
        }
        Command::Marker { dict, id, px, margin, output } => {
            let d = DictionaryName::parse(&dict)?;
            let cells = d.marker_bits()? + 2;
            let img = marker_image(d, id, px, margin.unwrap_or(px / cells))?;
            write_image(&output, &img)?;
            outln!("wrote {} ({} id {id}, {px} px square)", output.display(), d);
            Ok(0)
        }
        Command::Calibrate { folder, cols, rows, square_m, output, fix_k3, json } => {
            let board = Chessboard { cols, rows, square_m };
            let cal = calibrate_folder(&folder, &board, fix_k3)?;
            cal.camera.save(&output, &[("rms_reprojection_px", cal.rms_px)])?;
            let summary = json!({
                "output": output,
                "rms_px": cal.rms_px,
                "used": cal.used.len(),
                "skipped": cal.skipped,
                "fx": cal.camera.fx(), "fy": cal.camera.fy(),
                "cx": cal.camera.cx(), "cy": cal.camera.cy(),
                "distortion": cal.camera.distortion,
            });
            if json {
                outln!("{summary}");
            } else {
                outln!("{}", serde_json::to_string_pretty(&summary)?);
            }
            Ok(0)
        }
        Command::CalibrateMounting { image, board, config, output, json } => {
            let cfg = load_config(&config)?;
            let cam_path = repo_path(&cfg.camera);
            let camera = CameraModel::load(&cam_path)?;
            let board_path = repo_path(&board);
            let set = ObjectSet::load(&board_path)?;
            let detector =
                Detector::new(DetectorConfig { dictionary: set.dictionary, ..cfg.detector.clone() })?;
            let img = read_gray(&image)?;
            let m = crate::mounting::measure_mounting(&img, camera, &detector, &set)
                .with_context(|| format!("{}: the board {}", image.display(), board_path.display()))?;
            let t = m.world_from_camera.translation.vector;
            let rpy = crate::mounting::rpy_rad(&m.world_from_camera);
            // The pose as the cell's files write it: the line the mounting file holds.
            let line = format!(
                "world_from_camera: {{xyz_m: [{:.5}, {:.5}, {:.5}], rpy_rad: [{:.6}, {:.6}, {:.6}]}}",
                t.x, t.y, t.z, rpy[0], rpy[1], rpy[2]
            );
            let used =
                format!("markers {:?}, RMS reprojection {:.3} px", m.marker_ids, m.reprojection_rms_px);
            if let Some(out) = &output {
                let text = format!(
                    "# The camera's mounting measured by `ambidex vision calibrate-mounting` from {} ({used}).\n\
                     # OpenCV camera frame (x right, y down, z forward) in the world frame; fixed-axis rpy.\n\
                     {line}\n",
                    image.display(),
                );
                std::fs::write(out, text).with_context(|| format!("writing {}", out.display()))?;
            }
            if json {
                let summary = json!({
                    "xyz_m": [t.x, t.y, t.z],
                    "rpy_rad": rpy,
                    "marker_ids": m.marker_ids,
                    "reprojection_rms_px": m.reprojection_rms_px,
                });
                outln!("{summary}");
            } else {
                outln!("{line} ({used})");
            }
            Ok(0)
        }
        Command::Bench { iterations, config, json } => {
            let cfg = load_config(&config)?;
            let cam_path = repo_path(&cfg.camera);
            let camera = CameraModel::load(&cam_path)
                .with_context(|| format!("bench camera {}", cam_path.display()))?;
            let (frame, _) = bench::bench_frame(&camera)?;
            let default = DetectorConfig { dictionary: cfg.detector.dictionary, ..DetectorConfig::default() };
            let opencv_default =
                DetectorConfig { corner_refinement: CornerRefinement::None, ..default.clone() };
            let opencv_subpix =
                DetectorConfig { corner_refinement: CornerRefinement::Subpix, ..default.clone() };
            let runs = [
                bench::bench_config("opencv_default", &opencv_default, &camera, &frame, iterations)?,
                bench::bench_config("opencv_default_subpix", &opencv_subpix, &camera, &frame, iterations)?,
                bench::bench_config("default_edge_fit", &default, &camera, &frame, iterations)?,
                bench::bench_config("config", &cfg.detector, &camera, &frame, iterations)?,
            ];
            let cfg_run = &runs[3];
            if json {
                outln!(
                    "{}",
                    json!({
                        "detect_ms": cfg_run.detect_ms,
                        "detect_pose_ms": cfg_run.detect_pose_ms,
                        "markers_found": cfg_run.markers_found,
                        "width": cfg_run.width, "height": cfg_run.height,
                        "threads": cfg_run.threads,
                        "runs": runs,
                    })
                );
            } else {
                for r in &runs {
                    outln!(
                        "{:<16} {}x{} threads={} markers={} detect {:.2} ms (min {:.2}), detect+pose {:.2} ms (min {:.2})",
                        r.label, r.width, r.height, r.threads, r.markers_found, r.detect_ms,
                        r.detect_ms_min, r.detect_pose_ms, r.detect_pose_ms_min
                    );
                }
            }
            Ok(if cfg_run.markers_found == 2 { 0 } else { 1 })
        }
        Command::Track { source, config, fps, max_frames, reaching, poses } => {
            let cfg = load_config(&config)?;
            let camera = CameraModel::load(repo_path(&cfg.camera))?;
            let objects = ObjectSet::load(repo_path(&cfg.objects))?;
            let mut tracker = Tracker::new(cfg.detector, camera, objects, cfg.tracker)?;
            if let Some(o) = &reaching {
                tracker.set_reaching(o, true)?;
            }
            let mut src = source::open(&source, fps)?;
            eprintln!("tracking from {}", src.describe());
            let mut n = 0u64;
            while let Some(frame) = src.next_frame()? {
                for e in tracker.update(&frame.image, frame.t_s)? {
                    let mut v = serde_json::to_value(&e)?;
                    v["name"] = json!(e.name());
                    outln!("{v}");
                }
                if poses {
                    for p in tracker.last_poses() {
                        let mut v = pose_json(&p.camera_from_object, p.reprojection_rms_px);
                        v["object"] = json!(p.name);
                        v["t_s"] = json!(frame.t_s);
                        v["marker_ids"] = json!(p.marker_ids);
                        outln!("{v}");
                    }
                }
                n += 1;
                if max_frames.is_some_and(|m| n >= m) {
                    break;
                }
            }
            eprintln!("{n} frame(s)");
            Ok(0)
        }
    }
}
