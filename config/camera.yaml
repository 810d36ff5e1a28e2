%YAML:1.0
---
# The cell camera (simulated and real), in OpenCV's calibration-file format (cv::FileStorage;
# what `ambidex vision calibrate` writes). These intrinsics are CHOSEN, not measured: a
# 1280x720 camera with a ~70 degree horizontal field of view (fx = fy = 920 px), principal
# point at the image centre, mild barrel distortion typical of a webcam lens. Replace this
# file with `ambidex vision calibrate` output for a real camera.
# Frames: OpenCV camera frame (x right, y down, z forward); pixel (0,0) is the centre of the
# top-left pixel. Units: pixels (camera_matrix), unitless (distortion: k1 k2 p1 p2 k3).
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 920., 0., 640., 0., 920., 360., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.06, 0.03, 0., 0., 0. ]
