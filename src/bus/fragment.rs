//! Messages larger than one transport batch travel as fragments.
//!
//! The default session uses Zenoh's low-latency transport (`config/zenoh/peer.json5`), which
//! writes each message straight to the socket from the sender's thread and cannot fragment:
//! a message larger than the link's batch would make the receiver drop the link. Zenoh sizes
//! a TCP batch as a multiple of half the TCP MSS below 64 KiB, which is never less than 32 KiB
//! (49152 bytes on this machine's loopback). So every
//! payload ambidex puts is at most [`MAX_PAYLOAD`] bytes: publishers split bigger messages
//! (camera frames) into fragments that subscribers put back together, and skills refuse goals,
//! feedback and results that do not fit.
//!
//! ```text
//! offset  size  field
//! 0       2     magic  b"AF"
//! 2       1     fragment version (FRAGMENT_VERSION)
//! 3       8     message id, little endian (unique per publisher and message)
//! 11      4     index of this fragment, little endian
//! 15      4     number of fragments, little endian
//! 19      ..    the fragment's share of the encoded message
//! ```

use super::codec::CodecError;

/// The largest payload one Zenoh message of ambidex carries (below the smallest batch Zenoh
/// negotiates on TCP, 32 KiB, with room for Zenoh's own headers and the key).
pub const MAX_PAYLOAD: usize = 30 * 1024;
/// First two bytes of a fragment.
pub const FRAGMENT_MAGIC: [u8; 2] = *b"AF";
pub const FRAGMENT_VERSION: u8 = 1;
pub const FRAGMENT_HEADER_LEN: usize = 19;
/// Bytes of the message in one fragment.
const SHARE: usize = MAX_PAYLOAD - FRAGMENT_HEADER_LEN;
/// Messages being put together at once, per subscriber (several publishers on a wildcard).
const IN_FLIGHT: usize = 8;
/// The largest message a subscriber puts back together (a 4K grayscale frame is 8.3 MB).
pub const MAX_MESSAGE: usize = 64 * 1024 * 1024;

/// `payload` as it goes on the wire: itself when it fits, else its fragments.
pub fn split(payload: Vec<u8>) -> Vec<Vec<u8>> {
    if payload.len() <= MAX_PAYLOAD {
        return vec![payload];
    }
    // Unique across the processes of a cell, like goal ids.
    let id = super::skill::new_goal_id();
    let count = payload.len().div_ceil(SHARE) as u32;
    payload
        .chunks(SHARE)
        .enumerate()
        .map(|(i, share)| {
            let mut out = Vec::with_capacity(FRAGMENT_HEADER_LEN + share.len());
            out.extend_from_slice(&FRAGMENT_MAGIC);
            out.push(FRAGMENT_VERSION);
            out.extend_from_slice(&id.to_le_bytes());
            out.extend_from_slice(&(i as u32).to_le_bytes());
            out.extend_from_slice(&count.to_le_bytes());
            out.extend_from_slice(share);
            out
        })
        .collect()
}

/// Whether `payload` is a fragment.
pub fn is_fragment(payload: &[u8]) -> bool {
    payload.len() >= 2 && payload[..2] == FRAGMENT_MAGIC
}

struct Partial {
    key: String,
    id: u64,
    count: u32,
    next: u32,
    bytes: Vec<u8>,
}

/// Puts fragments back together, per key. Fragments of one message arrive in order (one
/// reliable link per pair of processes); a message whose fragments are lost (a subscriber's
/// queue overflowed) is dropped when a later one starts.
#[derive(Default)]
pub struct Reassembler {
    partial: Vec<Partial>,
}

