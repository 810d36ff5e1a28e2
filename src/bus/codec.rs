//! The one wire encoding of ambidex: a small versioned envelope around a postcard body.
//!
//! ```text
//! offset  size  field
//! 0       2     magic  b"AX"
//! 2       1     envelope version (ENVELOPE_VERSION)
//! 3       4     type tag, little endian: FNV-1a 32 of the message's TYPE_NAME
//! 7       2     schema version of that type, little endian
//! 9       ..    postcard body
//! ```
//!
//! The tag makes every payload self-identifying, so `ambidex bus echo` can decode any sample
//! without knowing the topic, and a subscriber that receives a message of another type, a
//! foreign payload or a truncated one gets a [`CodecError`] instead of garbage or a panic.

use serde::{de::DeserializeOwned, Serialize};

/// First two bytes of every ambidex payload.
pub const MAGIC: [u8; 2] = *b"AX";
/// Version of the envelope layout itself.
pub const ENVELOPE_VERSION: u8 = 1;
/// Bytes before the postcard body.
pub const HEADER_LEN: usize = 9;

/// A type that travels on the bus.
///
/// `TYPE_NAME` is part of the wire format: renaming it is a breaking change. Bump
/// `SCHEMA_VERSION` whenever the serialised shape changes; receivers reject other versions.
pub trait Message: Serialize + DeserializeOwned + Send + Sync + 'static {
    const TYPE_NAME: &'static str;
    const SCHEMA_VERSION: u16 = 1;
}

