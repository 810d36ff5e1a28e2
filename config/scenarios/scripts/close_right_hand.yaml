# Closes the right hand halfway, then lets the person let go; prints what happened.
duration_s: 2.0
sample_every_s: 0.5
commands:
  - {at_s: 0.0, group: right_arm, q_rad: [1.5708, 0.3, 0.0, 1.0, 0.0, 0.4, 0.0]}
  - {at_s: 0.5, group: right_hand, q_rad: [0, 0, 0, 0.8, 0.8, 0.8, 0, 0.8, 0.8, 0.8, 0, 0.8, 0.8, 0.8, 0, 0, 0.8, 0.8, 0.8, 0, 1.0, 0, 0, 0.5]}
  - {at_s: 1.5, let_go: true}
