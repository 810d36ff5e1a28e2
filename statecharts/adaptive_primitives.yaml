statechart: adaptive_primitives
version: 1
description: >
  Grasp a cylinder with an adaptive hand (T42), run a sequence of manipulation primitives
  (synergy set, component, amplitude) from skills/primitives/HAND.yaml, move the object to a
  goal pose with the task-specific models, and release.
initial: grasp
data:
  hand: t42_pp
  # The sequence of primitives: equilibrium-point manipulation left and right, then pull in.
  sequence:
    - { synergy_set: S1, component: 1, amplitude: 0.04 }
    - { synergy_set: S1, component: 1, amplitude: -0.04 }
    - { synergy_set: S1, component: 2, amplitude: 0.02 }
  step: 0
  goal_start: { x_m: 0.0, y_m: 0.0873, theta_rad: 0.0 }
  goal_end: { x_m: 0.01, y_m: 0.0860, theta_rad: 0.0 }

states:
  grasp:
    invoke:
      id: grasp
      skill: adaptive.grasp
      with: { hand: hand }
      timeout: 10s
    on_done: primitives
    on_error: failed

  primitives:
    initial: run_step
    states:
      run_step:
        invoke:
          id: primitive
          skill: adaptive.primitive
          with:
            hand: hand
            synergy_set: "sequence[step].synergy_set"
            component: "sequence[step].component"
            amplitude: "sequence[step].amplitude"
          timeout: 20s
        on:
          done.invoke.primitive:
            - guard: "step + 1 >= len(sequence)"
              target: sequence_done
              actions: [ { assign: { step: 0 } } ]
            - target: next_step
              actions: [ { assign: { step: "step + 1" } } ]
          error.invoke.primitive: release
      next_step:
        always: run_step
      sequence_done:
        final: true
    on:
      done.state.primitives: move_object

  move_object:
    invoke:
      id: move
      skill: adaptive.move_object
      with: { hand: hand, start: goal_start, end: goal_end }
      timeout: 20s
    on_done: release
    on_error: release

  release:
    invoke:
      id: release
      skill: adaptive.release
      with: { hand: hand }
      timeout: 10s
    on_done: done
    on_error: failed

  done: { final: true }
  failed: { final: true }
