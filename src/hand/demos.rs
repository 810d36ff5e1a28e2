//! Cap-turning demonstrations: sequences of 24-joint hand postures, synthesised by fingertip
//! IK on the hand model ([`synthesize`]) or read from recordings ([`load`]), in one CSV
//! format (documented in `docs/hand.md`):
//!
//! ```text
//! # optional comment lines
//! seq,radius_m,t,WRJ2,WRJ1,FFJ4,...,THJ1
//! 0,0.015,0.000,0.0,0.1,...
//! ```
//! One posture per row; `seq` an integer id (rows of a sequence are consecutive), `radius_m`
//! the cap radius (m, constant within a sequence), `t` the time since the sequence's start
//! (s, increasing), then the 24 joint angles (rad) named by the header, in any order.
//!
//! The synthetic lid is a disc facing the palm (its axis along the palm normal, -y) at
//! [`LidGeometry::centre_palm_m`]; thumb, index and middle fingertips sit on its rim and,
//! over one cycle, turn it (the three contacts rotate together about the lid axis), open
//! (move off the rim, radially out and back towards the palm), move back with the fingers
//! open, and close on the rim again where the cycle started.

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::error::HandError;
use super::model::{Finger, FingertipIk, HandModel};
use super::posture::{joint_index, HandPosture, JOINT_NAMES, N_JOINTS};

/// One demonstration: a cycle of postures at one cap radius.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSequence {
    pub seq: u32,
    pub radius_m: f64,
    /// Time of each posture since the start of the sequence (s).
    pub t_s: Vec<f64>,
    pub postures: Vec<HandPosture>,
}

/// A set of demonstrations.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DemoSet {
    pub sequences: Vec<DemoSequence>,
}

impl DemoSet {
    /// Total number of postures.
    pub fn len(&self) -> usize {
        self.sequences.iter().map(|s| s.postures.len()).sum()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The distinct radii, sorted (m).
    pub fn radii_m(&self) -> Vec<f64> {
        let mut r: Vec<f64> = self.sequences.iter().map(|s| s.radius_m).collect();
        r.sort_by(f64::total_cmp);
        r.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        r
    }
}

/// Where the lid is and how the fingers hold it (palm frame, m / rad).
#[derive(Debug, Clone, PartialEq)]
pub struct LidGeometry {
    /// Centre of the rim circle; the lid's axis is the palm normal (-y).
    pub centre_palm_m: Vector3<f64>,
    /// Rim angle of the thumb, index and middle contacts in the lid plane, measured from the
    /// palm x axis towards z (the fingers' direction).
    pub contact_angles_rad: [f64; 3],
    /// Lid rotation over the turning phase.
    pub turn_rad: f64,
    /// How far the fingertips move radially off the rim when opening (m).
    pub open_m: f64,
    /// How far they move back towards the palm when opening (m).
    pub lift_m: f64,
}

impl Default for LidGeometry {
    fn default() -> Self {
        Self {
            centre_palm_m: Vector3::new(0.021, -0.061, 0.119),
            contact_angles_rad: [-60f64.to_radians(), 71f64.to_radians(), 111f64.to_radians()],
            turn_rad: 50f64.to_radians(),
            open_m: 0.012,
            lift_m: 0.008,
        }
    }
}

/// How one demonstration differs from the nominal cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleVariation {
    pub centre_offset_m: Vector3<f64>,
    /// Scale of the turning angle, of the opening and of the lift.
    pub turn_scale: f64,
    pub open_scale: f64,
    pub lift_scale: f64,
    /// Phase at the first posture (fraction of a cycle).
    pub start_phase: f64,
    /// Time warp: phase(s) = s + warp / 2 pi * sin(2 pi s + warp_phase), 0 <= warp < 1.
    pub warp: f64,
    pub warp_phase_rad: f64,
    /// Standard deviation of the fingertip jitter (m) and of the joint noise (rad).
    pub tip_noise_m: f64,
    pub joint_noise_rad: f64,
}

impl CycleVariation {
    /// No variation: the synthesised truth.
    pub fn nominal() -> Self {
        Self {
            centre_offset_m: Vector3::zeros(),
            turn_scale: 1.0,
            open_scale: 1.0,
            lift_scale: 1.0,
            start_phase: 0.0,
            warp: 0.0,
            warp_phase_rad: 0.0,
            tip_noise_m: 0.0,
            joint_noise_rad: 0.0,
        }
    }

