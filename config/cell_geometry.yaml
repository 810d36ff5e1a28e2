# Geometry of the bimanual cell used by kinematics (reach map, feasibility) and the arm server.
# Frames: world = table top (see config/robots/ambidex_cell.urdf); metres, radians.
urdf: config/robots/ambidex_cell.urdf
# Every collision shape of an arm and its hand must stay inside this axis-aligned box (world).
security_box:
  min_m: [-0.20, -0.85, -0.02]
  max_m: [1.20, 0.85, 1.30]
arms:
  right:
    base_link: right_base_link
    flange_link: right_flange
    grasp_link: right_grasp
    elbow_joint: right_j4
    # Relaxed posture: upper arm hanging, elbow bent forward, hand in front of the body.
    rest_q_rad: [1.5708, 0.2, 0.0, 1.1, 0.0, 0.3, 0.0]
  left:
    base_link: left_base_link
    flange_link: left_flange
    grasp_link: left_grasp
    elbow_joint: left_j4
    rest_q_rad: [1.5708, 0.2, 0.0, 1.1, 0.0, 0.3, 0.0]
# Lid of the jar above the jar's origin (jar base centre), and the fixed hand-over pose of the
# jar (its base centre; rotation about world z).
jar:
  lid_height_m: 0.12
handover:
  jar_position_m: [0.45, 0.0, 0.20]
  jar_yaw_rad: 0.0
# Minimum clearance between collision shapes.
clearance_m: 0.01
# The lid grasp: the hand's grasp frame on the lid frame, pitched about its y axis so the
# fingers point forward and down (the Shadow hand's forearm is in line with its fingers).
grasp:
  pitch_rad: 0.7
