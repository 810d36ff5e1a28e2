//! The camera renders the jar's ArUco markers where the calibrated model projects them: the
//! corners found in the image (sub-pixel edge fits) are within 0.5 px of the analytic
//! projection of the true marker corners.

use ambidex::sim::render::MarkerView;
use ambidex::sim::{GrayImage, Scenario, World};
use nalgebra as na;
use std::path::Path;

fn world(yaml: &str) -> World {
    let s = Scenario::parse(&format!("robot: {{enabled: false}}\n{yaml}"), Path::new("t.yaml")).unwrap();
    World::from_scenario(&s, Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn sample(img: &GrayImage, p: na::Point2<f64>) -> f64 {
    // Bilinear, pixel centres at integers.
    let (x0, y0) = (p.x.floor(), p.y.floor());
    let (fx, fy) = (p.x - x0, p.y - y0);
    let g = |x: f64, y: f64| {
        img.get(x.clamp(0.0, img.width as f64 - 1.0) as u32, y.clamp(0.0, img.height as f64 - 1.0) as u32)
            as f64
    };
    let top = g(x0, y0) * (1.0 - fx) + g(x0 + 1.0, y0) * fx;
    let bot = g(x0, y0 + 1.0) * (1.0 - fx) + g(x0 + 1.0, y0 + 1.0) * fx;
    top * (1.0 - fy) + bot * fy
}

/// Corners of the marker's black square found from the image alone, starting from rough
/// guesses: each side's edge is located to sub-pixel by the 50 % crossing between the white
/// margin and the black border along normals, a line is fitted, and adjacent lines meet.
fn find_corners(img: &GrayImage, guess: &[na::Point2<f64>; 4]) -> [na::Point2<f64>; 4] {
    let centre = guess.iter().fold(na::Vector2::zeros(), |a, p| a + p.coords) / 4.0;
    let mut lines = Vec::new();
    for k in 0..4 {
        let (a, b) = (guess[k], guess[(k + 1) % 4]);
        let t = (b - a).normalize();
        let mut n = na::Vector2::new(-t.y, t.x);
        if n.dot(&(a.coords - centre)) < 0.0 {
            n = -n; // outward
        }
        let len = (b - a).norm();
        // The white margin and the black border are one cell wide: probe at most 0.45 cell
        // (in px along the normal) either side of the edge.
        let extent = 2.0 * (a.coords - centre).dot(&n).abs();
        let half = (0.45 * extent / 6.0).min(3.0);
        let mut pts = Vec::new();
        for i in 1..20 {
            let s = 0.15 + 0.7 * i as f64 / 20.0;
            let base = a + (b - a) * s;
            // Profile from `half` px outside (white) to `half` px inside (black).
            let prof: Vec<(f64, f64)> = (0..=60)
                .map(|j| {
                    let d = half - 2.0 * half * j as f64 / 60.0;
                    (d, sample(img, base + n * d))
                })
                .collect();
            let (hi, lo) = (prof[0].1, prof[60].1);
            let mid = 0.5 * (hi + lo);
            for w in prof.windows(2) {
                if w[0].1 >= mid && w[1].1 < mid {
                    let f = (w[0].1 - mid) / (w[0].1 - w[1].1);
                    let d = w[0].0 + (w[1].0 - w[0].0) * f;
                    pts.push(base + n * d);
                    break;
                }
            }
        }
        assert!(pts.len() > 10, "edge {k} not found (len {len})");
        // Total least squares line through pts.
        let m = pts.iter().fold(na::Vector2::zeros(), |acc, p| acc + p.coords) / pts.len() as f64;
        let mut c = na::Matrix2::zeros();
        for p in &pts {
            let d = p.coords - m;
            c += d * d.transpose();
        }
        let e = c.symmetric_eigen();
        let i = if e.eigenvalues[0] > e.eigenvalues[1] { 0 } else { 1 };
        let dir = e.eigenvectors.column(i).into_owned();
        lines.push((m, dir));
    }
    let mut out = [na::Point2::origin(); 4];
    for k in 0..4 {
        // Corner k is where side k-1 (from k-1 to k) meets side k.
        let (p1, d1) = lines[(k + 3) % 4];
        let (p2, d2) = lines[k];
        let a = na::Matrix2::from_columns(&[d1, -d2]);
        let st = a.lu().solve(&(p2 - p1)).expect("sides not parallel");
        out[k] = na::Point2::from(p1 + d1 * st[0]);
    }
    out
}

fn check_markers(w: &mut World, expect_visible: usize) -> f64 {
    let img = w.render_camera();
    assert_eq!((img.width, img.height), (1280, 720));
    let views: Vec<MarkerView> = w.marker_views();
    let mut worst = 0.0f64;
    let mut seen = 0;
    for m in &views {
        let Some(c) = w.renderer().marker_corners_px(m) else {
            continue;
        };
        // Facing the camera and inside the image?
        let cam_from_marker = w.renderer().world_from_camera.inverse() * m.world_from_marker;
        let facing =
            (cam_from_marker.rotation * na::Vector3::z()).dot(&cam_from_marker.translation.vector) < 0.0;
        let inside = c.iter().all(|p| p.x > 5.0 && p.y > 5.0 && p.x < 1275.0 && p.y < 715.0);
        if !facing || !inside {
            continue;
        }
        // Rough guess: analytic corners perturbed by ~1.5 px.
        let guess = [
            c[0] + na::Vector2::new(1.2, -0.8),
            c[1] + na::Vector2::new(-1.0, 1.1),
            c[2] + na::Vector2::new(0.9, 1.3),
            c[3] + na::Vector2::new(-1.4, -0.7),
        ];
        let found = find_corners(&img, &guess);
        for k in 0..4 {
            let e = (found[k] - c[k]).norm();
            println!(
                "marker {} corner {k}: analytic {:.3?} found {:.3?} err {e:.3}",
                m.id,
                c[k].coords.as_slice(),
                found[k].coords.as_slice()
            );
            worst = worst.max(e);
        }
        seen += 1;
    }
    assert_eq!(seen, expect_visible, "visible markers");
    worst
}

#[test]
fn rendered_marker_corners_match_the_analytic_projection() {
    let mut w = world("camera: {noise_sigma: 0.0}");
    let worst = check_markers(&mut w, 2);
    println!("worst corner error {worst:.3} px");
    assert!(worst < 0.5, "corner error {worst} px");
    // Mild blur and noise keep the corners within the bound.
    let mut w = world("camera: {noise_sigma: 2.0, blur_sigma_px: 0.7}");
    let worst = check_markers(&mut w, 2);
    println!("with blur and noise: worst corner error {worst:.3} px");
    assert!(worst < 0.5, "corner error {worst} px");
}

#[test]
fn an_arm_in_front_hides_the_marker() {
    let mut w = world("camera: {noise_sigma: 0.0}");
    let before = w.render_camera();
    // A body marker facing the camera.
    let cam = w.renderer().world_from_camera;
    let m = w
        .marker_views()
        .into_iter()
        .find(|m| {
            let c = cam.inverse() * m.world_from_marker;
            (c.rotation * na::Vector3::z()).dot(&c.translation.vector) < -0.5 * c.translation.vector.norm()
        })
        .expect("a marker facing the camera");
    let c = w.renderer().marker_corners_px(&m).unwrap();
    let centre = c.iter().fold(na::Vector2::zeros(), |a, p| a + p.coords) / 4.0;
    // A probe fingertip held between the camera and the marker.
    let cam = w.renderer().world_from_camera.translation.vector;
    let mk = m.world_from_marker.translation.vector;
    let p = cam + (mk - cam) * 0.9;
    w.add_probe("blocker", Default::default(), &na::Isometry3::translation(p.x, p.y, p.z));
    w.step();
    let after = w.render_camera();
    let (u, v) = (centre.x.round() as u32, centre.y.round() as u32);
    let changed = (before.get(u, v) as i32 - after.get(u, v) as i32).abs();
    // The centre pixel now shows the occluder's grey (70) instead of a marker cell.
    assert_eq!(
        after.get(u, v),
        70,
        "before {} after {} (changed {changed})",
        before.get(u, v),
        after.get(u, v)
    );
}

#[test]
fn same_seed_same_pixels_and_blackout_fault() {
    let mut a = world("seed: 5");
    let mut b = world("seed: 5");
    assert_eq!(a.render_camera(), b.render_camera());
    let mut c = world("seed: 5\nfaults: [{at_s: 0.0, kind: camera_blackout}]\ncamera: {noise_sigma: 0}");
    c.step();
    assert!(c.render_camera().data.iter().all(|&p| p == 0));
}

/// The debugging snapshot sees the jar the person holds where it is: from the person's side,
/// 0.3 m from the body's axis (40 deg wide, 400 px: 549 px per metre at 1 m), the 8 cm wide,
/// 9 cm tall body, its front 3.2 cm nearer, spans about 150 x 165-184 px; the lid is seen
/// above it and nothing green below; the views beside it are the same world from other sides.
#[test]
fn the_snapshot_shows_the_jar_and_its_lid_where_they_are() {
    use ambidex::sim::snapshot::View;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut w = World::from_scenario_file(&root.join("config/scenarios/handover.yaml"), root).unwrap();
    w.run_until(0.1);
    let jar = w.ground_truth().world_from_jar;
    let centre = jar * na::Point3::new(0.0, 0.0, 0.045); // the body's centre (the frame is at its base)
    let img = w.snapshot(&View::looking_at(centre, jar.rotation * na::Vector3::x(), 0.3));
    let count = |c: [u8; 3], rows: std::ops::Range<u32>| {
        rows.flat_map(|v| (0..img.width).map(move |u| (u, v)))
            .filter(|&(u, v)| {
                let p = img.data[(v * img.width + u) as usize];
                // Same hue: each channel within 10 % of the colour's, scaled by the shading.
                let s = p.iter().map(|&x| x as f64).sum::<f64>() / c.iter().map(|&x| x as f64).sum::<f64>();
                (0..3).all(|k| (p[k] as f64 - s * c[k] as f64).abs() < 0.1 * 255.0 * s)
            })
            .count()
    };
    let body = count([60, 110, 220], 0..img.height);
    let lid_above = count([40, 180, 70], 0..img.height / 2);
    let lid_below = count([40, 180, 70], img.height / 2..img.height);
    assert!((20_000..=32_000).contains(&body), "jar body pixels {body}");
    assert!(
        lid_above > 1_000 && lid_below == 0,
        "lid pixels {lid_above} above the centre, {lid_below} below"
    );
    let all = w.snapshot_of_jar();
    assert_eq!((all.width, all.height), (1600, 300));
}