    /// A natural variation, drawn from `rng`.
    pub fn sample(rng: &mut ChaCha8Rng) -> Self {
        Self {
            centre_offset_m: Vector3::new(gauss(rng) * 0.001, gauss(rng) * 0.001, gauss(rng) * 0.001),
            turn_scale: rng.gen_range(0.85..1.15),
            open_scale: rng.gen_range(0.8..1.2),
            lift_scale: rng.gen_range(0.8..1.2),
            start_phase: rng.gen_range(-0.02..0.02),
            warp: rng.gen_range(0.1..0.35),
            warp_phase_rad: rng.gen_range(0.0..TAU),
            tip_noise_m: 0.0004,
            joint_noise_rad: 0.3f64.to_radians(),
        }
    }

    /// The cycle phase (fraction in [0, 1)) of normalised sequence time `s` in [0, 1).
    pub fn phase(&self, s: f64) -> f64 {
        (s + self.start_phase + self.warp / TAU * (TAU * s + self.warp_phase_rad).sin()).rem_euclid(1.0)
    }
}

/// A standard normal draw (Box-Muller).
fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.gen_range(f64::EPSILON..1.0);
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

fn ease(u: f64) -> f64 {
    0.5 - 0.5 * (PI * u.clamp(0.0, 1.0)).cos()
}

/// End of the turning phase, of the opening, start of the closing (fractions of a cycle).
const TURN_END: f64 = 0.45;
const OPEN_END: f64 = 0.6;
const CLOSE_START: f64 = 0.85;

/// Lid angle offset (fraction of the turn, +1/2 .. -1/2) and opening (0..1) at `phase`.
pub fn cycle_profile(phase: f64) -> (f64, f64) {
    let p = phase.rem_euclid(1.0);
    let turn = if p < TURN_END {
        0.5 - ease(p / TURN_END)
    } else if p < OPEN_END {
        -0.5
    } else {
        -0.5 + ease((p - OPEN_END) / (1.0 - OPEN_END))
    };
    let open = if p < TURN_END {
        0.0
    } else if p < OPEN_END {
        ease((p - TURN_END) / (OPEN_END - TURN_END))
    } else if p < CLOSE_START {
        1.0
    } else {
        1.0 - ease((p - CLOSE_START) / (1.0 - CLOSE_START))
    };
    (turn, open)
}

/// Fingertip targets of thumb, index and middle (palm frame, m) at `phase`.
pub fn fingertip_targets_m(
    lid: &LidGeometry,
    radius_m: f64,
    phase: f64,
    var: &CycleVariation,
) -> [Vector3<f64>; 3] {
    let (turn, open) = cycle_profile(phase);
    let c = lid.centre_palm_m + var.centre_offset_m;
    let rot = turn * lid.turn_rad * var.turn_scale;
    let r = radius_m + open * lid.open_m * var.open_scale;
    let lift = open * lid.lift_m * var.lift_scale;
    lid.contact_angles_rad.map(|a0| {
        let a = a0 + rot;
        c + Vector3::new(r * a.cos(), lift, r * a.sin())
    })
}

/// The posture the IK starts the first frame from: fingers half curled, thumb opposed.
pub fn seed_posture() -> HandPosture {
    let mut p = HandPosture::ZERO;
    for (n, v) in [
        ("FFJ3", 0.7),
        ("FFJ2", 0.6),
        ("FFJ1", 0.6),
        ("MFJ3", 0.7),
        ("MFJ2", 0.6),
        ("MFJ1", 0.6),
        ("THJ5", 0.5),
        ("THJ4", 1.0),
        ("THJ1", 0.4),
    ] {
        p.set(n, v);
    }
    p
}

