# A 1.5 cm lid whose thread seizes (x10 friction) 2 s in: the unscrew skill must notice.
name: small_lid_stuck
seed: 3
jar:
  lid_radius_m: 0.015
  body_semi_axes_m: [0.03, 0.025]
  thread: {pitch_m: 0.002, turns_to_release: 1.0}
faults:
  - {at_s: 2.0, kind: thread_stuck}
