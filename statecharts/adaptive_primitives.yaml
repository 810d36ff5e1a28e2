statechart: adaptive_primitives
version: 1
description: >
  Grasp a cylinder with an adaptive hand (T42), run a sequence of manipulation primitives
  (synergy set, component, amplitude) from skills/primitives/HAND.yaml, move the object to a
  goal pose with the task-specific models, and release. Served by `ambidex node adaptive`.
initial: grasp
data:
  steps_done: 0

states:
  grasp:
    invoke:
      id: grasp
      skill: adaptive.grasp
      with: { hand: t42_pp }
      timeout: 10s
    on_done: primitives
    on_error: failed

  primitives:
    initial: left
    on:
      done.state.primitives: move_object
    states:
      # Equilibrium-point manipulation left, then right, then pull in.
      left:
        invoke:
          id: left
          skill: adaptive.primitive
          with: { hand: t42_pp, synergy_set: S1, component: 1, amplitude: 0.04 }
          timeout: 20s
        on:
          done.invoke.left: { target: right, actions: [ { assign: { steps_done: "steps_done + 1" } } ] }
          error.invoke.left: release_now
      right:
        invoke:
          id: right
          skill: adaptive.primitive
          with: { hand: t42_pp, synergy_set: S1, component: 1, amplitude: -0.04 }
          timeout: 20s
        on:
          done.invoke.right: { target: pull, actions: [ { assign: { steps_done: "steps_done + 1" } } ] }
          error.invoke.right: release_now
      pull:
        invoke:
          id: pull
          skill: adaptive.primitive
          with: { hand: t42_pp, synergy_set: S1, component: 2, amplitude: 0.02 }
          timeout: 20s
        on:
          done.invoke.pull: { target: sequence_done, actions: [ { assign: { steps_done: "steps_done + 1" } } ] }
          error.invoke.pull: release_now
      sequence_done:
        final: true
      release_now:
        always: release

  move_object:
    invoke:
      id: move
      skill: adaptive.move_object
      with:
        hand: t42_pp
        start: { x_m: 0.0, y_m: 0.0873, theta_rad: 0.0 }
        end: { x_m: 0.01, y_m: 0.0860, theta_rad: 0.0 }
      timeout: 20s
    on_done: release
    on_error: release

  release:
    invoke:
      id: release
      skill: adaptive.release
      with: { hand: t42_pp }
      timeout: 10s
    on_done: done
    on_error: failed

  done: { final: success }
  failed: { final: failure }
