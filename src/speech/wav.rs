//! Just enough of RIFF/WAVE to measure, cut and check the PCM files espeak-ng writes.

use std::path::Path;

use thiserror::Error;

#[derive(Debug, Error)]
pub enum WavError {
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{path}: not a WAV file ({why})")]
    Format { path: String, why: &'static str },
}

/// The format and length of a PCM WAV file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WavInfo {
    pub sample_rate_hz: u32,
    pub channels: u16,
    pub bits_per_sample: u16,
    /// Offset of the first PCM byte in the file.
    pub data_offset: usize,
    /// PCM bytes actually present.
    pub data_len: usize,
}

impl WavInfo {
    /// Length of the audio in seconds.
    pub fn duration_s(&self) -> f64 {
        let frame = self.channels as usize * (self.bits_per_sample as usize / 8).max(1);
        if self.sample_rate_hz == 0 || frame == 0 {
            return 0.0;
        }
        (self.data_len / frame) as f64 / self.sample_rate_hz as f64
    }
}

/// Parses the header of a WAV held in memory.
pub fn parse(bytes: &[u8], path: &str) -> Result<WavInfo, WavError> {
    let bad = |why| WavError::Format { path: path.to_string(), why };
    if bytes.len() < 12 || &bytes[0..4] != b"RIFF" || &bytes[8..12] != b"WAVE" {
        return Err(bad("no RIFF/WAVE header"));
    }
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
    let u32_at = |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let mut pos = 12;
    let mut fmt = None;
    while pos + 8 <= bytes.len() {
        let id = &bytes[pos..pos + 4];
        let size = u32_at(pos + 4) as usize;
        let body = pos + 8;
        if id == b"fmt " {
            if body + 16 > bytes.len() {
                return Err(bad("truncated fmt chunk"));
            }
            if u16_at(body) != 1 {
                return Err(bad("not integer PCM"));
            }
            fmt = Some((u16_at(body + 2), u32_at(body + 4), u16_at(body + 14)));
        } else if id == b"data" {
            let (channels, sample_rate_hz, bits_per_sample) = fmt.ok_or_else(|| bad("data before fmt"))?;
            // espeak-ng streaming to a pipe leaves the size at its maximum: trust the file.
            let data_len = size.min(bytes.len() - body);
            return Ok(WavInfo { sample_rate_hz, channels, bits_per_sample, data_offset: body, data_len });
        }
        pos = body + size + (size & 1);
    }
    Err(bad("no data chunk"))
}

/// Reads the header of a WAV file.
pub fn read_info(path: &Path) -> Result<WavInfo, WavError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| WavError::Io { path: shown.clone(), source })?;
    parse(&bytes, &shown)
}

/// Cuts a WAV file to its first `keep_s` seconds, fixing the RIFF and data sizes.
pub fn truncate(path: &Path, keep_s: f64) -> Result<WavInfo, WavError> {
    let shown = path.display().to_string();
    let io = |source| WavError::Io { path: shown.clone(), source };
    let mut bytes = std::fs::read(path).map_err(io)?;
    let info = parse(&bytes, &shown)?;
    let frame = info.channels as usize * (info.bits_per_sample as usize / 8).max(1);
    let keep_frames = (keep_s.max(0.0) * info.sample_rate_hz as f64) as usize;
    let keep = (keep_frames * frame).min(info.data_len);
    bytes.truncate(info.data_offset + keep);
    let riff = (bytes.len() - 8) as u32;
    bytes[4..8].copy_from_slice(&riff.to_le_bytes());
    bytes[info.data_offset - 4..info.data_offset].copy_from_slice(&(keep as u32).to_le_bytes());
    std::fs::write(path, &bytes).map_err(io)?;
    Ok(WavInfo { data_len: keep, ..info })
}

/// A mono 16-bit PCM WAV of `samples` (for tests and tools).
pub fn encode_pcm16(samples: &[i16], sample_rate_hz: u32) -> Vec<u8> {
    let data_len = samples.len() * 2;
    let mut out = Vec::with_capacity(44 + data_len);
    out.extend_from_slice(b"RIFF");
    out.extend_from_slice(&((36 + data_len) as u32).to_le_bytes());
    out.extend_from_slice(b"WAVEfmt ");
    out.extend_from_slice(&16u32.to_le_bytes());
    out.extend_from_slice(&1u16.to_le_bytes());
    out.extend_from_slice(&1u16.to_le_bytes());
    out.extend_from_slice(&sample_rate_hz.to_le_bytes());
    out.extend_from_slice(&(sample_rate_hz * 2).to_le_bytes());
    out.extend_from_slice(&2u16.to_le_bytes());
    out.extend_from_slice(&16u16.to_le_bytes());
    out.extend_from_slice(b"data");
    out.extend_from_slice(&(data_len as u32).to_le_bytes());
    for s in samples {
        out.extend_from_slice(&s.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_and_truncates() {
        let dir = std::env::temp_dir().join(format!("ambidex-wav-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.wav");
        std::fs::write(&path, encode_pcm16(&vec![100; 22050], 22050)).unwrap();
        let info = read_info(&path).unwrap();
        assert!((info.duration_s() - 1.0).abs() < 1e-9);
        let cut = truncate(&path, 0.25).unwrap();
        assert!((cut.duration_s() - 0.25).abs() < 1e-4);
        assert!((read_info(&path).unwrap().duration_s() - 0.25).abs() < 1e-4);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn rejects_non_wav() {
        assert!(parse(b"hello world, not a wav", "x").is_err());
        assert!(parse(b"RIFF\0\0\0\0WAVE", "x").is_err());
        let mut w = encode_pcm16(&[1, 2, 3], 8000);
        w[20] = 3; // float format
        assert!(parse(&w, "x").is_err());
    }
}