/// Synthesises one posture: thumb/index/middle by IK onto their targets, ring and little
/// curled with the middle finger, the wrist turning slightly with the lid.
#[allow(clippy::too_many_arguments)]
pub fn synth_posture(
    model: &HandModel,
    ik: &mut FingertipIk,
    lid: &LidGeometry,
    radius_m: f64,
    phase: f64,
    var: &CycleVariation,
    start: &HandPosture,
    rng: Option<&mut ChaCha8Rng>,
) -> Result<HandPosture, HandError> {
    let mut targets = fingertip_targets_m(lid, radius_m, phase, var);
    let mut rng = rng;
    if let Some(rng) = rng.as_deref_mut() {
        for t in targets.iter_mut() {
            *t += Vector3::new(gauss(rng), gauss(rng), gauss(rng)) * var.tip_noise_m;
        }
    }
    let mut p = *start;
    for (finger, target) in [Finger::Thumb, Finger::Index, Finger::Middle].into_iter().zip(&targets) {
        let err_m = ik.solve(finger, target, &mut p)?;
        if err_m > 0.004 {
            return Err(HandError::Invalid(format!(
                "fingertip IK of the {} misses its rim target by {:.1} mm (radius {:.1} cm, phase {:.2}): \
                 the lid geometry is out of reach",
                finger.name(),
                err_m * 1e3,
                radius_m * 100.0,
                phase
            )));
        }
    }
    let (_, open) = cycle_profile(phase);
    let mf3 = p.get("MFJ3").unwrap_or(0.0);
    let mf2 = p.get("MFJ2").unwrap_or(0.0);
    for (n, v) in [
        // Ring and little stay nearly straight, above the lid: a curled ring finger would
        // touch the rim and brake the lid the other three turn.
        ("RFJ4", -0.05),
        ("RFJ3", 0.1 + 0.1 * mf3),
        ("RFJ2", 0.1 + 0.1 * mf2),
        ("RFJ1", 0.1 + 0.1 * mf2),
        ("LFJ5", 0.1 * open),
        ("LFJ4", -0.1),
        ("LFJ3", 0.1 + 0.1 * mf3),
        ("LFJ2", 0.1 + 0.1 * mf2),
        ("LFJ1", 0.1 + 0.1 * mf2),
        // The wrist stays still: the fingertip targets are in the palm frame, and a moving
        // palm would carry them off the rim of a lid that is fixed to the world.
        ("WRJ2", 0.0),
        ("WRJ1", 0.0),
    ] {
        p.set(n, v);
    }
    if let Some(rng) = rng {
        for q in p.q_rad.iter_mut() {
            *q += gauss(rng) * var.joint_noise_rad;
        }
    }
    Ok(p.clamped(&model.limits))
}

/// How to synthesise a demonstration set.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthConfig {
    pub radii_m: Vec<f64>,
    pub sequences_per_radius: usize,
    /// Postures per sequence: drawn uniformly from this range (inclusive).
    pub min_postures: usize,
    pub max_postures: usize,
    /// Time between postures (s).
    pub sample_period_s: f64,
    pub lid: LidGeometry,
    pub seed: u64,
}

impl Default for SynthConfig {
    fn default() -> Self {
        Self {
            radii_m: vec![0.015, 0.020, 0.025, 0.030, 0.035],
            sequences_per_radius: 5,
            min_postures: 30,
            max_postures: 45,
            sample_period_s: 0.1,
            lid: LidGeometry::default(),
            seed: 0,
        }
    }
}

/// Synthesises cap-turning demonstrations (deterministic for `cfg.seed`).
pub fn synthesize(model: &HandModel, cfg: &SynthConfig) -> Result<DemoSet, HandError> {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut ik = model.fingertip_ik(&seed_posture());
    let mut sequences = Vec::new();
    for &radius_m in &cfg.radii_m {
        for _ in 0..cfg.sequences_per_radius {
            // A variation the hand cannot perform (a fingertip target out of reach) is drawn
            // again, as a demonstrator would simply repeat the motion; at most 20 times.
            let mut attempt = 0;
            let (t_s, postures) = loop {
                let n = rng.gen_range(cfg.min_postures..=cfg.max_postures);
                let var = CycleVariation::sample(&mut rng);
                match synth_sequence(model, &mut ik, cfg, radius_m, n, &var, &mut rng) {
                    Ok(seq) => break seq,
                    Err(e) if attempt >= 20 => return Err(e),
                    Err(_) => attempt += 1,
                }
            };
            sequences.push(DemoSequence { seq: sequences.len() as u32, radius_m, t_s, postures });
        }
    }
    Ok(DemoSet { sequences })
}

