# Skills served outside this build: the arm skills the example charts invoke, and a hand skill
# of another hand server. Give this file to `ambidex chart check --skills` (and `chart run`).
#
# The skills this build serves (arm.move_joints, arm.move_pose, arm.reach_grasp, arm.handover,
# arm.retract, arm.stop, arm.recover, hand.*, speech.say, adaptive.*, bus.*) are not listed
# here: their goal, result and feedback types come from their wire types, and
# `ambidex chart skills` prints them in this same format.
skills:
  arm.place:
    description: Put what an arm holds down at a named place.
    goal:
      arm: { type: string, enum: [left, right] }
      at: string
  hand.close_until_contact:
    description: Close a hand with a prototype until the fingers touch (a gripper-style hand server).
    goal:
      hand: { type: string, enum: [left, right] }
      grasp: { type: string, enum: [power, pinch, precision] }
      force_n: { type: number, required: false }
    result:
      width_m: number
