# The cell's nodes as separate processes on this machine:
#   ambidex launch config/launch/cell.yaml
# Each process gets the launcher's bus options (--cell, --port, --zenoh) through AMBIDEX_*
# variables. Ctrl-C stops them all; a node that dies is restarted as `restart` says.
description: speech and diagnostics nodes, one process each
env:
  RUST_LOG: info
stop_grace_ms: 3000
processes:
  - name: speech
    args: [node, speech]
    restart: on-failure
    max_restarts: 5
  - name: diag
    args: [node, diag]
    restart: always
    max_restarts: 5