/// One sequence of `n` postures of variation `var`: (times, postures).
fn synth_sequence(
    model: &HandModel,
    ik: &mut FingertipIk,
    cfg: &SynthConfig,
    radius_m: f64,
    n: usize,
    var: &CycleVariation,
    rng: &mut ChaCha8Rng,
) -> Result<(Vec<f64>, Vec<HandPosture>), HandError> {
    // Settle the IK at the first phase from the seed posture, then follow the cycle.
    let mut prev = synth_posture(model, ik, &cfg.lid, radius_m, var.phase(0.0), var, &seed_posture(), None)?;
    let mut postures = Vec::with_capacity(n);
    let mut t_s = Vec::with_capacity(n);
    for k in 0..n {
        let phase = var.phase(k as f64 / n as f64);
        let p = synth_posture(model, ik, &cfg.lid, radius_m, phase, var, &prev, Some(&mut *rng))?;
        // Continue the IK from the noise-free solution of this frame.
        prev = synth_posture(model, ik, &cfg.lid, radius_m, phase, var, &prev, None)?;
        postures.push(p);
        t_s.push(k as f64 * cfg.sample_period_s);
    }
    Ok((t_s, postures))
}

/// The synthesised truth: the noise-free, unwarped cycle at `radius_m`, at phases `k / n`.
pub fn nominal_cycle(
    model: &HandModel,
    lid: &LidGeometry,
    radius_m: f64,
    n: usize,
) -> Result<Vec<HandPosture>, HandError> {
    let mut ik = model.fingertip_ik(&seed_posture());
    let var = CycleVariation::nominal();
    let mut prev = synth_posture(model, &mut ik, lid, radius_m, 0.0, &var, &seed_posture(), None)?;
    // Two passes so that the first frame starts from the cycle's own end.
    let mut out = Vec::with_capacity(n);
    for pass in 0..2 {
        for k in 0..n {
            prev = synth_posture(model, &mut ik, lid, radius_m, k as f64 / n as f64, &var, &prev, None)?;
            if pass == 1 {
                out.push(prev);
            }
        }
    }
    Ok(out)
}

/// File name `demos synth` writes into its output directory.
pub const DEMOS_FILE: &str = "cap_turn_demos.csv";

