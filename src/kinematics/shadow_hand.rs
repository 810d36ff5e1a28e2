//! The Shadow Dexterous Hand's joints as every part of ambidex names them: the canonical order
//! of its 24 joints and the J1/J2 tendon coupling. The hand's core (`crate::hand::posture`)
//! and the simulated hand (`crate::sim::hand`) both use these.
//!
//! Canonical order: WRJ2, WRJ1, FFJ4..FFJ1, MFJ4..MFJ1, RFJ4..RFJ1, LFJ5..LFJ1, THJ5..THJ1
//! (radians), whatever order a URDF lists them in. Coupling: J1 and J2 of FF, MF, RF and LF are
//! pulled by one tendon pair ("J0" = J1 + J2) with J1 <= J2; a posture with J1 > J2 is
//! redistributed to J1 = J2 = (J1 + J2) / 2, which keeps J0.

/// Number of joints of the Shadow hand.
pub const N_JOINTS: usize = 24;

/// Joint names in the canonical order, without the `rh_`/`lh_` prefix.
pub const JOINT_NAMES: [&str; N_JOINTS] = [
    "WRJ2", "WRJ1", "FFJ4", "FFJ3", "FFJ2", "FFJ1", "MFJ4", "MFJ3", "MFJ2", "MFJ1", "RFJ4", "RFJ3", "RFJ2",
    "RFJ1", "LFJ5", "LFJ4", "LFJ3", "LFJ2", "LFJ1", "THJ5", "THJ4", "THJ3", "THJ2", "THJ1",
];

/// Canonical indices of the coupled (J2, J1) pairs.
pub const COUPLED: [(usize, usize); 4] = [(4, 5), (8, 9), (12, 13), (17, 18)];

/// Canonical index of a joint name (`FFJ3`, or prefixed `rh_FFJ3`).
pub fn joint_index(name: &str) -> Option<usize> {
    JOINT_NAMES.iter().position(|n| *n == name || name.strip_suffix(n).is_some_and(|p| p.ends_with('_')))
}

/// A canonical 24-vector from named joint positions (names with or without a side prefix, rad):
/// joints not named, or not finite, are 0; names that are no Shadow hand joint are ignored.
pub fn canonical_from_named<'a>(joints: impl IntoIterator<Item = (&'a str, f64)>) -> [f64; N_JOINTS] {
    let mut q = [0.0; N_JOINTS];
    for (n, v) in joints {
        if let (Some(i), true) = (joint_index(n), v.is_finite()) {
            q[i] = v;
        }
    }
    q
}

/// Applies the J1 <= J2 coupling to a canonical 24-vector, in place.
pub fn couple(q_rad: &mut [f64]) {
    for (j2, j1) in COUPLED {
        if q_rad[j1] > q_rad[j2] {
            let m = 0.5 * (q_rad[j1] + q_rad[j2]);
            q_rad[j1] = m;
            q_rad[j2] = m;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupling_keeps_j0_and_names_resolve() {
        let mut q = [0.0; N_JOINTS];
        q[5] = 1.0; // FFJ1 > FFJ2
        couple(&mut q);
        assert_eq!((q[4], q[5]), (0.5, 0.5));
        assert_eq!(joint_index("rh_FFJ3"), Some(3));
        assert_eq!(joint_index("THJ1"), Some(23));
        assert_eq!(joint_index("XXJ1"), None);
    }
}
