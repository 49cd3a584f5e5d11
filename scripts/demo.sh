#!/usr/bin/env bash
# Quick start, main job: set up, build, and start the real-time server on the built-in fire-rescue
# site with simulated firefighters. It prints the URL of the live web view; Ctrl-C stops it.
# Arguments go to `rtls serve` (e.g. --listen 127.0.0.1:9000, --speed 4).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
exec build/bin/rtls serve --demo "$@"
