//! Frame sources: where grey frames come from. A `FrameSource` yields `Frame`s (8-bit grey
//! `Mat` + capture time) until it ends. Implementations: a video file (`VideoCapture`), a folder
//! of images (sorted by name, played at a fixed rate), a V4L2 webcam (`VideoCapture` with
//! `CAP_V4L2`), and raw grey buffers pushed through a channel (the bus adapter feeds the
//! simulated camera's frames through it).

use crate::error::{CvContext, VisionError};
use opencv::core::Mat;
use opencv::prelude::*;
use opencv::videoio::{self, VideoCapture};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender};
use std::time::Instant;

/// One frame: an 8-bit single-channel image and its capture time (seconds; each source says
/// which clock).
pub struct Frame {
    pub image: Mat,
    pub t_s: f64,
}

/// Something that yields frames. `Ok(None)` means the source has ended.
pub trait FrameSource {
    fn next_frame(&mut self) -> Result<Option<Frame>, VisionError>;
    /// Human-readable description for logs.
    fn describe(&self) -> String;
}

/// Image file extensions the folder source reads.
pub const IMAGE_EXTENSIONS: &[&str] = &["png", "jpg", "jpeg", "bmp", "pgm", "ppm", "tif", "tiff"];

/// Read an image file as 8-bit grey, with clear errors for missing, empty, corrupt and
/// non-image files.
pub fn read_gray(path: impl AsRef<Path>) -> Result<Mat, VisionError> {
    let path = path.as_ref();
    let meta = std::fs::metadata(path)
        .map_err(|source| VisionError::Io { path: path.to_path_buf(), cause: source })?;
    if meta.is_dir() {
        return Err(VisionError::Io {
            path: path.to_path_buf(),
            cause: std::io::Error::other("is a directory, expected an image file"),
        });
    }
    if meta.len() == 0 {
        return Err(VisionError::EmptyFile { path: path.to_path_buf() });
    }
    // Decode from memory: imread would print to stderr and cannot tell "missing" from "corrupt".
    let bytes =
        std::fs::read(path).map_err(|source| VisionError::Io { path: path.to_path_buf(), cause: source })?;
    let buf = opencv::core::Vector::<u8>::from_slice(&bytes);
    let img = opencv::imgcodecs::imdecode(&buf, opencv::imgcodecs::IMREAD_GRAYSCALE)
        .map_err(|_| VisionError::NotAnImage { path: path.to_path_buf() })?;
    if img.empty() {
        return Err(VisionError::NotAnImage { path: path.to_path_buf() });
    }
    Ok(img)
}

/// A raw grey frame as it arrives from the bus: `height` rows of `stride` bytes, the first
/// `width` bytes of each row are pixels.
#[derive(Debug, Clone)]
pub struct RawFrame {
    data: Vec<u8>,
    width: usize,
    height: usize,
    stride: usize,
    t_s: f64,
}

impl RawFrame {
    pub fn new(
        data: Vec<u8>,
        width: usize,
        height: usize,
        stride: usize,
        t_s: f64,
    ) -> Result<Self, VisionError> {
        let needed = if height == 0 { 0 } else { stride * (height - 1) + width };
        if width == 0
            || height == 0
            || stride < width
            || data.len() < needed
            || width > i32::MAX as usize
            || height > i32::MAX as usize
        {
            return Err(VisionError::BadRawFrame { width, height, stride, needed, got: data.len() });
        }
        Ok(RawFrame { data, width, height, stride, t_s })
    }

    /// Copy into a contiguous CV_8UC1 Mat.
    pub fn to_mat(&self) -> Result<Mat, VisionError> {
        let mut packed = Vec::with_capacity(self.width * self.height);
        for r in 0..self.height {
            let row = &self.data[r * self.stride..r * self.stride + self.width];
            packed.extend_from_slice(row);
        }
        crate::synth::gray_mat(self.width, self.height, &packed)
    }

    pub fn t_s(&self) -> f64 {
        self.t_s
    }
}

/// Frames pushed by another thread (the bus subscriber). Ends when every sender is dropped.
pub struct ChannelSource {
    rx: Receiver<RawFrame>,
    name: String,
}

