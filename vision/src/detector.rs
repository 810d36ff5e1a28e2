//! Marker detection: OpenCV's contrib `aruco::detectMarkers` with a dictionary chosen by name and
//! every detector parameter (corner refinement included) taken from the config
//! (`config/vision.yaml`, section `detector`). Corners are in pixels, OpenCV's order
//! (top-left, top-right, bottom-right, bottom-left of the marker as printed), with the centre of
//! the top-left pixel at (0, 0).

use crate::dictionary::DictionaryName;
use crate::edge_refine::{refine_corners, GrayView};
use crate::error::{CvContext, VisionError};
use nalgebra::Point2;
use opencv::aruco;
use opencv::core::{self, Mat, Point2f, Ptr, Vector};
use opencv::imgproc;
use opencv::prelude::*;
use serde::{Deserialize, Serialize};

/// How marker corners are refined after the polygon fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CornerRefinement {
    None,
    /// `cornerSubPix` on the grey image (best accuracy on sharp images).
    Subpix,
    /// Line fit through the contour points of each side.
    Contour,
    /// AprilTag 2 quad detection (slow).
    Apriltag,
    /// OpenCV's corners refined by fitting lines to sub-pixel edge points of the four outer
    /// sides (`edge_refine`); the most accurate on rendered markers.
    EdgeFit,
}

impl CornerRefinement {
    fn cv(self) -> i32 {
        match self {
            CornerRefinement::None => aruco::CORNER_REFINE_NONE,
            CornerRefinement::Subpix => aruco::CORNER_REFINE_SUBPIX,
            CornerRefinement::Contour => aruco::CORNER_REFINE_CONTOUR,
            CornerRefinement::Apriltag => aruco::CORNER_REFINE_APRILTAG,
            CornerRefinement::EdgeFit => aruco::CORNER_REFINE_NONE,
        }
    }
}

impl std::str::FromStr for CornerRefinement {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "none" => Ok(Self::None),
            "subpix" => Ok(Self::Subpix),
            "contour" => Ok(Self::Contour),
            "apriltag" => Ok(Self::Apriltag),
            "edge_fit" => Ok(Self::EdgeFit),
            _ => Err(format!(
                "unknown corner refinement `{s}`: expected none, subpix, contour, apriltag or edge_fit"
            )),
        }
    }
}

/// Detector configuration. Field names are OpenCV's `DetectorParameters` in snake case; the
/// defaults are OpenCV 4.6's except `corner_refinement` (edge_fit: pose accuracy needs it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorConfig {
    pub dictionary: DictionaryName,
    pub corner_refinement: CornerRefinement,
    pub corner_refinement_win_size: i32,
    pub corner_refinement_max_iterations: i32,
    pub corner_refinement_min_accuracy: f64,
    /// Adaptive-threshold window sizes tried: min, min+step, ... <= max (pixels, odd).
    pub adaptive_thresh_win_size_min: i32,
    pub adaptive_thresh_win_size_max: i32,
    pub adaptive_thresh_win_size_step: i32,
    pub adaptive_thresh_constant: f64,
    /// Marker perimeter limits relative to the larger image side.
    pub min_marker_perimeter_rate: f64,
    pub max_marker_perimeter_rate: f64,
    pub polygonal_approx_accuracy_rate: f64,
    pub min_corner_distance_rate: f64,
    pub min_distance_to_border: i32,
    pub min_marker_distance_rate: f64,
    pub marker_border_bits: i32,
    pub perspective_remove_pixel_per_cell: i32,
    pub perspective_remove_ignored_margin_per_cell: f64,
    pub max_erroneous_bits_in_border_rate: f64,
    pub min_otsu_std_dev: f64,
    pub error_correction_rate: f64,
    pub detect_inverted_marker: bool,
    /// ArUco3 fast detection: threshold a downscaled image (see `min_side_length_canonical_img`).
    pub use_aruco3_detection: bool,
    pub min_side_length_canonical_img: i32,
    pub min_marker_length_ratio_original_img: f32,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        DetectorConfig {
            dictionary: DictionaryName::parse("4x4_50").expect("built-in name"),
            corner_refinement: CornerRefinement::EdgeFit,
            corner_refinement_win_size: 5,
            corner_refinement_max_iterations: 30,
            corner_refinement_min_accuracy: 0.1,
            adaptive_thresh_win_size_min: 3,
            adaptive_thresh_win_size_max: 23,
            adaptive_thresh_win_size_step: 10,
            adaptive_thresh_constant: 7.0,
            min_marker_perimeter_rate: 0.03,
            max_marker_perimeter_rate: 4.0,
            polygonal_approx_accuracy_rate: 0.03,
            min_corner_distance_rate: 0.05,
            min_distance_to_border: 3,
            min_marker_distance_rate: 0.05,
            marker_border_bits: 1,
            perspective_remove_pixel_per_cell: 4,
            perspective_remove_ignored_margin_per_cell: 0.13,
            max_erroneous_bits_in_border_rate: 0.35,
            min_otsu_std_dev: 5.0,
            error_correction_rate: 0.6,
            detect_inverted_marker: false,
            use_aruco3_detection: false,
            min_side_length_canonical_img: 32,
            min_marker_length_ratio_original_img: 0.0,
        }
    }
}

