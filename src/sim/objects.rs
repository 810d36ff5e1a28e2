//! The markers on the jar, read from the vision crate's `config/objects.yaml` (objects, each
//! with markers: `id`, `length_m`, `object_from_marker {translation_m, rpy_deg}`), so the
//! simulation glues the markers exactly where the vision node expects them.
//!
//! Frames as that file defines them: `jar` at the centre of the jar's base (z up the axis),
//! `lid` at the centre of the lid's underside; marker frames at the centre of the black
//! square, x right, y up as printed, z out of the face.

use super::error::SimError;
use super::scenario::{MarkerSpec, PoseSpec};
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
struct File {
    dictionary: String,
    objects: Vec<Object>,
}

#[derive(Deserialize)]
struct Object {
    name: String,
    #[serde(default)]
    markers: Vec<Marker>,
}

#[derive(Deserialize)]
struct Marker {
    id: u32,
    length_m: f64,
    object_from_marker: Transform,
}

#[derive(Deserialize)]
struct Transform {
    translation_m: [f64; 3],
    #[serde(default)]
    rpy_deg: [f64; 3],
}

fn read(path: &Path) -> Result<File, SimError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
    let f: File = serde_yaml::from_str(&text).map_err(|e| SimError::from_yaml(path, &e))?;
    if f.dictionary != "4x4_50" {
        return Err(SimError::invalid(
            path,
            "dictionary",
            format!("the simulation renders 4x4_50 markers, not `{}`", f.dictionary),
        ));
    }
    Ok(f)
}

/// Reads the `jar` and `lid` markers of an objects file.
pub fn load_jar_markers(path: &Path) -> Result<Vec<MarkerSpec>, SimError> {
    let f = read(path)?;
    let mut out = Vec::new();
    for (name, on) in [("jar", "body"), ("lid", "lid")] {
        let obj = f
            .objects
            .iter()
            .find(|o| o.name == name)
            .ok_or_else(|| SimError::invalid(path, "objects", format!("no object named `{name}`")))?;
        out.extend(markers_of(path, obj, on)?);
    }
    Ok(out)
}

/// Reads a marker board (`config/boards/table.yaml`): an objects file with one object whose
/// frame is the world, so that each marker's `object_from_marker` is its pose in the world.
/// The markers come back `on` `board`.
pub fn load_board_markers(path: &Path) -> Result<Vec<MarkerSpec>, SimError> {
    let f = read(path)?;
    match f.objects.as_slice() {
        [one] => markers_of(path, one, "board"),
        other => Err(SimError::invalid(
            path,
            "objects",
            format!("a board has one object (the world), this file has {}", other.len()),
        )),
    }
}

/// The markers of `obj`, checked, marked as `on` that part.
fn markers_of(path: &Path, obj: &Object, on: &str) -> Result<Vec<MarkerSpec>, SimError> {
    let name = &obj.name;
    obj.markers
        .iter()
        .enumerate()
        .map(|(i, m)| {
            if m.id >= 50 || m.length_m.is_nan() || m.length_m <= 0.0 {
                return Err(SimError::invalid(
                    path,
                    &format!("objects[{name}].markers[{i}]"),
                    "expected id 0..49 and length_m > 0",
                ));
            }
            let r = m.object_from_marker.rpy_deg.map(f64::to_radians);
            Ok(MarkerSpec {
                id: m.id,
                size_m: m.length_m,
                on: on.to_string(),
                pose: PoseSpec { xyz_m: m.object_from_marker.translation_m, rpy_rad: r },
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_shipped_objects_file() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/objects.yaml");
        let m = load_jar_markers(&p).unwrap();
        assert!(m.iter().any(|m| m.on == "lid") && m.iter().any(|m| m.on == "body"));
    }

    #[test]
    fn reads_the_shipped_board_and_refuses_a_jar_file_as_one() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let b = load_board_markers(&root.join("config/boards/table.yaml")).unwrap();
        assert_eq!(b.iter().map(|m| m.id).collect::<Vec<_>>(), [10, 11, 12, 13]);
        assert!(b.iter().all(|m| m.on == "board" && m.pose.xyz_m[2] > 0.0));
        let e = load_board_markers(&root.join("config/objects.yaml")).unwrap_err().to_string();
        assert!(e.contains("objects.yaml") && e.contains("one object"), "{e}");
    }
}
