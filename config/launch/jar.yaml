# The jar-unscrew demo's nodes as separate processes on this machine:
#   ambidex launch config/launch/jar.yaml
# The simulated world (the person presents the jar), marker vision on its camera, the robot
# server for both arms, both Shadow hands, speech, and the chart that drives them.
description: the jar-unscrew demo, one process per node
env:
  RUST_LOG: info
  AMBIDEX_CELL_CONFIG: config/cells/jar.yaml
stop_grace_ms: 3000
processes:
  - name: sim
    args: [node, sim]
    restart: never
  - name: vision
    args: [node, vision]
    restart: never
  - name: arm
    args: [node, arm]
    restart: never
  - name: hand_right
    args: [node, hand, --side, right, --sim-world]
    restart: never
  - name: hand_left
    args: [node, hand, --side, left, --sim-world]
    restart: never
  - name: speech
    args: [node, speech]
    restart: never
  - name: chart
    args: [node, hsm]
    restart: never
