# The jar-unscrew cell: the simulated world (a person presents the jar), marker vision on its
# camera's pixels, the robot server for both arms, both Shadow hands, speech, and the chart
# that drives them (statecharts/jar_unscrew.yaml). `ambidex node KIND --cell-config
# config/cells/jar.yaml` runs one of them; config/launch/jar.yaml runs each as a process.
cell: jar
description: The jar-unscrew task of the seed, simulated.
nodes:
  - kind: sim
    settings:
      scenario: config/scenarios/handover.yaml
      # The world steps only as far as the robot and hand servers let it: each waits for the
      # world's next control period after it has sent its set-points (`ambidex demo jar
      # --realtime`: at wall-clock pace instead).
      lockstep: true
      followers: [arm, hand/right, hand/left]
      camera_hz: 10
  - kind: vision
    settings:
      source: bus
  - kind: arm
    settings:
      backend: sim_world
      # Vision's poses are in the camera frame: the cell's mounting file turns them into the
      # world's (the same file the simulator's camera is mounted by).
      camera_mounting: config/camera_mounting.yaml
      # The precision grasp needs the hand within a few millimetres of the lid: settle to
      # 4 mrad (about 2.4 mm at the hand), not the default 20 mrad.
      settle_rad: 0.004
  - kind: hand
    name: hand/right
    settings:
      side: right
      backend: sim_world
  - kind: hand
    name: hand/left
    settings:
      side: left
      backend: sim_world
  - kind: speech
    settings:
      output: wav
      realtime: true
  - kind: hsm
    settings:
      chart: statecharts/jar_unscrew.yaml
      # Its timers count the world's seconds (a person lets go of the jar in simulated time).
      clock: world
