//! Printable marker images: the black square of `side_px` pixels (the marker length the
//! objects file gives refers to it) inside a white quiet zone of `margin_px` on every side.

use crate::dictionary::DictionaryName;
use crate::error::{CvContext, VisionError};
use opencv::core::{self, Mat, Scalar};
use std::path::Path;

/// Render marker `id` of `dict`: a `(side_px + 2 margin_px)` square 8-bit grey image.
pub fn marker_image(dict: DictionaryName, id: i32, side_px: i32, margin_px: i32) -> Result<Mat, VisionError> {
    dict.check_id(id)?;
    let cells = dict.marker_bits()? + 2;
    if side_px < cells {
        return Err(VisionError::BadParameter {
            name: "px",
            value: side_px.to_string(),
            why: "must be at least the number of cells (marker bits + 2 border cells)",
        });
    }
    if margin_px < 0 {
        return Err(VisionError::BadParameter {
            name: "margin",
            value: margin_px.to_string(),
            why: "must be >= 0",
        });
    }
    let d = dict.load()?;
    let mut img = Mat::default();
    opencv::aruco::draw_marker(&d, id, side_px, &mut img, 1).cv("aruco::drawMarker")?;
    let mut out = Mat::default();
    core::copy_make_border(
        &img,
        &mut out,
        margin_px,
        margin_px,
        margin_px,
        margin_px,
        core::BORDER_CONSTANT,
        Scalar::all(255.0),
    )
    .cv("copyMakeBorder")?;
    Ok(out)
}

/// Write an image (format from the extension), with a clear error when OpenCV refuses.
pub fn write_image(path: &Path, img: &Mat) -> Result<(), VisionError> {
    let name = path
        .to_str()
        .ok_or_else(|| VisionError::Config { path: path.to_path_buf(), why: "path is not UTF-8".into() })?;
    let ok = opencv::imgcodecs::imwrite_def(name, img).map_err(|e| VisionError::Config {
        path: path.to_path_buf(),
        why: format!("cannot write image: {}", e.message),
    })?;
    if !ok {
        return Err(VisionError::Config {
            path: path.to_path_buf(),
            why: "cannot write image (unknown extension or unwritable folder)".into(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detector::{Detector, DetectorConfig};
    use opencv::prelude::*;

    #[test]
    fn generated_markers_detect_with_their_id() {
        for (dict, id) in [("4x4_50", 7), ("6x6_250", 249), ("apriltag_36h11", 100)] {
            let d = DictionaryName::parse(dict).unwrap();
            let img = marker_image(d, id, 120, 30).unwrap();
            assert_eq!((img.cols(), img.rows()), (180, 180));
            let det = Detector::new(DetectorConfig { dictionary: d, ..Default::default() }).unwrap();
            let found = det.detect(&img).unwrap();
            assert_eq!(found.len(), 1, "{dict}");
            assert_eq!(found[0].id, id);
            // Corner 0 is the top-left of the black square.
            assert!((found[0].corners_px[0].x - 29.5).abs() < 1.0, "{:?}", found[0].corners_px);
        }
    }

    #[test]
    fn bad_requests_are_errors() {
        let d = DictionaryName::parse("4x4_50").unwrap();
        assert!(marker_image(d, 50, 400, 10).is_err());
        assert!(marker_image(d, 1, 5, 10).is_err());
    }
}
