#!/usr/bin/env bash
# Sets up a fresh machine and runs the demo: every node of the cell in one process, talking
# over Zenoh; the robot speaks (to the sound card, or to WAV files under ~/.local/share/ambidex/speech).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo run --quiet --bin ambidex -- demo hello "$@"
