# Skills the example charts invoke, with their goal types (checked by `ambidex chart check --skills`).
skills:
  arm.reach_grasp:
    description: Move an arm to a grasp pose on an object.
    goal:
      arm: { type: string, enum: [left, right] }
      object: string
      grasp: { type: string, enum: [power, pinch, precision] }
  hand.close_until_contact:
    goal:
      hand: { type: string, enum: [left, right] }
      grasp: { type: string, enum: [power, pinch, precision] }
      force_n: { type: number, required: false }
  arm.place:
    goal:
      arm: { type: string, enum: [left, right] }
      at: string
