# The cell: its name on the bus (ambidex/<cell>/...) and its nodes, each with its kind's
# settings (docs/nodes.md lists every kind's). `ambidex demo` runs every node below in one
# process; `ambidex node KIND` runs one, its flags overriding these settings.
cell: lab
description: Two ceiling-mounted 7-DOF arms with Shadow hands, simulated.
nodes:
  - kind: speech
    settings:
      output: auto          # auto | device | wav: auto plays on a sound card when there is one
      voice: en
      words_per_minute: 160
      realtime: true
  - kind: diag
