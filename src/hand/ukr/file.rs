//! The `.ukr` file of a trained manifold.
//!
//! Files (`.ukr`): the magic line `AMBIDEX-UKR\n`, a little-endian u32 format version, a u64
//! payload length, a u64 FNV-1a checksum of the payload, then the payload (postcard).
//! The header lets a reader refuse a foreign, newer or damaged file with the reason; the
//! payload is checked for consistent sizes and finite values before use.

use std::path::Path;

use super::manifold::UkrManifold;
use crate::hand::error::HandError;

impl UkrManifold {
    /// Writes the manifold file (see the module docs).
    pub fn save(&self, path: &Path) -> Result<(), HandError> {
        let payload = postcard::to_stdvec(self).map_err(|e| HandError::Manifold {
            path: path.to_path_buf(),
            reason: format!("cannot encode: {e}"),
        })?;
        let mut bytes = Vec::with_capacity(payload.len() + 32);
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&fnv1a(&payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|source| HandError::Io { path: dir.to_path_buf(), source })?;
        }
        std::fs::write(path, bytes).map_err(|source| HandError::Io { path: path.to_path_buf(), source })
    }

    /// Reads a manifold file, checking magic, version, length, checksum and consistency.
    pub fn load(path: &Path) -> Result<Self, HandError> {
        let bytes =
            std::fs::read(path).map_err(|source| HandError::Io { path: path.to_path_buf(), source })?;
        Self::from_bytes(&bytes, path)
    }

    /// Decodes the bytes of a manifold file (`path` names it in errors).
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, HandError> {
        let bad = |reason: String| HandError::Manifold { path: path.to_path_buf(), reason };
        let h = MAGIC.len();
        if bytes.len() < h || &bytes[..h] != MAGIC {
            return Err(bad("it does not start with `AMBIDEX-UKR` (not a manifold file)".into()));
        }
        if bytes.len() < h + 20 {
            return Err(bad("the header is truncated".into()));
        }
        let version = u32::from_le_bytes(bytes[h..h + 4].try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(bad(format!("format version {version}; this build reads version {FORMAT_VERSION}")));
        }
        let len = u64::from_le_bytes(bytes[h + 4..h + 12].try_into().expect("8 bytes")) as usize;
        let sum = u64::from_le_bytes(bytes[h + 12..h + 20].try_into().expect("8 bytes"));
        let payload = &bytes[h + 20..];
        if payload.len() != len {
            return Err(bad(format!(
                "payload of {} bytes where the header says {len} (truncated or padded)",
                payload.len()
            )));
        }
        if fnv1a(payload) != sum {
            return Err(bad("checksum mismatch: the file is damaged".into()));
        }
        let mut m: Self = postcard::from_bytes(payload).map_err(|e| bad(format!("cannot decode: {e}")))?;
        let n = m.latents.len();
        if m.dim == 0 || m.joint_names.len() != m.dim || m.y.len() != n * m.dim {
            return Err(bad(format!(
                "inconsistent sizes: {n} latents, dimension {}, {} values",
                m.dim,
                m.y.len()
            )));
        }
        if m.weights.len() != n || m.weights.iter().any(|w| !w.is_finite() || *w <= 0.0) {
            return Err(bad("the posture weights are missing, negative or not finite".into()));
        }
        if m.point_seq.len() != n || m.point_radius_m.len() != n || n == 0 {
            return Err(bad("inconsistent per-posture tables".into()));
        }
        if !(m.h_t_rad > 0.0 && m.h_r_m > 0.0)
            || m.latents
                .iter()
                .flatten()
                .chain(&m.y)
                .chain(m.radius_table.iter().flatten())
                .any(|v| !v.is_finite())
        {
            return Err(bad("non-finite values or non-positive bandwidths".into()));
        }
        m.build_cache();
        Ok(m)
    }
}

const MAGIC: &[u8] = b"AMBIDEX-UKR\n";
/// Version of the `.ukr` format this build writes and reads.
pub const FORMAT_VERSION: u32 = 2;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ *b as u64).wrapping_mul(0x0100_0000_01b3))
}