impl ChannelSource {
    /// A bounded channel: `capacity` frames may queue; use `try_send` on the sending side to
    /// drop frames instead of blocking when vision falls behind.
    pub fn new(name: impl Into<String>, capacity: usize) -> (SyncSender<RawFrame>, Self) {
        let (tx, rx) = std::sync::mpsc::sync_channel(capacity.max(1));
        (tx, ChannelSource { rx, name: name.into() })
    }
}

impl FrameSource for ChannelSource {
    fn next_frame(&mut self) -> Result<Option<Frame>, VisionError> {
        match self.rx.recv() {
            Ok(raw) => Ok(Some(Frame { image: raw.to_mat()?, t_s: raw.t_s })),
            Err(_) => Ok(None),
        }
    }
    fn describe(&self) -> String {
        format!("channel `{}`", self.name)
    }
}

/// A folder of images played at `fps` (frame i has t_s = i / fps).
pub struct ImageFolderSource {
    files: Vec<PathBuf>,
    next: usize,
    fps: f64,
    dir: PathBuf,
}

impl ImageFolderSource {
    pub fn open(dir: impl AsRef<Path>, fps: f64) -> Result<Self, VisionError> {
        let dir = dir.as_ref();
        let files = list_images(dir)?;
        if files.is_empty() {
            return Err(VisionError::Source {
                source_name: dir.display().to_string(),
                why: format!("no image files ({}) in the folder", IMAGE_EXTENSIONS.join(", ")),
            });
        }
        Ok(ImageFolderSource {
            files,
            next: 0,
            fps: if fps > 0.0 { fps } else { 30.0 },
            dir: dir.to_path_buf(),
        })
    }
}

/// Image files of a folder, sorted by name.
pub fn list_images(dir: &Path) -> Result<Vec<PathBuf>, VisionError> {
    let rd = std::fs::read_dir(dir)
        .map_err(|source| VisionError::Io { path: dir.to_path_buf(), cause: source })?;
    let mut files: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
        })
        .collect();
    files.sort();
    Ok(files)
}

impl FrameSource for ImageFolderSource {
    fn next_frame(&mut self) -> Result<Option<Frame>, VisionError> {
        let Some(path) = self.files.get(self.next) else {
            return Ok(None);
        };
        let image = read_gray(path)?;
        let t_s = self.next as f64 / self.fps;
        self.next += 1;
        Ok(Some(Frame { image, t_s }))
    }
    fn describe(&self) -> String {
        format!("image folder {} ({} images)", self.dir.display(), self.files.len())
    }
}

/// Frames from OpenCV's `VideoCapture`: a video file or a V4L2 device.
pub struct CaptureSource {
    cap: VideoCapture,
    name: String,
    live: bool,
    start: Instant,
    index: u64,
    fps: f64,
}

impl CaptureSource {
    /// A video file; frame times come from the container (`CAP_PROP_POS_MSEC`) or frame/fps.
    pub fn open_file(path: impl AsRef<Path>) -> Result<Self, VisionError> {
        let path = path.as_ref();
        if !path.is_file() {
            return Err(VisionError::Io {
                path: path.to_path_buf(),
                cause: std::io::Error::new(std::io::ErrorKind::NotFound, "no such video file"),
            });
        }
        let name = path.display().to_string();
        let cap = VideoCapture::from_file(&name, videoio::CAP_ANY).cv("VideoCapture(file)")?;
        Self::checked(cap, name, false)
    }

    /// A V4L2 webcam `/dev/video{index}`, optionally at a requested resolution; frame times
    /// are seconds since opening.
    pub fn open_v4l2(index: i32, size: Option<(u32, u32)>) -> Result<Self, VisionError> {
        let name = format!("/dev/video{index}");
        let mut cap = VideoCapture::new(index, videoio::CAP_V4L2).cv("VideoCapture(v4l2)")?;
        if let Some((w, h)) = size {
            cap.set(videoio::CAP_PROP_FRAME_WIDTH, w as f64).cv("VideoCapture::set")?;
            cap.set(videoio::CAP_PROP_FRAME_HEIGHT, h as f64).cv("VideoCapture::set")?;
        }
        Self::checked(cap, name, true)
    }

