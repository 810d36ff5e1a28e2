//! Predefined ArUco / AprilTag dictionaries by name (`4x4_50` ... `7x7_1000`, `aruco_original`,
//! `apriltag_16h5` ... `apriltag_36h11`), mapped onto OpenCV's `PREDEFINED_DICTIONARY_NAME`.

use crate::error::{CvContext, VisionError};
use opencv::aruco;
use opencv::core::Ptr;
use opencv::prelude::*;

/// A predefined dictionary, named as on the command line and in the config files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DictionaryName {
    name: &'static str,
    cv_id: i32,
    /// Number of markers in the dictionary (valid ids are `0..count`).
    count: i32,
}

/// (name, OpenCV enum value, marker count), in OpenCV's enum order.
const TABLE: &[(&str, i32, i32)] = &[
    ("4x4_50", 0, 50),
    ("4x4_100", 1, 100),
    ("4x4_250", 2, 250),
    ("4x4_1000", 3, 1000),
    ("5x5_50", 4, 50),
    ("5x5_100", 5, 100),
    ("5x5_250", 6, 250),
    ("5x5_1000", 7, 1000),
    ("6x6_50", 8, 50),
    ("6x6_100", 9, 100),
    ("6x6_250", 10, 250),
    ("6x6_1000", 11, 1000),
    ("7x7_50", 12, 50),
    ("7x7_100", 13, 100),
    ("7x7_250", 14, 250),
    ("7x7_1000", 15, 1000),
    ("aruco_original", 16, 1024),
    ("apriltag_16h5", 17, 30),
    ("apriltag_25h9", 18, 35),
    ("apriltag_36h10", 19, 2320),
    ("apriltag_36h11", 20, 587),
];

impl DictionaryName {
    /// Parse a dictionary name; case-insensitive, an optional `DICT_` prefix is accepted.
    pub fn parse(name: &str) -> Result<Self, VisionError> {
        let norm = name.trim().to_ascii_lowercase();
        let norm = norm.strip_prefix("dict_").unwrap_or(&norm);
        TABLE
            .iter()
            .find(|(n, _, _)| *n == norm)
            .map(|&(name, cv_id, count)| DictionaryName { name, cv_id, count })
            .ok_or_else(|| VisionError::UnknownDictionary {
                name: name.to_string(),
                expected: Self::all_names().join(", "),
            })
    }

    /// All accepted names.
    pub fn all_names() -> Vec<&'static str> {
        TABLE.iter().map(|(n, _, _)| *n).collect()
    }

    pub fn name(&self) -> &'static str {
        self.name
    }

    /// Number of markers; valid ids are `0..count()`.
    pub fn count(&self) -> i32 {
        self.count
    }

    /// Check that `id` exists in this dictionary.
    pub fn check_id(&self, id: i32) -> Result<(), VisionError> {
        if (0..self.count).contains(&id) {
            Ok(())
        } else {
            Err(VisionError::MarkerIdOutOfRange { dict: self.name.to_string(), id, count: self.count })
        }
    }

    /// The OpenCV dictionary object.
    pub fn load(&self) -> Result<Ptr<aruco::Dictionary>, VisionError> {
        aruco::get_predefined_dictionary_i32(self.cv_id).cv("getPredefinedDictionary")
    }

    /// Bits per side of the marker's code (4 for `4x4_*`, 6 for `apriltag_36h11`).
    pub fn marker_bits(&self) -> Result<i32, VisionError> {
        Ok(self.load()?.marker_size())
    }
}

impl std::fmt::Display for DictionaryName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

impl std::str::FromStr for DictionaryName {
    type Err = VisionError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse(s)
    }
}

impl serde::Serialize for DictionaryName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name)
    }
}

impl<'de> serde::Deserialize<'de> for DictionaryName {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        DictionaryName::parse(&s).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names_and_rejects_unknown() {
        assert_eq!(DictionaryName::parse("4x4_50").unwrap().count(), 50);
        assert_eq!(DictionaryName::parse("DICT_6X6_250").unwrap().name(), "6x6_250");
        assert_eq!(DictionaryName::parse("apriltag_36h11").unwrap().count(), 587);
        let err = DictionaryName::parse("4x4_51").unwrap_err().to_string();
        assert!(err.contains("4x4_51") && err.contains("6x6_250"), "{err}");
    }

    #[test]
    fn every_dictionary_loads_with_its_bit_size() {
        for name in DictionaryName::all_names() {
            let d = DictionaryName::parse(name).unwrap();
            let bits = d.marker_bits().unwrap();
            let expected: i32 = match name.as_bytes()[0] {
                b'4' => 4,
                b'5' => 5,
                b'6' => 6,
                b'7' => 7,
                _ if name == "aruco_original" => 5,
                _ if name.contains("16h5") => 4,
                _ if name.contains("25h9") => 5,
                _ => 6,
            };
            assert_eq!(bits, expected, "{name}");
            assert_eq!(d.load().unwrap().bytes_list().rows(), d.count(), "{name}");
        }
    }

    #[test]
    fn id_range_is_checked() {
        let d = DictionaryName::parse("4x4_50").unwrap();
        assert!(d.check_id(49).is_ok());
        assert!(d.check_id(50).is_err());
        assert!(d.check_id(-1).is_err());
    }
}
