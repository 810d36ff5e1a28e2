# Objects the vision node tracks and the ArUco markers on them (dictionary 4x4_50).
#
# Units: metres; rotations as fixed-axis roll-pitch-yaw in degrees (URDF convention,
# R = Rz(yaw) * Ry(pitch) * Rx(roll)).
#
# Marker frame: origin at the centre of the marker's black square, x to the right and y up as
# the marker is printed (its PNG in config/markers/ read upright), z out of the printed face.
# `length_m` is the side of the black square; the PNGs add a white quiet zone of one cell
# (length/6 for 4x4 markers) on each side, which must stay white on the object.
# `object_from_marker` maps marker coordinates into the object frame.
#
# The jar (a medium hazelnut-spread jar): oval glass body 0.064 m deep (x) by 0.080 m wide (y),
# 0.090 m tall up to the thread, with a round lid of 0.068 m diameter, 0.020 m high.
#  - jar frame: origin at the centre of the jar's base, z up along the jar's axis, x through the
#    front label (the flat front of the oval), y to the jar's left seen from the front.
#    Four flat 4 cm labels at mid-height on the front (+x), back (-x), left (+y), right (-y).
#  - lid frame: origin at the centre of the lid's underside on the jar's axis, z up (out of
#    the top face); when screwed on, jar_from_lid = translation (0, 0, 0.090). One 4 cm label on
#    the top face, its y axis along the lid's x. The lid turns relative to the jar: its yaw
#    against the jar measures unscrewing.
dictionary: 4x4_50
objects:
  - name: jar
    description: jar body (oval glass), the part the left hand holds
    markers:
      - id: 0
        length_m: 0.04
        object_from_marker: { translation_m: [0.032, 0.0, 0.045], rpy_deg: [90.0, 0.0, 90.0] }
      - id: 1
        length_m: 0.04
        object_from_marker: { translation_m: [-0.032, 0.0, 0.045], rpy_deg: [90.0, 0.0, -90.0] }
      - id: 2
        length_m: 0.04
        object_from_marker: { translation_m: [0.0, 0.040, 0.045], rpy_deg: [90.0, 0.0, 180.0] }
      - id: 3
        length_m: 0.04
        object_from_marker: { translation_m: [0.0, -0.040, 0.045], rpy_deg: [90.0, 0.0, 0.0] }
  - name: lid
    description: screw lid on top of the jar, the part the right hand turns
    markers:
      - id: 4
        length_m: 0.04
        object_from_marker: { translation_m: [0.0, 0.0, 0.020], rpy_deg: [0.0, 0.0, -90.0] }
