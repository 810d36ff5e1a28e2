hand: model_o
description: Yale OpenHand Model O, three fingers (pin proximal, flexure distal), one motor per finger and one coupled abduction motor for fingers 1 and 2
kind: spatial
friction: 0.6
grasp_preload_n: 2.0
torque_limit_fraction: 0.4
fingers:
  - name: thumb
    base_m: [-0.00000, -0.04000, 0.0]
    azimuth_rad: 1.57080
    motor: 0
    pad_fraction: 0.55
    phalanges:
      - { length_m: 0.0625, joint: pin, stiffness_nm_per_rad: 0.04, tendon_radius_m: 0.008, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
      - { length_m: 0.05, joint: flexure, stiffness_nm_per_rad: 0.07, tendon_radius_m: 0.0055, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
  - name: left
    base_m: [0.01918, 0.03510, 0.0]
    azimuth_rad: -2.07080
    motor: 1
    abduction_motor: 3
    abduction_sign: 1.0
    pad_fraction: 0.55
    phalanges:
      - { length_m: 0.0625, joint: pin, stiffness_nm_per_rad: 0.04, tendon_radius_m: 0.008, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
      - { length_m: 0.05, joint: flexure, stiffness_nm_per_rad: 0.07, tendon_radius_m: 0.0055, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
  - name: right
    base_m: [-0.01918, 0.03510, 0.0]
    azimuth_rad: -1.07080
    motor: 2
    abduction_motor: 3
    abduction_sign: -1.0
    pad_fraction: 0.55
    phalanges:
      - { length_m: 0.0625, joint: pin, stiffness_nm_per_rad: 0.04, tendon_radius_m: 0.008, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
      - { length_m: 0.05, joint: flexure, stiffness_nm_per_rad: 0.07, tendon_radius_m: 0.0055, rest_rad: 0.0, limits_rad: [-0.2, 1.8] }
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
    range_rad: [0.0, 1.0]
    stall_torque_nm: 2.5
    ticks_per_rev: 4096
    backlash_rad: 0.005
    noise_rad: 0.0015
sources:
  abduction: "chosen: the abduction motor turns both finger bases directly (spool_radius_m 1 = direct drive), 0..1 rad"
  friction: "0.6: task-specific-models.txt Sec. III-A.4 (Vytaflex 40 pads on ABS)"
  geometry: "chosen: link lengths and finger spacing approximate the size of the OpenHand T42 (about 10 cm fingers); not taken from the CAD files"
  stiffness: "chosen: pin springs and flexure equivalents picked so that the proximal joint closes first (r1/k1 > r2/k2), as in OpenHand fingers"
  tendon_radius: "chosen"
  motors: "stall torque from the Robotis datasheets (MX-28 2.5 N m at 12 V, RX-28 3.7 N m at 18.5 V); ticks per revolution from the datasheets (MX 4096 per 360 deg; RX 1024 per 300 deg, i.e. 1229 per revolution); spool radius, range, backlash and noise chosen"
  torque_limit_fraction: "0.4 of stall: the default of the public OpenHand driver (REFERENCE.md)"
  grasp_preload_n: "chosen"
