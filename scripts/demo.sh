#!/usr/bin/env bash
# Quick start, main job: set up, build, and run the built-in fire-rescue site end to end.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
exec build/bin/rtls demo "$@"
