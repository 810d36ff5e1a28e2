# The person moves the jar 8 cm sideways while the robot reaches for it, then holds still and
# lets go 6 s in (whatever the robot does).
name: relocated_during_grasping
seed: 2
person:
  hold: {xyz_m: [0.45, 0.0, 0.20], rpy_rad: [0.0, 0.0, 1.5708]}
  schedule:
    - {at_s: 1.0, move_to: {xyz_m: [0.42, 0.08, 0.22], rpy_rad: [0.0, 0.0, 1.9708]}, duration_s: 1.5}
    - {at_s: 6.0, let_go: true}
camera: {noise_sigma: 3.0, blur_sigma_px: 0.8, exposure: 0.8}
