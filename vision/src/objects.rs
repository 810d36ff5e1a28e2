//! Object models from `config/objects.yaml`: which markers sit where on which object.
//!
//! Frames: each object has its own frame (documented in the YAML, e.g. the jar body's origin at
//! the centre of its base, z up along the jar's axis). A marker frame has its origin at the
//! marker centre, x to the right and y up as the marker is printed, z out of the printed face
//! (towards a viewer); OpenCV's corner order is then (-L/2, L/2), (L/2, L/2), (L/2, -L/2),
//! (-L/2, -L/2) in marker x/y. `object_from_marker` maps marker coordinates to object
//! coordinates. Units: metres and degrees in the file, metres and radians in the types.

use crate::dictionary::DictionaryName;
use crate::error::VisionError;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A rigid transform as written in the YAML: translation (m) and fixed-axis roll-pitch-yaw
/// (degrees, URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformSpec {
    pub translation_m: [f64; 3],
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

impl TransformSpec {
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let [r, p, y] = self.rpy_deg.map(f64::to_radians);
        Isometry3::from_parts(
            Translation3::new(self.translation_m[0], self.translation_m[1], self.translation_m[2]),
            UnitQuaternion::from_euler_angles(r, p, y),
        )
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkerSpec {
    id: i32,
    length_m: f64,
    object_from_marker: TransformSpec,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectSpec {
    name: String,
    #[serde(default)]
    description: String,
    markers: Vec<MarkerSpec>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectsFile {
    dictionary: DictionaryName,
    objects: Vec<ObjectSpec>,
}

/// One marker mounted on an object.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerMount {
    pub id: i32,
    /// Side length of the black square (outer border), metres.
    pub length_m: f64,
    pub object_from_marker: Isometry3<f64>,
}

/// A rigid object carrying one or more markers.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectModel {
    pub name: String,
    pub description: String,
    pub markers: Vec<MarkerMount>,
}

/// All tracked objects, with a marker-id index.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSet {
    pub dictionary: DictionaryName,
    pub objects: Vec<ObjectModel>,
    by_id: HashMap<i32, (usize, usize)>,
}

impl ObjectSet {
    /// Build and validate (ids unique and inside the dictionary, lengths > 0).
    pub fn new(dictionary: DictionaryName, objects: Vec<ObjectModel>) -> Result<Self, String> {
        let mut by_id = HashMap::new();
        let mut names = std::collections::HashSet::new();
        for (oi, o) in objects.iter().enumerate() {
            if o.name.is_empty() || !names.insert(o.name.clone()) {
                return Err(format!("object {oi}: name `{}` empty or repeated", o.name));
            }
            if o.markers.is_empty() {
                return Err(format!("object `{}`: has no markers", o.name));
            }
            for (mi, m) in o.markers.iter().enumerate() {
                dictionary.check_id(m.id).map_err(|e| format!("object `{}`, marker {mi}: {e}", o.name))?;
                if !(m.length_m > 0.0 && m.length_m < 10.0) {
                    return Err(format!(
                        "object `{}`, marker id {}: length_m must be in (0, 10) m, got {}",
                        o.name, m.id, m.length_m
                    ));
                }
                if let Some((prev, _)) = by_id.insert(m.id, (oi, mi)) {
                    return Err(format!(
                        "marker id {} is used twice (objects `{}` and `{}`)",
                        m.id, objects[prev].name, o.name
                    ));
                }
            }
        }
        Ok(ObjectSet { dictionary, objects, by_id })
    }

    /// Load `config/objects.yaml`-style files.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, VisionError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|source| VisionError::Io { path: path.to_path_buf(), cause: source })?;
        Self::from_yaml(&text, path)
    }

    pub fn from_yaml(text: &str, path: &Path) -> Result<Self, VisionError> {
        let file: ObjectsFile = serde_yaml::from_str(text).map_err(|e| VisionError::yaml(path, e))?;
        let objects = file
            .objects
            .into_iter()
            .map(|o| ObjectModel {
                name: o.name,
                description: o.description,
                markers: o
                    .markers
                    .into_iter()
                    .map(|m| MarkerMount {
                        id: m.id,
                        length_m: m.length_m,
                        object_from_marker: m.object_from_marker.to_isometry(),
                    })
                    .collect(),
            })
            .collect();
        ObjectSet::new(file.dictionary, objects)
            .map_err(|why| VisionError::Config { path: PathBuf::from(path), why })
    }

    /// The object and mount of a marker id, if any object carries it.
    pub fn mount(&self, id: i32) -> Option<(&ObjectModel, &MarkerMount)> {
        self.by_id.get(&id).map(|&(o, m)| (&self.objects[o], &self.objects[o].markers[m]))
    }

    pub fn object(&self, name: &str) -> Option<&ObjectModel> {
        self.objects.iter().find(|o| o.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    /// The repository's copy of a shipped file (tests run in `vision/`).
    fn repo_path(rel: impl AsRef<std::path::Path>) -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
    }
    use nalgebra::{Point3, Vector3};

    #[test]
    fn shipped_objects_load_and_markers_face_outwards() {
        let set = ObjectSet::load(repo_path("config/objects.yaml")).unwrap();
        let jar = set.object("jar").expect("jar");
        let lid = set.object("lid").expect("lid");
        assert!(jar.markers.len() >= 2);
        for m in &jar.markers {
            // Body markers sit on the side wall and look away from the jar axis.
            let c = m.object_from_marker * Point3::origin();
            let n = m.object_from_marker * Vector3::z();
            let radial = Vector3::new(c.x, c.y, 0.0).normalize();
            assert!(n.dot(&radial) > 0.99, "marker {} normal {n:?}", m.id);
            // Marker "up" is the jar's up, so printed markers read upright.
            assert!((m.object_from_marker * Vector3::y()).z > 0.99);
        }
        for m in &lid.markers {
            assert!((m.object_from_marker * Vector3::z()).z > 0.99, "lid marker faces up");
        }
        assert_eq!(set.mount(jar.markers[0].id).unwrap().0.name, "jar");
    }

    #[test]
    fn bad_files_name_the_problem() {
        let p = Path::new("objects.yaml");
        let e = ObjectSet::from_yaml("dictionary: 4x4_50\nobjects:\n  - name: a\n    markers:\n      - {id: 3, length_m: 0.04, object_from_marker: {translation_m: [0,0,0]}}\n  - name: b\n    markers:\n      - {id: 3, length_m: 0.04, object_from_marker: {translation_m: [0,0,0]}}\n", p).unwrap_err().to_string();
        assert!(e.contains("used twice"), "{e}");
        let e = ObjectSet::from_yaml("dictionary: 4x4_50\nobjects:\n  - name: a\n    markers:\n      - {id: 77, length_m: 0.04, object_from_marker: {translation_m: [0,0,0]}}\n", p).unwrap_err().to_string();
        assert!(e.contains("77"), "{e}");
        let e = ObjectSet::from_yaml(
            "dictionary: 4x4_50\nobjects:\n  - name: a\n    markers:\n      - {id: 1, lenght_m: 0.04}\n",
            p,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("line") && e.contains("lenght_m"), "{e}");
        let e = ObjectSet::from_yaml("dictionary: 9x9_1\nobjects: []\n", p).unwrap_err().to_string();
        assert!(e.contains("9x9_1"), "{e}");
    }
}
