statechart: bimanual_handover
version: 1
description: Parallel arms, done.state of a parallel state, In() guards, deep history and internal transitions.
data:
  pauses: 0
states:
  work:
    initial: both_arms
    on:
      operator.pause: { target: paused, actions: [ { assign: { pauses: "pauses + 1" } } ] }
    states:
      resume: { history: deep, target: both_arms }
      both_arms:
        parallel: true
        on:
          done.state.both_arms: handover
        states:
          left:
            states:
              left_reach: { on: { left.reached: left_hold } }
              left_hold: { on: { left.holding: left_done } }
              left_done: { final: true }
          right:
            states:
              right_reach:
                on:
                  right.reached:
                    - { guard: "In('left_hold') || In('left_done')", target: right_ready }
                    - { actions: [ { log: waiting for the left arm } ] }
              right_ready: { always: right_done }
              right_done: { final: true }
      handover:
        entry: [ { say: Handing over. } ]
        on:
          handover.done: finished
          vision.update: { type: internal, actions: [ { log: { expr: "event.data.pose" } } ] }
  paused:
    on:
      operator.resume: resume
  finished: { final: success }
