#!/usr/bin/env bash
# Sets up a fresh machine and runs the jar-unscrew demo (docs/jar_demo.md): every node of
# config/cells/jar.yaml in one process, talking over Zenoh, the world simulated, vision on its
# camera's pixels; the robot speaks to WAV files under ~/.local/share/ambidex/speech.
# Arguments go to `ambidex demo jar` (--seed N, --lid-radius-m R, --json, --details, ...).
# Exits 0 only if the lid came off. `bash scripts/demo.sh hello` runs the speech-only demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [ "${1:-}" = hello ]; then
  shift
  exec cargo run --quiet --bin ambidex -- demo hello "$@"
fi
# Release: the physics and the planner run at wall-clock pace with the chart.
exec cargo run --release --quiet --bin ambidex -- demo jar "$@"
