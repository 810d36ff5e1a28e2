statechart: pick_and_place
version: 1
description: Invoked skills with arguments, done/error events with data, a timeout and retries.
data:
  attempts: 0
  max_attempts: 3
  width_m: 0.0
states:
  reach:
    entry: [ { assign: { attempts: "attempts + 1" } } ]
    invoke:
      id: reach_cube
      skill: arm.reach_grasp
      with: { side: right, object: cube, grasp: pinch }
      timeout: 10s
    on_done: grasp
    on_error:
      - { guard: "attempts < max_attempts", target: reach, actions: [ { log: { label: retry, expr: "event.data.error" } } ] }
      - { target: failed }
  grasp:
    invoke:
      skill: hand.close_until_contact
      with: { hand: right, grasp: pinch, force_n: "=2.0 + attempts" }
    on_done:
      target: place
      actions: [ { assign: { width_m: "event.data.width_m" } } ]
    on_error: failed
  place:
    invoke: { id: place_cube, skill: arm.place, with: { arm: right, at: tray } }
    on:
      done.invoke.place_cube:
        - { guard: "width_m > 0.01", target: done }
        - { target: failed }
  done:
    final: true
    entry: [ { say: The cube is on the tray. } ]
  failed:
    final: true
    entry: [ { say: I could not move the cube. } ]
