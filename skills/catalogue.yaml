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
  hand.grasp:
    description: Close a Shadow hand from a prototype's pre-shape until enough fingers touch (hand/<side>).
    goal:
      prototype: { type: string, enum: [power, pinch, precision] }
  hand.open:
    description: Open a Shadow hand to a prototype's pre-shape, or flat.
    goal:
      prototype: { type: string, enum: [power, pinch, precision], required: false }
  hand.ukr_cycle:
    description: Turn a lid by walking the cap-turning manifold at a radius (cancellable).
    goal:
      radius_m: number
      speed: number
      cycles: integer
      squeeze_m: { type: number, required: false }
  arm.place:
    goal:
      arm: { type: string, enum: [left, right] }
      at: string
  speech.say:
    description: Speak a text (espeak-ng, to the sound device or WAV files).
    goal:
      text: string
      voice: { type: string, required: false }
      priority: { type: integer, required: false }
      interrupt: { type: boolean, required: false }
  bus.echo:
    description: Answer at once with the goal's sequence number (diagnostics).
    goal:
      seq: integer
  bus.count:
    description: Count to `to`, one feedback every `period_ms` (diagnostics; cancellable).
    goal:
      to: integer
      period_ms: integer
  bus.stream:
    description: Publish joint states on the node's `stream` topic (diagnostics, bus bench).
    goal:
      hz: number
      count: integer
      joints: { type: integer, required: false }
      every: { type: boolean, required: false }
  adaptive.grasp:
    description: Close the adaptive hand on the object (equal motor loads).
    goal:
      hand: string
  adaptive.release:
    description: Open the adaptive hand.
    goal:
      hand: string
  adaptive.primitive:
    description: Drive one principal component of a synergy set with an amplitude.
    goal:
      hand: string
      synergy_set: string
      component: integer
      amplitude: number
  adaptive.move_object:
    description: Move the object from a start to an end pose (hand frame) with the task model.
    goal:
      hand: string
      start: object
      end: object