impl DetectorConfig {
    /// Reject values OpenCV would assert on or that make no sense.
    pub fn validate(&self) -> Result<(), VisionError> {
        fn bad(name: &'static str, value: impl ToString, why: &'static str) -> VisionError {
            VisionError::BadParameter { name, value: value.to_string(), why }
        }
        if self.adaptive_thresh_win_size_min < 3 {
            return Err(bad(
                "adaptive_thresh_win_size_min",
                self.adaptive_thresh_win_size_min,
                "must be >= 3",
            ));
        }
        if self.adaptive_thresh_win_size_max < self.adaptive_thresh_win_size_min {
            return Err(bad(
                "adaptive_thresh_win_size_max",
                self.adaptive_thresh_win_size_max,
                "must be >= adaptive_thresh_win_size_min",
            ));
        }
        if self.adaptive_thresh_win_size_step <= 0 {
            return Err(bad(
                "adaptive_thresh_win_size_step",
                self.adaptive_thresh_win_size_step,
                "must be > 0",
            ));
        }
        if !(self.min_marker_perimeter_rate > 0.0
            && self.min_marker_perimeter_rate < self.max_marker_perimeter_rate)
        {
            return Err(bad(
                "min_marker_perimeter_rate",
                self.min_marker_perimeter_rate,
                "must be > 0 and < max_marker_perimeter_rate",
            ));
        }
        if self.corner_refinement_win_size < 1 {
            return Err(bad("corner_refinement_win_size", self.corner_refinement_win_size, "must be >= 1"));
        }
        if self.corner_refinement_max_iterations < 1 {
            return Err(bad(
                "corner_refinement_max_iterations",
                self.corner_refinement_max_iterations,
                "must be >= 1",
            ));
        }
        if self.corner_refinement_min_accuracy <= 0.0 {
            return Err(bad(
                "corner_refinement_min_accuracy",
                self.corner_refinement_min_accuracy,
                "must be > 0",
            ));
        }
        if self.marker_border_bits < 1 {
            return Err(bad("marker_border_bits", self.marker_border_bits, "must be >= 1"));
        }
        if self.perspective_remove_pixel_per_cell < 1 {
            return Err(bad(
                "perspective_remove_pixel_per_cell",
                self.perspective_remove_pixel_per_cell,
                "must be >= 1",
            ));
        }
        if !(0.0..=1.0).contains(&self.error_correction_rate) {
            return Err(bad("error_correction_rate", self.error_correction_rate, "must be in [0, 1]"));
        }
        Ok(())
    }

    fn to_cv(&self) -> Result<Ptr<aruco::DetectorParameters>, VisionError> {
        self.validate()?;
        let mut p = aruco::DetectorParameters::create().cv("DetectorParameters::create")?;
        p.set_adaptive_thresh_win_size_min(self.adaptive_thresh_win_size_min);
        p.set_adaptive_thresh_win_size_max(self.adaptive_thresh_win_size_max);
        p.set_adaptive_thresh_win_size_step(self.adaptive_thresh_win_size_step);
        p.set_adaptive_thresh_constant(self.adaptive_thresh_constant);
        p.set_min_marker_perimeter_rate(self.min_marker_perimeter_rate);
        p.set_max_marker_perimeter_rate(self.max_marker_perimeter_rate);
        p.set_polygonal_approx_accuracy_rate(self.polygonal_approx_accuracy_rate);
        p.set_min_corner_distance_rate(self.min_corner_distance_rate);
        p.set_min_distance_to_border(self.min_distance_to_border);
        p.set_min_marker_distance_rate(self.min_marker_distance_rate);
        p.set_corner_refinement_method(self.corner_refinement.cv());
        p.set_corner_refinement_win_size(self.corner_refinement_win_size);
        p.set_corner_refinement_max_iterations(self.corner_refinement_max_iterations);
        p.set_corner_refinement_min_accuracy(self.corner_refinement_min_accuracy);
        p.set_marker_border_bits(self.marker_border_bits);
        p.set_perspective_remove_pixel_per_cell(self.perspective_remove_pixel_per_cell);
        p.set_perspective_remove_ignored_margin_per_cell(self.perspective_remove_ignored_margin_per_cell);
        p.set_max_erroneous_bits_in_border_rate(self.max_erroneous_bits_in_border_rate);
        p.set_min_otsu_std_dev(self.min_otsu_std_dev);
        p.set_error_correction_rate(self.error_correction_rate);
        p.set_detect_inverted_marker(self.detect_inverted_marker);
        p.set_use_aruco3_detection(self.use_aruco3_detection);
        p.set_min_side_length_canonical_img(self.min_side_length_canonical_img);
        p.set_min_marker_length_ratio_original_img(self.min_marker_length_ratio_original_img);
        Ok(p)
    }
}