    fn checked(cap: VideoCapture, name: String, live: bool) -> Result<Self, VisionError> {
        if !cap.is_opened().cv("VideoCapture::isOpened")? {
            return Err(VisionError::Source {
                source_name: name,
                why: if live {
                    "cannot open the V4L2 device (missing, busy or no permission)".into()
                } else {
                    "OpenCV cannot open it as a video (unknown container/codec or corrupt)".into()
                },
            });
        }
        let fps = cap.get(videoio::CAP_PROP_FPS).unwrap_or(0.0);
        Ok(CaptureSource {
            cap,
            name,
            live,
            start: Instant::now(),
            index: 0,
            fps: if fps > 0.0 { fps } else { 30.0 },
        })
    }
}

impl FrameSource for CaptureSource {
    fn next_frame(&mut self) -> Result<Option<Frame>, VisionError> {
        let mut img = Mat::default();
        let ok = self.cap.read(&mut img).cv("VideoCapture::read")?;
        if !ok || img.empty() {
            return Ok(None);
        }
        let t_s = if self.live { self.start.elapsed().as_secs_f64() } else { self.index as f64 / self.fps };
        self.index += 1;
        Ok(Some(Frame { image: crate::detector::to_gray(&img)?, t_s }))
    }
    fn describe(&self) -> String {
        format!("capture {}", self.name)
    }
}

/// Open a source from a command-line spec: `v4l2:N` or `/dev/videoN` (webcam), a folder
/// (images at `fps`), or a video file.
pub fn open(spec: &str, fps: f64) -> Result<Box<dyn FrameSource>, VisionError> {
    if let Some(n) = spec.strip_prefix("v4l2:").or_else(|| spec.strip_prefix("/dev/video")) {
        let index: i32 = n.parse().map_err(|_| VisionError::Source {
            source_name: spec.into(),
            why: "expected v4l2:N or /dev/videoN with a device number N".into(),
        })?;
        return Ok(Box::new(CaptureSource::open_v4l2(index, None)?));
    }
    let p = Path::new(spec);
    if p.is_dir() {
        Ok(Box::new(ImageFolderSource::open(p, fps)?))
    } else {
        Ok(Box::new(CaptureSource::open_file(p)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_frames_honour_stride_and_reject_short_buffers() {
        let (w, h, stride) = (3, 2, 5);
        let data = vec![1, 2, 3, 99, 99, 4, 5, 6];
        let f = RawFrame::new(data, w, h, stride, 0.5).unwrap();
        let m = f.to_mat().unwrap();
        assert_eq!((m.cols(), m.rows()), (3, 2));
        assert_eq!(m.data_bytes().unwrap(), &[1, 2, 3, 4, 5, 6]);
        let e = RawFrame::new(vec![0; 7], w, h, stride, 0.0).unwrap_err().to_string();
        assert!(e.contains("needs 8 bytes, got 7"), "{e}");
        assert!(RawFrame::new(vec![0; 10], 4, 2, 3, 0.0).is_err(), "stride < width");
        assert!(RawFrame::new(vec![], 0, 0, 0, 0.0).is_err());
    }

    #[test]
    fn channel_source_ends_when_senders_drop() {
        let (tx, mut src) = ChannelSource::new("sim", 2);
        tx.send(RawFrame::new(vec![7; 6], 3, 2, 3, 1.25).unwrap()).unwrap();
        drop(tx);
        let f = src.next_frame().unwrap().unwrap();
        assert_eq!(f.t_s, 1.25);
        assert!(src.next_frame().unwrap().is_none());
    }

    #[test]
    fn bad_specs_give_clear_errors() {
        let e = open("v4l2:x", 30.0).err().unwrap().to_string();
        assert!(e.contains("device number"), "{e}");
        let e = open("/nonexistent/video.avi", 30.0).err().unwrap().to_string();
        assert!(e.contains("video.avi"), "{e}");
    }
}
