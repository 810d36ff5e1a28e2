hand: t42_ff
description: Yale OpenHand T42, flexure-flexure fingers, MX-28 servos
kind: planar
friction: 0.6
grasp_preload_n: 2.0
torque_limit_fraction: 0.4
fingers:
  - name: left
    side: left
    base_m: [-0.025, 0.0]
    motor: 0
    pad_fraction: 0.55
    phalanges:
      - { length_m: 0.0625, joint: flexure, flexure_length_m: 0.01, stiffness_nm_per_rad: 0.06, tendon_radius_m: 0.0075, rest_rad: -0.3, limits_rad: [-0.5, 1.8] }
      - { length_m: 0.05, joint: flexure, flexure_length_m: 0.01, stiffness_nm_per_rad: 0.11, tendon_radius_m: 0.0045, rest_rad: 0.0, limits_rad: [-0.1, 1.8] }
  - name: right
    side: right
    base_m: [0.025, 0.0]
    motor: 1
    pad_fraction: 0.55
    phalanges:
      - { length_m: 0.0625, joint: flexure, flexure_length_m: 0.01, stiffness_nm_per_rad: 0.06, tendon_radius_m: 0.0075, rest_rad: -0.3, limits_rad: [-0.5, 1.8] }
      - { length_m: 0.05, joint: flexure, flexure_length_m: 0.01, stiffness_nm_per_rad: 0.11, tendon_radius_m: 0.0045, rest_rad: 0.0, limits_rad: [-0.1, 1.8] }
motors:
  - name: left
    model: MX-28
    id: 1
    protocol: 1
    spool_radius_m: 0.005
    range_rad: [0.0, 4.5]
    stall_torque_nm: 2.5
    ticks_per_rev: 4096
    backlash_rad: 0.005
    noise_rad: 0.0015
  - name: right
    model: MX-28
    id: 2
    protocol: 1
    spool_radius_m: 0.005
    range_rad: [0.0, 4.5]
    stall_torque_nm: 2.5
    ticks_per_rev: 4096
    backlash_rad: 0.005
    noise_rad: 0.0015
sources:
  friction: "0.6: task-specific-models.txt Sec. III-A.4 (Vytaflex 40 pads on ABS)"
  rest: "chosen: proximal springs rest 0.3 rad spread outwards, distal straight, so that the open hand takes 90 mm objects and 30 mm ones are held with nearly upright pads"
  geometry: "chosen: link lengths and finger spacing approximate the size of the OpenHand T42 (about 10 cm fingers); not taken from the CAD files"
  flexure: "chosen: 10 mm urethane strips, bent with constant curvature (flexure_length_m; the smooth-curvature model at its lowest order)"
  stiffness: "chosen: pin springs and flexure equivalents picked so that the proximal joint closes first (r1/k1 > r2/k2), as in OpenHand fingers"
  tendon_radius: "chosen"
  motors: "stall torque from the Robotis datasheets (MX-28 2.5 N m at 12 V, RX-28 3.7 N m at 18.5 V); ticks per revolution from the datasheets (MX 4096 per 360 deg; RX 1024 per 300 deg, i.e. 1229 per revolution); spool radius, range, backlash and noise chosen"
  torque_limit_fraction: "0.4 of stall: the default of the public OpenHand driver (REFERENCE.md)"
  grasp_preload_n: "chosen"
