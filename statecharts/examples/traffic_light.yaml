statechart: traffic_light
version: 1
description: A pedestrian crossing; shows `after` delays, a guard, history and a final state.
data:
  cycles: 0
  max_cycles: 2
states:
  running:
    on:
      power.off: dark
    states:
      last: { history: shallow, target: red }
      red:
        entry: [ { log: { label: light, expr: "'red'" } } ]
        after:
          3s: green
      green:
        entry: [ { log: { label: light, expr: "'green'" } } ]
        after:
          5s: yellow
        on:
          button.pressed: yellow
      yellow:
        entry:
          - assign: { cycles: "cycles + 1" }
        after:
          1s:
            - { guard: "cycles >= max_cycles", target: done }
            - { target: red }
  dark:
    on:
      power.on: last
  done:
    final: success
    entry: [ { say: Crossing closed. } ]