/// Why a payload could not be decoded.
#[derive(Debug, thiserror::Error, Clone, PartialEq, Eq)]
pub enum CodecError {
    #[error("payload of {len} bytes is shorter than the {HEADER_LEN}-byte ambidex header")]
    TooShort { len: usize },
    #[error("not an ambidex payload (first bytes {first:02x?}, expected magic \"AX\")")]
    Foreign { first: Vec<u8> },
    #[error("envelope version {found} is not supported (this build reads version {ENVELOPE_VERSION})")]
    EnvelopeVersion { found: u8 },
    #[error("expected a `{expected}` message but the payload holds {found}")]
    WrongType { expected: &'static str, found: String },
    #[error("`{type_name}` schema version {found} is not supported (this build reads version {expected})")]
    SchemaVersion { type_name: &'static str, expected: u16, found: u16 },
    #[error("corrupt `{type_name}` body: {reason}")]
    Corrupt { type_name: &'static str, reason: String },
    #[error("`{type_name}` body has {extra} trailing bytes")]
    Trailing { type_name: &'static str, extra: usize },
    #[error("bad fragment: {reason}")]
    Fragment { reason: String },
}

/// FNV-1a, 32 bit: a stable, dependency-free tag for a type name.
pub const fn type_tag(name: &str) -> u32 {
    let bytes = name.as_bytes();
    let mut hash: u32 = 0x811c_9dc5;
    let mut i = 0;
    while i < bytes.len() {
        hash ^= bytes[i] as u32;
        hash = hash.wrapping_mul(0x0100_0193);
        i += 1;
    }
    hash
}

/// The parsed header of a payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    pub tag: u32,
    pub schema_version: u16,
}

/// Reads and checks the envelope, returning the header and the body.
pub fn split(payload: &[u8]) -> Result<(Header, &[u8]), CodecError> {
    if payload.len() >= 2 && payload[..2] != MAGIC {
        return Err(CodecError::Foreign { first: payload[..payload.len().min(4)].to_vec() });
    }
    if payload.len() < HEADER_LEN {
        return Err(CodecError::TooShort { len: payload.len() });
    }
    if payload[2] != ENVELOPE_VERSION {
        return Err(CodecError::EnvelopeVersion { found: payload[2] });
    }
    let tag = u32::from_le_bytes([payload[3], payload[4], payload[5], payload[6]]);
    let schema_version = u16::from_le_bytes([payload[7], payload[8]]);
    Ok((Header { tag, schema_version }, &payload[HEADER_LEN..]))
}

/// Encodes `msg` into a fresh buffer.
pub fn encode<T: Message>(msg: &T) -> Vec<u8> {
    let mut out = Vec::with_capacity(64);
    encode_into(msg, &mut out);
    out
}

/// Encodes `msg`, appending to `out` (which is cleared first), reusing its allocation.
pub fn encode_into<T: Message>(msg: &T, out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(&MAGIC);
    out.push(ENVELOPE_VERSION);
    out.extend_from_slice(&type_tag(T::TYPE_NAME).to_le_bytes());
    out.extend_from_slice(&T::SCHEMA_VERSION.to_le_bytes());
    let body = std::mem::take(out);
    // postcard's std flavour appends to a Vec; serialising ambidex types cannot fail (no maps
    // with non-string keys, no unsupported serde features), so a failure is a programming error.
    *out = postcard::to_extend(msg, body).expect("ambidex messages are postcard-serialisable");
}

/// Names the type of a tag, for decoding errors; set once by whoever knows the types (the
/// registry installed by the layer above, `super::registry::install`).
static TYPE_NAMER: std::sync::OnceLock<fn(u32) -> Option<&'static str>> = std::sync::OnceLock::new();

/// Sets the function that names a type by its tag in decoding errors (the first call wins).
pub fn set_type_namer(name_of: fn(u32) -> Option<&'static str>) {
    let _ = TYPE_NAMER.set(name_of);
}

/// Decodes a payload that must hold a `T`.
pub fn decode<T: Message>(payload: &[u8]) -> Result<T, CodecError> {
    let (header, body) = split(payload)?;
    if header.tag != type_tag(T::TYPE_NAME) {
        let found = TYPE_NAMER
            .get()
            .and_then(|name_of| name_of(header.tag))
            .map(|n| format!("`{n}`"))
            .unwrap_or_else(|| format!("an unknown type (tag {:#010x})", header.tag));
        return Err(CodecError::WrongType { expected: T::TYPE_NAME, found });
    }
    if header.schema_version != T::SCHEMA_VERSION {
        return Err(CodecError::SchemaVersion {
            type_name: T::TYPE_NAME,
            expected: T::SCHEMA_VERSION,
            found: header.schema_version,
        });
    }
    let (value, rest) = postcard::take_from_bytes::<T>(body)
        .map_err(|e| CodecError::Corrupt { type_name: T::TYPE_NAME, reason: e.to_string() })?;
    if !rest.is_empty() {
        return Err(CodecError::Trailing { type_name: T::TYPE_NAME, extra: rest.len() });
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Serialize, Deserialize, PartialEq)]
    struct Probe {
        a: u32,
        name: String,
        xs: Vec<f64>,
    }
    impl Message for Probe {
        const TYPE_NAME: &'static str = "test.Probe";
    }
    #[derive(Debug, Serialize, Deserialize, PartialEq)]
    struct Other(u8);
    impl Message for Other {
        const TYPE_NAME: &'static str = "test.Other";
        const SCHEMA_VERSION: u16 = 3;
    }

    fn probe() -> Probe {
        Probe { a: 7, name: "jar".into(), xs: vec![0.5, -1.25] }
    }

    #[test]
    fn round_trip() {
        let bytes = encode(&probe());
        assert_eq!(&bytes[..2], b"AX");
        assert_eq!(decode::<Probe>(&bytes).unwrap(), probe());
    }

    #[test]
    fn foreign_payloads_are_errors() {
        assert!(matches!(decode::<Probe>(b"{\"json\":1}"), Err(CodecError::Foreign { .. })));
        assert!(matches!(decode::<Probe>(b""), Err(CodecError::TooShort { len: 0 })));
        assert!(matches!(decode::<Probe>(b"AX\x01"), Err(CodecError::TooShort { len: 3 })));
    }

    #[test]
    fn wrong_type_and_version_are_named() {
        let bytes = encode(&Other(1));
        let err = decode::<Probe>(&bytes).unwrap_err();
        assert!(err.to_string().contains("expected a `test.Probe` message"), "{err}");
        let mut bytes = encode(&probe());
        bytes[7] = 9;
        let err = decode::<Probe>(&bytes).unwrap_err();
        assert_eq!(err, CodecError::SchemaVersion { type_name: "test.Probe", expected: 1, found: 9 });
        let mut bytes = encode(&probe());
        bytes[2] = 2;
        assert_eq!(decode::<Probe>(&bytes).unwrap_err(), CodecError::EnvelopeVersion { found: 2 });
    }

    #[test]
    fn truncated_and_padded_bodies_are_errors() {
        let bytes = encode(&probe());
        for cut in HEADER_LEN..bytes.len() {
            let err = decode::<Probe>(&bytes[..cut]).unwrap_err();
            assert!(matches!(err, CodecError::Corrupt { .. }), "cut at {cut}: {err}");
        }
        let mut padded = bytes.clone();
        padded.push(0);
        assert_eq!(
            decode::<Probe>(&padded).unwrap_err(),
            CodecError::Trailing { type_name: "test.Probe", extra: 1 }
        );
    }

    #[test]
    fn random_bytes_never_panic() {
        let mut state = 0x1234_5678_u64;
        let header = encode(&probe())[..HEADER_LEN].to_vec();
        for len in 0..200 {
            let mut buf = header.clone();
            for _ in 0..len {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                buf.push(state as u8);
            }
            let _ = decode::<Probe>(&buf);
        }
    }
}
