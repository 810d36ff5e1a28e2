# The cell: its name on the bus (ambidex/<cell>/...), its nodes and their settings.
# `ambidex demo` runs every node below in one process; `ambidex node KIND` runs one.
cell: lab
description: Two ceiling-mounted 7-DOF arms with Shadow hands, simulated.
nodes:
  - kind: speech
    backend: sim
  - kind: diag
    backend: sim
speech:
  output: auto          # auto | device | wav: auto plays on a sound card when there is one
  wav_dir: target/ambidex/speech
  voice: en
  words_per_minute: 160
  realtime: true