impl Reassembler {
    /// Feeds one payload received on `key`: a whole message comes back at once, a fragment
    /// comes back as the whole message when it was the last one missing, else `None`.
    pub fn push<'a>(
        &mut self,
        key: &str,
        payload: &'a [u8],
    ) -> Result<Option<std::borrow::Cow<'a, [u8]>>, CodecError> {
        if !is_fragment(payload) {
            return Ok(Some(std::borrow::Cow::Borrowed(payload)));
        }
        let bad = |reason: String| CodecError::Fragment { reason };
        if payload.len() < FRAGMENT_HEADER_LEN {
            return Err(bad(format!(
                "{} bytes, shorter than the {FRAGMENT_HEADER_LEN}-byte header",
                payload.len()
            )));
        }
        if payload[2] != FRAGMENT_VERSION {
            return Err(bad(format!(
                "fragment version {} (this build reads {FRAGMENT_VERSION})",
                payload[2]
            )));
        }
        let word =
            |at: usize| u32::from_le_bytes([payload[at], payload[at + 1], payload[at + 2], payload[at + 3]]);
        let id = u64::from_le_bytes(payload[3..11].try_into().expect("8 bytes"));
        let (index, count) = (word(11), word(15));
        let share = &payload[FRAGMENT_HEADER_LEN..];
        if count < 2 || index >= count || count as usize > MAX_MESSAGE.div_ceil(SHARE) {
            return Err(bad(format!("fragment {index} of {count}")));
        }
        let slot = self.partial.iter().position(|p| p.key == key);
        if index == 0 {
            let fresh = Partial { key: key.to_string(), id, count, next: 1, bytes: share.to_vec() };
            match slot {
                Some(i) => self.partial[i] = fresh,
                None => {
                    if self.partial.len() == IN_FLIGHT {
                        self.partial.remove(0);
                    }
                    self.partial.push(fresh);
                }
            }
            return Ok(None);
        }
        let Some(i) = slot else {
            return Err(bad(format!("fragment {index} of {count} of message {id:#x} without its start")));
        };
        let p = &mut self.partial[i];
        if p.id != id || p.next != index || p.count != count {
            let lost = format!(
                "fragment {index} of {count} of message {id:#x}: expected {} of message {:#x}",
                p.next, p.id
            );
            self.partial.remove(i);
            return Err(bad(lost));
        }
        p.bytes.extend_from_slice(share);
        p.next += 1;
        if p.next < p.count {
            return Ok(None);
        }
        let done = self.partial.remove(i);
        Ok(Some(std::borrow::Cow::Owned(done.bytes)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(len: usize) -> Vec<u8> {
        (0..len).map(|i| (i * 7 % 251) as u8).collect()
    }

    #[test]
    fn small_messages_stay_whole() {
        let m = message(100);
        assert_eq!(split(m.clone()), vec![m.clone()]);
        let mut r = Reassembler::default();
        assert_eq!(r.push("k", &m).unwrap().unwrap().as_ref(), &m[..]);
    }

    #[test]
    fn a_camera_frame_round_trips_through_fragments() {
        let m = message(1280 * 720 + 40);
        let parts = split(m.clone());
        assert_eq!(parts.len(), (1280 * 720 + 40usize).div_ceil(SHARE));
        assert!(parts.iter().all(|p| p.len() <= MAX_PAYLOAD && is_fragment(p)));
        let mut r = Reassembler::default();
        let mut whole = None;
        for (i, p) in parts.iter().enumerate() {
            let out = r.push("cam", p).unwrap();
            assert_eq!(out.is_some(), i + 1 == parts.len());
            whole = out.map(|c| c.into_owned());
        }
        assert_eq!(whole.unwrap(), m);
    }

    #[test]
    fn interleaved_keys_and_lost_fragments() {
        let (a, b) = (message(150_000), message(130_000));
        let (pa, pb) = (split(a.clone()), split(b.clone()));
        let mut r = Reassembler::default();
        let mut got = Vec::new();
        for i in 0..pa.len().max(pb.len()) {
            for (key, parts) in [("a", &pa), ("b", &pb)] {
                if let Some(p) = parts.get(i) {
                    if let Some(m) = r.push(key, p).unwrap() {
                        got.push((key, m.into_owned()));
                    }
                }
            }
        }
        assert_eq!(got, vec![("a", a.clone()), ("b", b.clone())]);
        // A lost middle fragment drops that message with an error; the next one arrives whole.
        let pa2 = split(a.clone());
        assert!(r.push("a", &pa2[0]).unwrap().is_none());
        let err = r.push("a", &pa2[2]).unwrap_err();
        assert!(err.to_string().contains("expected 1"), "{err}");
        let pa3 = split(a.clone());
        let mut last = None;
        for p in &pa3 {
            last = r.push("a", p).unwrap().map(|c| c.into_owned());
        }
        assert_eq!(last.unwrap(), a);
    }

    #[test]
    fn corrupt_fragments_are_errors_not_panics() {
        let mut r = Reassembler::default();
        for bad in [
            &b"AF"[..],
            b"AF\x01\x00",
            b"AF\x09aaaaaaaabbbbcccc",
            b"AF\x01aaaaaaaa\x05\x00\x00\x00\x02\x00\x00\x00x",
        ] {
            assert!(r.push("k", bad).is_err(), "{bad:?}");
        }
        let mut state = 99_u64;
        for len in 0..300 {
            let mut buf = b"AF\x01".to_vec();
            for _ in 0..len {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                buf.push(state as u8);
            }
            let _ = r.push("k", &buf);
        }
    }
}
