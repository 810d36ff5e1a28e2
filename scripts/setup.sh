#!/usr/bin/env bash
# Installs the system packages ambidex needs (Debian), only those missing. Idempotent.
#   espeak-ng  text to speech for the speech node
#   sox        measuring and converting the WAV files it writes (used by tests)
#   graphviz   `ambidex chart render --format svg`
#   libopencv-dev libopencv-contrib-dev clang libclang-dev pkg-config
#              OpenCV 4.6 with the contrib ArUco module, and what the opencv crate needs
#              to generate its bindings (vision/)
set -euo pipefail

packages=(espeak-ng sox graphviz libopencv-dev libopencv-contrib-dev clang libclang-dev pkg-config)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: system packages present"
fi

command -v cargo >/dev/null || { echo "setup: cargo not found: install Rust (rustup) first" >&2; exit 1; }