/// One detected marker.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    pub id: i32,
    /// Image corners in pixels, OpenCV order: top-left, top-right, bottom-right, bottom-left.
    pub corners_px: [Point2<f64>; 4],
}

/// A configured detector (dictionary + parameters), reusable across frames.
pub struct Detector {
    config: DetectorConfig,
    dictionary: Ptr<aruco::Dictionary>,
    params: Ptr<aruco::DetectorParameters>,
}

impl Detector {
    pub fn new(config: DetectorConfig) -> Result<Self, VisionError> {
        let params = config.to_cv()?;
        let dictionary = config.dictionary.load()?;
        Ok(Detector { config, dictionary, params })
    }

    pub fn config(&self) -> &DetectorConfig {
        &self.config
    }

    /// Detect markers in an 8-bit image (grey, or BGR/BGRA which is converted to grey).
    pub fn detect(&self, image: &Mat) -> Result<Vec<Detection>, VisionError> {
        let gray = to_gray(image)?;
        let mut corners: Vector<Vector<Point2f>> = Vector::new();
        let mut ids: Vector<i32> = Vector::new();
        let mut rejected: Vector<Vector<Point2f>> = Vector::new();
        aruco::detect_markers(&gray, &self.dictionary, &mut corners, &mut ids, &self.params, &mut rejected)
            .cv("aruco::detectMarkers")?;
        let cells = self.dictionary.marker_size() as usize + 2;
        let view = if self.config.corner_refinement == CornerRefinement::EdgeFit {
            Some(GrayView {
                data: gray.data_bytes().cv("Mat::data_bytes")?,
                width: gray.cols() as usize,
                height: gray.rows() as usize,
                stride: gray.step1_def().cv("Mat::step1")?,
            })
        } else {
            None
        };
        let mut out = Vec::with_capacity(ids.len());
        for (id, c) in ids.iter().zip(corners.iter()) {
            if c.len() != 4 {
                continue;
            }
            let p = |i: usize| -> Point2<f64> {
                let q = c.get(i).unwrap_or_default();
                Point2::new(q.x as f64, q.y as f64)
            };
            let mut corners_px = [p(0), p(1), p(2), p(3)];
            if let Some(v) = &view {
                if let Some(r) = refine_corners(v, &corners_px, cells) {
                    corners_px = r;
                }
            }
            out.push(Detection { id, corners_px });
        }
        out.sort_by_key(|d| d.id);
        Ok(out)
    }
}

/// Convert an 8-bit image to single-channel grey, rejecting empty or non-8-bit images.
pub fn to_gray(image: &Mat) -> Result<Mat, VisionError> {
    if image.empty() || image.cols() == 0 || image.rows() == 0 {
        return Err(VisionError::EmptyImage { width: image.cols(), height: image.rows() });
    }
    if image.depth() != core::CV_8U {
        return Err(VisionError::OpenCv {
            context: "to_gray",
            cause: opencv::Error::new(
                core::StsUnsupportedFormat,
                format!("expected an 8-bit image, got depth {}", image.depth()),
            ),
        });
    }
    match image.channels() {
        1 => Ok(image.clone()),
        3 | 4 => {
            let code = if image.channels() == 3 { imgproc::COLOR_BGR2GRAY } else { imgproc::COLOR_BGRA2GRAY };
            let mut g = Mat::default();
            imgproc::cvt_color_def(image, &mut g, code).cv("cvtColor")?;
            Ok(g)
        }
        n => Err(VisionError::OpenCv {
            context: "to_gray",
            cause: opencv::Error::new(
                core::StsUnsupportedFormat,
                format!("expected 1, 3 or 4 channels, got {n}"),
            ),
        }),
    }
}
