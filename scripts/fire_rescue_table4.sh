#!/usr/bin/env bash
# The fire-rescue Table 4 reproduction of docs/simulation.md: for each environment and seed, simulate,
# solve every blink with `chan`, and print the distance between each point's mean fix and the true
# point (the paper's "MRSE"), then the mean over the seeds.
#   scripts/fire_rescue_table4.sh                 # seeds 1..5, build/bin/rtls
#   RTLS=/path/to/rtls SEEDS="1 2" scripts/fire_rescue_table4.sh
set -euo pipefail
RTLS=${RTLS:-build/bin/rtls}
SEEDS=${SEEDS:-"1 2 3 4 5"}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for env in fire-rescue fire-rescue-env2 fire-rescue-env3 fire-rescue-env4 fire-rescue-env5; do
  for s in $SEEDS; do
    "$RTLS" simulate --scenario "$env" --seed "$s" --out "$work/o" --quiet 2>/dev/null
    "$RTLS" solve --anchors "$work/o/anchors.csv" --input "$work/o/tdoa.csv" --method chan \
      --out "$work/o/f.csv" 2>/dev/null
    # truth rows first (one static point per tag), then the fixes: |mean(fix) − truth| per tag.
    awk -F, -v env="$env" -v seed="$s" '
      FNR == 1 { next }
      FILENAME ~ /truth/ { if (!($2 in tx)) { tx[$2] = $3; ty[$2] = $4; tz[$2] = $5 }; next }
      { sx[$2] += $3; sy[$2] += $4; sz[$2] += $5; n[$2]++ }
      END {
        for (t in n) {
          dx = sx[t] / n[t] - tx[t]; dy = sy[t] / n[t] - ty[t]; dz = sz[t] / n[t] - tz[t]
          printf "%s %s %s %.4f %.4f %.4f %.4f\n", env, seed, t, sqrt(dx*dx + dy*dy + dz*dz), dx, dy, dz
        }
      }' "$work/o/truth.csv" "$work/o/f.csv"
  done
done > "$work/all.txt"

if [ -n "${VERBOSE:-}" ]; then sort -k1,1 -k3,3 -k2,2n "$work/all.txt"; echo; fi
awk '
  { e[$1 " " $3] += $4; n[$1 " " $3]++; envs[$1] = 1 }
  END {
    printf "%-18s %7s %7s %7s %7s %7s\n", "env", "P1", "P2", "P3", "P4", "mean"
    split("fire-rescue fire-rescue-env2 fire-rescue-env3 fire-rescue-env4 fire-rescue-env5", order, " ")
    for (i = 1; i <= 5; ++i) {
      env = order[i]; m = 0
      printf "%-18s", env
      for (p = 1; p <= 4; ++p) { v = e[env " P" p] / n[env " P" p]; m += v / 4; printf " %7.3f", v }
      printf " %7.3f\n", m
    }
  }' "$work/all.txt"
