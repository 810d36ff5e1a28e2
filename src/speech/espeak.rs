//! Speaking text with espeak-ng (Debian package `espeak-ng`) into WAV files, and playing them.

use std::path::{Path, PathBuf};
use std::process::Stdio;

use thiserror::Error;

use super::wav::{self, WavInfo};

#[derive(Debug, Error)]
pub enum SpeakError {
    #[error("espeak-ng is not installed (run scripts/setup.sh, or `apt-get install espeak-ng`)")]
    NotInstalled,
    #[error("nothing to say: the text is empty")]
    EmptyText,
    #[error("espeak-ng failed for voice `{voice}`: {message}")]
    Failed { voice: String, message: String },
    #[error(transparent)]
    Wav(#[from] wav::WavError),
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
}

/// How to synthesise.
#[derive(Debug, Clone, PartialEq)]
pub struct Voice {
    /// espeak-ng voice name (`en`, `en-us`, `de`, ...).
    pub name: String,
    /// Speaking rate in words per minute.
    pub words_per_minute: u32,
}

impl Default for Voice {
    fn default() -> Self {
        Voice { name: "en".into(), words_per_minute: 160 }
    }
}

/// Synthesises `text` into the WAV file `out` and returns its format and length.
pub async fn synthesize(text: &str, voice: &Voice, out: &Path) -> Result<WavInfo, SpeakError> {
    if text.trim().is_empty() {
        return Err(SpeakError::EmptyText);
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|source| SpeakError::Io { path: dir.display().to_string(), source })?;
    }
    let output = tokio::process::Command::new("espeak-ng")
        .arg("-v")
        .arg(&voice.name)
        .arg("-s")
        .arg(voice.words_per_minute.to_string())
        .arg("-w")
        .arg(out)
        // `--` so that text starting with '-' is spoken, not parsed as an option.
        .arg("--")
        .arg(text)
        .stdin(Stdio::null())
        .kill_on_drop(true)
        .output()
        .await
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => SpeakError::NotInstalled,
            _ => SpeakError::Io { path: "espeak-ng".into(), source: e },
        })?;
    if !output.status.success() {
        let mut message = String::from_utf8_lossy(&output.stderr).trim().to_string();
        if message.is_empty() {
            message = String::from_utf8_lossy(&output.stdout).trim().to_string();
        }
        return Err(SpeakError::Failed { voice: voice.name.clone(), message });
    }
    Ok(wav::read_info(out)?)
}

/// Whether this machine has a sound card to play on, and a player for it.
pub fn sound_device_available() -> bool {
    let has_pcm = std::fs::read_dir("/dev/snd")
        .map(|dir| {
            dir.flatten().any(|e| {
                let n = e.file_name();
                let n = n.to_string_lossy();
                n.starts_with("pcmC") && n.ends_with('p')
            })
        })
        .unwrap_or(false);
    has_pcm && which("aplay").is_some()
}

fn which(program: &str) -> Option<PathBuf> {
    std::env::var_os("PATH")?.to_str()?.split(':').map(|d| Path::new(d).join(program)).find(|p| p.is_file())
}

/// Starts playing a WAV file on the default sound device.
pub fn play(path: &Path) -> Result<tokio::process::Child, SpeakError> {
    tokio::process::Command::new("aplay")
        .arg("-q")
        .arg(path)
        .stdin(Stdio::null())
        .kill_on_drop(true)
        .spawn()
        .map_err(|source| SpeakError::Io { path: "aplay".into(), source })
}
