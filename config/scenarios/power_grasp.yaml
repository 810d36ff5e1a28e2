# The person presents the jar at the cell's hand-over pose, without jitter, and holds it
# until told to let go: the scenario of config/scenarios/scripts/power_grasp.yaml, whose arm
# postures are solved for exactly this pose.
name: power_grasp
seed: 1
person:
  hold: {xyz_m: [0.45, 0.0, 0.20], rpy_rad: [0.0, 0.0, 1.5708]}
camera: {noise_sigma: 2.0, blur_sigma_px: 0.5, exposure: 1.0}
