# The cell camera's mounting: world_from_camera, the OpenCV camera frame (x right, y down,
# z forward) in the cell's world frame (config/robots/ambidex_cell.urdf), fixed-axis rpy.
# One file for the simulator (a scenario's `camera: {mounting: ...}`) and the robot server
# (`camera_mounting` in config/cells/jar.yaml), which turns vision's camera-frame poses into
# the world's. This one is the simulated cell's camera, chosen: beyond the hand-over area on
# the person's side, 0.65 m from the jar and 0.4 m above it, looking back at the robot along
# -x and 25 degrees down. On a real cell, measure it from the table's board:
#   ambidex vision calibrate-mounting FRAME.png --board config/boards/table.yaml -o config/camera_mounting.yaml
world_from_camera: {xyz_m: [1.10, 0.0, 0.60], rpy_rad: [-2.0071286398, 0.0, 1.5707963268]}
