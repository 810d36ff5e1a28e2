# The vision node's configuration: which files describe the camera and the objects, the
# marker detector's parameters (OpenCV 4.6 aruco::DetectorParameters, snake_case names; any
# field left out takes OpenCV's default) and the tracking thresholds.
# Paths are relative to the repository root. Units: metres, degrees, seconds, pixels.
camera: config/camera.yaml
objects: config/objects.yaml
detector:
  dictionary: 4x4_50
  # none | subpix | contour | apriltag (OpenCV's) | edge_fit (ours: sub-pixel edge points on
  # the four outer sides, line fits, intersections). On rendered 4 cm markers at 0.6 m:
  # edge_fit mean corner error 0.035 px (max 0.2), subpix 0.2-0.4 px (max 0.6-1.9), none 0.6.
  corner_refinement: edge_fit
  corner_refinement_win_size: 5
  corner_refinement_max_iterations: 30
  corner_refinement_min_accuracy: 0.05
  # Speed (see README, `ambidex vision bench`): a single adaptive-threshold window instead of
  # OpenCV's three (3, 13, 23 px), and no candidates under 0.1 x 1280 = 128 px of perimeter
  # (markers smaller than 32 px, i.e. a 4 cm marker further than about 1.1 m).
  adaptive_thresh_win_size_min: 13
  adaptive_thresh_win_size_max: 13
  adaptive_thresh_win_size_step: 10
  adaptive_thresh_constant: 7.0
  min_marker_perimeter_rate: 0.1
  max_marker_perimeter_rate: 4.0
tracker:
  lost_after_s: 0.5
  moved_threshold_m: 0.02
  moved_threshold_deg: 10.0
  moved_confirm_frames: 2
  filter_time_constant_s: 0.05
  filter_reset_m: 0.01
  max_reprojection_px: 3.0
  # The lid's turn about the jar's axis and its rise along it: `vision.lid.turned` events, for
  # the chart to see the lid come free (2 degrees or half a millimetre between reports).
  turn_gauges:
    - { object: lid, relative_to: jar }
  turn_report_deg: 2.0
  turn_report_m: 0.0005
  # The left hand covers the jar's labels as it holds it: the lid is measured against where
  # the jar was last seen, up to a minute before.
  turn_base_hold_s: 60.0
