//! Synthesised cap-turning demonstrations: counts, limits, coupling, the CSV format and its
//! located errors, and the `demos` commands through the CLI.

use std::path::Path;

use crate::hand_common;
use ambidex::hand::demos::{self, SynthConfig};
use ambidex::hand::{HandError, JOINT_NAMES};
use hand_common::{model, run, scratch_dir};

#[test]
fn synthesised_demos_have_the_seed_shape_and_respect_limits_and_coupling() {
    let m = model();
    let set = demos::synthesize(&m, &SynthConfig::default()).unwrap();
    assert_eq!(set.sequences.len(), 25);
    assert_eq!(set.radii_m(), vec![0.015, 0.020, 0.025, 0.030, 0.035]);
    for r in set.radii_m() {
        assert_eq!(set.sequences.iter().filter(|s| s.radius_m == r).count(), 5);
    }
    for s in &set.sequences {
        assert!((30..=45).contains(&s.postures.len()), "sequence {} has {}", s.seq, s.postures.len());
        for p in &s.postures {
            assert!(p.is_valid(&m.limits, 0.0), "posture outside limits or coupling: {:?}", p.to_degrees());
            for (j2, j1) in [(4, 5), (8, 9), (12, 13), (17, 18)] {
                assert!(p.q_rad[j1] <= p.q_rad[j2]);
            }
        }
    }
    // Thumb, index and middle tips near the rim: within a few mm of the nominal rim circle
    // at the start of each sequence (contact phase).
    let lid = demos::LidGeometry::default();
    for s in &set.sequences {
        let p = &s.postures[0];
        for f in [ambidex::hand::Finger::Thumb, ambidex::hand::Finger::Index, ambidex::hand::Finger::Middle] {
            let tip = m.fingertip_m(p, f);
            let d = tip - lid.centre_palm_m;
            let in_plane = (d.x * d.x + d.z * d.z).sqrt();
            assert!((in_plane - s.radius_m).abs() < 0.006, "{:?} at {in_plane} for radius {}", f, s.radius_m);
        }
    }
    // Different seeds vary, the same seed repeats.
    let again = demos::synthesize(&m, &SynthConfig::default()).unwrap();
    assert_eq!(set, again);
    let other = demos::synthesize(&m, &SynthConfig { seed: 7, ..SynthConfig::default() }).unwrap();
    assert_ne!(set, other);
}

#[test]
fn csv_round_trip_and_cli_commands() {
    let dir = scratch_dir("csv");
    let out = dir.join("demos");
    assert_eq!(run(&["demos", "synth", "--out", out.to_str().unwrap(), "--seed", "3"]).unwrap(), 0);
    let set = demos::load(&out).unwrap();
    assert_eq!(set.sequences.len(), 25);
    let direct = demos::synthesize(&model(), &SynthConfig { seed: 3, ..SynthConfig::default() }).unwrap();
    for (a, b) in set.sequences.iter().zip(&direct.sequences) {
        assert_eq!(a.postures.len(), b.postures.len());
        for (p, q) in a.postures.iter().zip(&b.postures) {
            assert!(p.max_abs_diff(q) < 1e-6);
        }
    }
    let copy = dir.join("copy.csv");
    assert_eq!(run(&["demos", "import", out.to_str().unwrap(), "--out", copy.to_str().unwrap()]).unwrap(), 0);
    assert_eq!(demos::load(&copy).unwrap().len(), set.len());
}

fn header() -> String {
    format!("seq,radius_m,t,{}", JOINT_NAMES.join(","))
}

fn row(seq: u32, t: f64) -> String {
    format!("{seq},0.02,{t},{}", vec!["0.1"; 24].join(","))
}

fn parse_err(text: &str) -> (usize, usize, String) {
    match demos::parse_csv(text, Path::new("rec.csv")) {
        Err(HandError::Parse { line, column, reason, path }) => {
            assert_eq!(path, Path::new("rec.csv"));
            (line, column, reason)
        }
        other => panic!("expected a located parse error, got {other:?}"),
    }
}

#[test]
fn csv_import_errors_name_file_line_and_reason() {
    let ok = format!("# a comment\n{}\n{}\n{}\n", header(), row(0, 0.0), row(0, 0.1));
    assert_eq!(demos::parse_csv(&ok, Path::new("rec.csv")).unwrap().len(), 2);

    let (line, col, reason) = parse_err(&format!("seq,radius,t\n{}\n", row(0, 0.0)));
    assert_eq!((line, col), (1, 2));
    assert!(reason.contains("bad header") && reason.contains("radius_m"), "{reason}");

    let bad_joint = header().replace("FFJ3", "FFJ9");
    let (line, col, reason) = parse_err(&format!("{bad_joint}\n{}\n", row(0, 0.0)));
    assert_eq!((line, col), (1, 7));
    assert!(reason.contains("unknown joint `FFJ9`"), "{reason}");

    let (line, _, reason) = parse_err(&format!("{}\n{}\n0,0.02,0.1,1,2\n", header(), row(0, 0.0)));
    assert_eq!(line, 3);
    assert!(
        reason.contains("wrong column count") && reason.contains("27") && reason.contains("5"),
        "{reason}"
    );

    let nan_row = row(0, 0.1).replacen("0.1,0.1", "0.1,NaN", 1);
    let (line, col, reason) = parse_err(&format!("{}\n{}\n{nan_row}\n", header(), row(0, 0.0)));
    assert_eq!(line, 3);
    assert!(col >= 4, "column {col}");
    assert!(reason.contains("not a finite number"), "{reason}");

    let (line, _, reason) = parse_err(&format!("{}\n{}\n{}\n", header(), row(0, 0.2), row(0, 0.1)));
    assert_eq!(line, 3);
    assert!(reason.contains("does not increase"), "{reason}");

    let missing = header().replace(",THJ1", "");
    let (_, _, reason) = parse_err(&format!("{missing}\n"));
    assert!(reason.contains("lacks joint `THJ1`"), "{reason}");

    // Through the CLI the message carries file:line:col.
    let dir = scratch_dir("csv-err");
    let f = dir.join("broken.csv");
    std::fs::write(&f, format!("{}\n{}\n0,0.02\n", header(), row(0, 0.0))).unwrap();
    let e = run(&["demos", "import", f.to_str().unwrap()]).unwrap_err().to_string();
    assert!(e.contains(&format!("{}:3:1", f.display())), "{e}");
}
