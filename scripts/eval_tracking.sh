#!/usr/bin/env bash
# Real-data tables of docs/tracking.md: Bielefeld TWR (lab vs Vicon, sports hall vs court lines) and
# UTIL TDOA flights, every run through `rtls solve` / `rtls track` and scored by `rtls eval`.
#   scripts/eval_tracking.sh [build-dir] [data-dir] [--only bielefeld|util]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
data="${2:-$here/../shared/data}"
shift $(( $# > 2 ? 2 : $# )) || true
exec python3 "$here/tools/eval_tracking.py" --rtls "$build/bin/rtls" --data "$data" "$@"
