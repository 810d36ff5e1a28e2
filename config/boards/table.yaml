# The marker board on the table, from which `ambidex vision calibrate-mounting` measures the
# camera's mounting (world_from_camera). The format of config/objects.yaml, with one object
# whose frame is the world's: `object_from_marker` is each marker's pose in the world frame
# (origin on the table top, x away from the robot towards the person, y to the robot's left,
# z up; see config/robots/ambidex_cell.urdf).
#
# Four 8 cm markers (4x4_50 ids 10 to 13, printed from config/markers/ with
# `ambidex vision marker --dict 4x4_50 --id N`), lying flat on the table between the
# hand-over area and the camera, clear of the jar and the person's arm, each printed with its
# top towards the robot (-x). On a real table, measure where their centres are; the simulator
# draws them where this file says (a scenario's `board`).
dictionary: 4x4_50
objects:
  - name: world
    description: the cell's world frame, drawn on the table by its board markers
    markers:
      - id: 10
        length_m: 0.08
        object_from_marker: { translation_m: [0.30, -0.22, 0.001], rpy_deg: [0.0, 0.0, 90.0] }
      - id: 11
        length_m: 0.08
        object_from_marker: { translation_m: [0.30, 0.22, 0.001], rpy_deg: [0.0, 0.0, 90.0] }
      - id: 12
        length_m: 0.08
        object_from_marker: { translation_m: [0.44, -0.30, 0.001], rpy_deg: [0.0, 0.0, 90.0] }
      - id: 13
        length_m: 0.08
        object_from_marker: { translation_m: [0.44, 0.30, 0.001], rpy_deg: [0.0, 0.0, 90.0] }
