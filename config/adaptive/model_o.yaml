hand: model_o
description: Yale OpenHand Model O, three fingers (pin proximal, flexure distal), one motor per finger and one coupled abduction motor for fingers 1 and 2
kind: spatial
friction: 0.6
grasp_preload_n: 2.0
torque_limit_fraction: 0.4
fingers:
  - name: thumb
    base_m: [0.0, -0.028000, 0.0]
    azimuth_rad: 1.57080
    motor: 0
    pad_fraction: 0.55
    phalanges:
      - { length_m: 0.0625, joint: pin, stiffness_nm_per_rad: 0.04, tendon_radius_m: 0.008, rest_rad: -0.15, limits_rad: [-0.2, 1.8] }
      - { length_m: 0.05, joint: flexure, stiffness_nm_per_rad: 0.07, lateral_stiffness_nm_per_rad: 0.14, tendon_radius_m: 0.0055, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
  - name: left
    base_m: [0.024249, 0.014000, 0.0]
    azimuth_rad: -2.617994
    motor: 1
    abduction_motor: 3
    abduction_sign: 1.0
    pad_fraction: 0.55
    phalanges:
      - { length_m: 0.0625, joint: pin, stiffness_nm_per_rad: 0.04, tendon_radius_m: 0.008, rest_rad: -0.15, limits_rad: [-0.2, 1.8] }
      - { length_m: 0.05, joint: flexure, stiffness_nm_per_rad: 0.07, lateral_stiffness_nm_per_rad: 0.14, tendon_radius_m: 0.0055, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
  - name: right
    base_m: [-0.024249, 0.014000, 0.0]
    azimuth_rad: -0.523599
    motor: 2
    abduction_motor: 3
    abduction_sign: -1.0
    pad_fraction: 0.55
    phalanges:
      - { length_m: 0.0625, joint: pin, stiffness_nm_per_rad: 0.04, tendon_radius_m: 0.008, rest_rad: -0.15, limits_rad: [-0.2, 1.8] }
      - { length_m: 0.05, joint: flexure, stiffness_nm_per_rad: 0.07, lateral_stiffness_nm_per_rad: 0.14, tendon_radius_m: 0.0055, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
motors:
  - name: thumb
    model: MX-28
    id: 1
    protocol: 1
    spool_radius_m: 0.005
    range_rad: [0.0, 4.5]
    stall_torque_nm: 2.5
    ticks_per_rev: 4096
    backlash_rad: 0.005
    noise_rad: 0.0015
  - name: left
    model: MX-28
    id: 2
    protocol: 1
    spool_radius_m: 0.005
    range_rad: [0.0, 4.5]
    stall_torque_nm: 2.5
    ticks_per_rev: 4096
    backlash_rad: 0.005
    noise_rad: 0.0015
  - name: right
    model: MX-28
    id: 3
    protocol: 1
    spool_radius_m: 0.005
    range_rad: [0.0, 4.5]
    stall_torque_nm: 2.5
    ticks_per_rev: 4096
    backlash_rad: 0.005
    noise_rad: 0.0015
  - name: abduction
    model: MX-28
    id: 4
    protocol: 1
    spool_radius_m: 1.0
    range_rad: [-0.5, 0.5]
    stall_torque_nm: 2.5
    ticks_per_rev: 4096
    backlash_rad: 0.005
    noise_rad: 0.0015
sources:
  abduction: "chosen: the abduction motor turns both finger bases by ratio x motor angle, the ratio read from its spool_radius_m (1 = direct drive); range -0.5..0.5 rad about the azimuths above (the grasp starts at 0, the middle of the range)"
  lateral_stiffness: "chosen: the distal flexure's out-of-plane bending stiffness, 10x its in-plane one (a flexure strip about 3x wider than thick bends (w/t)^2 ~ 10x harder sideways); pads 20 mm wide (pad_half_width_m default 0.01)"
  simulation: "src/adaptive/spatial.rs: sphere, three fingers, lateral flexure bend, holonomic first-order rolling, no gravity"
  friction: "0.6: task-specific-models.txt Sec. III-A.4 (Vytaflex 40 pads on ABS)"
  geometry: "chosen: finger bases on a 28 mm circle about the palm centre, the three 120 deg apart at abduction 0 (the spherical arrangement; the abduction motor swings the two fingers from there), each flexing towards the centre; phalanx lengths as the T42 files; not taken from the Model O CAD files"
  stiffness: "chosen: pin springs and flexure equivalents picked so that the proximal joint closes first (r1/k1 > r2/k2), as in OpenHand fingers"
  tendon_radius: "chosen"
  motors: "stall torque from the Robotis datasheets (MX-28 2.5 N m at 12 V, RX-28 3.7 N m at 18.5 V); ticks per revolution from the datasheets (MX 4096 per 360 deg; RX 1024 per 300 deg, i.e. 1229 per revolution); spool radius, range, backlash and noise chosen"
  torque_limit_fraction: "0.4 of stall: the default of the public OpenHand driver (REFERENCE.md)"
  grasp_preload_n: "chosen"
