# The jar-unscrew demo's nodes as separate processes on this machine:
#   ambidex launch config/launch/jar.yaml      (ends with the chart, exit 0 only on success)
# The simulated world (the person presents the jar), marker vision on its camera, the robot
# server for both arms, both Shadow hands, speech, and the chart that drives them.
description: the jar-unscrew demo, one process per node
env:
  RUST_LOG: info
  AMBIDEX_CELL: jar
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
    args: [node, hand, --name, hand/right]
    restart: never
  - name: hand_left
    args: [node, hand, --name, hand/left]
    restart: never
  - name: speech
    args: [node, speech]
    restart: never
  - name: chart
    args: [node, hsm]
    restart: never
    # The chart's end is the run's: the launch then stops the other nodes and exits with the
    # chart's outcome (0 only for a success).
    ends_launch: true
