# The power grasp without a state machine: the right arm goes to a pre-grasp beside the jar
# (palm 6 cm off), moves in, the hand closes to the power prototype's target posture
# (skills/grasps.yaml), a little less closed: without the grasp routine's stop on touch, the
# full target pushes the jar up and tips it, and the person lets
# go: the hand carries the jar. The arm postures are the kinematics' IK solutions for the
# prototype's hand-object transform at the hand-over pose (tests/sim/cell_grasp.rs prints them).
duration_s: 9.0
sample_every_s: 0.5
commands:
  - {at_s: 0.0, group: right_arm, q_rad: [2.097, 1.143, -1.697, 1.880, -2.015, 1.588, -3.335]}
  - {at_s: 3.0, group: right_arm, q_rad: [1.948, 1.123, -1.641, 1.793, -2.023, 1.605, -3.288]}
  # WRJ2 WRJ1 | FFJ4-1 | MFJ4-1 | RFJ4-1 | LFJ5-1 | THJ5-1 (rad)
  - {at_s: 4.5, group: right_hand, q_rad: [0, 0, 0, 1.40, 0.90, 0.90, 0, 1.40, 0.90, 0.90,
                                           0, 1.40, 0.90, 0.90, 0, 0, 1.40, 0.90, 0.90,
                                           0.5236, 1.2217, 0, 0.3491, 0.6981]}
  - {at_s: 6.0, let_go: true}
