#!/usr/bin/env bash
# Peak memory of `rtls solve` and `rtls track` against the size of their input: writes range files of
# growing length (a tag walking a circle among five anchors, 1 cm noise) and prints each command's
# maximum resident set size (GNU time). Memory should not grow with the file: records stream through
# grouping and solving as they are read. Usage: scripts/cli_memory.sh [MB ...] (default 10 100).
set -euo pipefail
cd "$(dirname "$0")/.."
rtls=${RTLS:-build/bin/rtls}
[[ -x "$rtls" ]] || { echo "cli_memory.sh: $rtls not built (scripts/build.sh)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "cli_memory.sh: needs GNU time (apt-get install time)" >&2; exit 2; }
sizes=("$@")
((${#sizes[@]})) || sizes=(10 100)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf 'id,x,y,z\nA,0,0,3\nB,10,0,0.5\nC,10,8,3\nD,0,8,0.5\nE,5,0,3\n' >"$work/anchors.csv"
printf '%-8s %10s %8s %14s %14s\n' "MB" "records" "epochs" "solve MiB" "track MiB"
for mb in "${sizes[@]}"; do
  f="$work/ranges_$mb.csv"
  # ~20 bytes a line: mb * 2^20 / 20 lines, five per epoch.
  awk -v epochs=$((mb * 1048576 / 100)) 'BEGIN {
    srand(1); print "t,tag,anchor,range"
    split("0 10 10 0 5", ax, " "); split("0 0 8 8 0", ay, " "); split("3 0.5 3 0.5 3", az, " ")
    split("A B C D E", id, " ")
    for (k = 0; k < epochs; k++) {
      t = k * 0.1; x = 5 + 3 * cos(t / 5); y = 4 + 3 * sin(t / 5); z = 1.2
      for (i = 1; i <= 5; i++) {
        d = sqrt((x - ax[i])^2 + (y - ay[i])^2 + (z - az[i])^2) + 0.01 * (rand() + rand() + rand() - 1.5)
        printf "%.1f,T1,%s,%.4f\n", t, id[i], d
      }
    }
  }' >"$f"
  records=$(($(wc -l <"$f") - 1))
  peak() { /usr/bin/time -f '%M' "$@" 2>&1 >/dev/null | tail -n 1; }
  solve_kb=$(peak "$rtls" solve --anchors "$work/anchors.csv" --input "$f" --method gn)
  track_kb=$(peak "$rtls" track --anchors "$work/anchors.csv" --input "$f")
  printf '%-8s %10s %8s %14s %14s\n' "$(($(stat -c %s "$f") / 1048576))" "$records" "$((records / 5))" \
    "$((solve_kb / 1024))" "$((track_kb / 1024))"
done