/// Writes a demonstration set as CSV (see the module docs).
pub fn write_csv(set: &DemoSet, path: &Path) -> Result<(), HandError> {
    use std::fmt::Write;
    let mut s = String::new();
    s.push_str(
        "# ambidex cap-turning demonstrations: one posture per row, joint angles in rad (docs/hand.md)\n",
    );
    s.push_str("seq,radius_m,t");
    for n in JOINT_NAMES {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for seq in &set.sequences {
        for (t, p) in seq.t_s.iter().zip(&seq.postures) {
            let _ = write!(s, "{},{},{:.3}", seq.seq, seq.radius_m, t);
            for q in p.q_rad {
                let _ = write!(s, ",{q:.6}");
            }
            s.push('\n');
        }
    }
    std::fs::write(path, s).map_err(|source| HandError::Io { path: path.to_path_buf(), source })
}

fn parse_err(path: &Path, line: usize, column: usize, reason: String) -> HandError {
    HandError::Parse { path: path.to_path_buf(), line, column, reason }
}

/// Parses demonstration CSV text (`path` names it in errors).
pub fn parse_csv(text: &str, path: &Path) -> Result<DemoSet, HandError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let (header_line, header) = loop {
        match lines.next() {
            None => {
                return Err(parse_err(
                    path,
                    1,
                    1,
                    "empty file: expected the header `seq,radius_m,t,<24 joint names>`".into(),
                ))
            }
            Some((_, l)) if l.trim().is_empty() || l.starts_with('#') => continue,
            Some(x) => break x,
        }
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    for (k, want) in ["seq", "radius_m", "t"].iter().enumerate() {
        if cols.get(k) != Some(want) {
            return Err(parse_err(
                path,
                header_line,
                k + 1,
                format!(
                    "bad header: column {} must be `{want}`, found `{}` (expected `seq,radius_m,t,<24 joint names>`)",
                    k + 1,
                    cols.get(k).unwrap_or(&"")
                ),
            ));
        }
    }
    let mut joint_of_col = Vec::new();
    let mut seen = [false; N_JOINTS];
    for (k, name) in cols.iter().enumerate().skip(3) {
        let Some(j) = joint_index(name) else {
            return Err(parse_err(
                path,
                header_line,
                k + 1,
                format!(
                    "unknown joint `{name}` in the header (expected the Shadow hand's {})",
                    JOINT_NAMES.join(", ")
                ),
            ));
        };
        if seen[j] {
            return Err(parse_err(
                path,
                header_line,
                k + 1,
                format!("joint `{name}` appears twice in the header"),
            ));
        }
        seen[j] = true;
        joint_of_col.push(j);
    }
    if let Some(missing) = (0..N_JOINTS).find(|&j| !seen[j]) {
        return Err(parse_err(
            path,
            header_line,
            1,
            format!("the header lacks joint `{}` (all 24 joints are needed)", JOINT_NAMES[missing]),
        ));
    }
    let mut set = DemoSet::default();
    for (line, l) in lines {
        if l.trim().is_empty() || l.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        if fields.len() != cols.len() {
            return Err(parse_err(
                path,
                line,
                1,
                format!(
                    "wrong column count: expected {} fields as in the header, found {}",
                    cols.len(),
                    fields.len()
                ),
            ));
        }
        let num = |k: usize| -> Result<f64, HandError> {
            let v: f64 = fields[k].parse().map_err(|_| {
                parse_err(path, line, k + 1, format!("column `{}`: `{}` is not a number", cols[k], fields[k]))
            })?;
            if !v.is_finite() {
                return Err(parse_err(
                    path,
                    line,
                    k + 1,
                    format!("column `{}`: {v} is not a finite number", cols[k]),
                ));
            }
            Ok(v)
        };
        let seq: u32 = fields[0].parse().map_err(|_| {
            parse_err(path, line, 1, format!("column `seq`: `{}` is not a non-negative integer", fields[0]))
        })?;
        let radius_m = num(1)?;
        if radius_m <= 0.0 {
            return Err(parse_err(
                path,
                line,
                2,
                format!("column `radius_m`: {radius_m} is not a positive radius"),
            ));
        }
        let t = num(2)?;
        let mut p = HandPosture::ZERO;
        for (k, &j) in joint_of_col.iter().enumerate() {
            p.q_rad[j] = num(k + 3)?;
        }
        let start_new = set.sequences.last().is_none_or(|s| s.seq != seq);
        if start_new {
            if set.sequences.iter().any(|s| s.seq == seq) {
                return Err(parse_err(
                    path,
                    line,
                    1,
                    format!("sequence {seq} continues after other sequences (its rows must be consecutive)"),
                ));
            }
            set.sequences.push(DemoSequence { seq, radius_m, t_s: vec![], postures: vec![] });
        }
        let s = set.sequences.last_mut().expect("pushed above");
        if (s.radius_m - radius_m).abs() > 1e-12 {
            return Err(parse_err(
                path,
                line,
                2,
                format!("sequence {seq} changes its radius from {} to {radius_m}", s.radius_m),
            ));
        }
        if s.t_s.last().is_some_and(|&t0| t <= t0) {
            return Err(parse_err(
                path,
                line,
                3,
                format!("time {t} does not increase within sequence {seq}"),
            ));
        }
        s.t_s.push(t);
        s.postures.push(p);
    }
    if set.sequences.is_empty() {
        return Err(parse_err(path, header_line + 1, 1, "no postures after the header".into()));
    }
    Ok(set)
}

/// Reads one CSV file, or every `*.csv` in a directory (sorted by name; sequence ids must be
/// unique across files).
pub fn load(path: &Path) -> Result<DemoSet, HandError> {
    let files: Vec<PathBuf> = if path.is_dir() {
        let mut v: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|source| HandError::Io { path: path.to_path_buf(), source })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
            .collect();
        v.sort();
        if v.is_empty() {
            return Err(HandError::Invalid(format!("{}: no *.csv demonstration files", path.display())));
        }
        v
    } else {
        vec![path.to_path_buf()]
    };
    let mut all = DemoSet::default();
    for f in files {
        let text = std::fs::read_to_string(&f).map_err(|source| HandError::Io { path: f.clone(), source })?;
        let set = parse_csv(&text, &f)?;
        for s in set.sequences {
            if all.sequences.iter().any(|o| o.seq == s.seq) {
                return Err(HandError::Invalid(format!(
                    "{}: sequence id {} is used by an earlier file",
                    f.display(),
                    s.seq
                )));
            }
            all.sequences.push(s);
        }
    }
    Ok(all)
}
