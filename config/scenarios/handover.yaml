# The person presents the jar in the hand-over area and keeps holding it until the robot's
# fingers press it with 5 N in total for 1.5 s (a firm grip, not a first touch: a person
# lets go of a jar once the other hand holds it, not while its fingers are still closing),
# opening the hand over half a second.
name: handover
seed: 1
physics: {rate_hz: 500, solver_iterations: 4, object_solver_iterations: 12}
jar:
  lid_radius_m: 0.03
  # The seed's jar had "a plastic lid whose surface was chosen to offer good contact friction
  # with the finger tips" (Sec. VI): rubber fingertips on it, friction 2 (1 drops the jar
  # hanging from three fingertips as the arms move).
  friction: 2.0
  thread: {pitch_m: 0.003, turns_to_release: 1.5, static_torque_nm: 0.04, dynamic_torque_nm: 0.025}
person:
  hold: {xyz_m: [0.45, 0.0, 0.20], rpy_rad: [0.0, 0.0, 1.5708]}
  hold_jitter_m: [0.02, 0.02, 0.01]
  hold_jitter_yaw_rad: 0.3
  let_go_on_grasp_n: 5.0
  let_go_after_s: 1.5
  release_s: 0.5
camera: {mounting: config/camera_mounting.yaml, noise_sigma: 2.0, blur_sigma_px: 0.5, exposure: 1.0}
# The marker board on the table that `ambidex vision calibrate-mounting` measures the camera's
# mounting from.
board: config/boards/table.yaml
