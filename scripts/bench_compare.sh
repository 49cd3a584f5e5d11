#!/usr/bin/env bash
# Side by side: the same Google Benchmark programs of two builds (e.g. a worktree of an older commit and
# this one, same flags), run alternately; prints per program the geometric mean of head/base over the
# benchmarks, for the best-of-N times (steady against a noisy VM, whose noise only adds time) and the
# medians, with the extreme best-of ratios.
#   scripts/bench_compare.sh BASE_BIN_DIR HEAD_BIN_DIR [REPS] [PROGRAMS...]   (default 5, solvers_bench track_bench)
set -euo pipefail
base=$1 head=$2 reps=${3:-5}
shift $(($# < 3 ? $# : 3))
programs=("$@")
((${#programs[@]})) || programs=(solvers_bench track_bench)
out=$(mktemp -d)
for ((rep = 1; rep <= reps; ++rep)); do
  for p in "${programs[@]}"; do
    "$base/$p" --benchmark_min_time=0.2 --benchmark_format=json >"$out/${p}_base_$rep.json" 2>/dev/null
    "$head/$p" --benchmark_min_time=0.2 --benchmark_format=json >"$out/${p}_head_$rep.json" 2>/dev/null
  done
done
python3 - "$out" "${programs[@]}" <<'PY'
import glob, json, statistics, sys
out, programs = sys.argv[1], sys.argv[2:]
for prog in programs:
    times = {}
    for side in ("base", "head"):
        for f in sorted(glob.glob(f"{out}/{prog}_{side}_*.json")):
            for b in json.load(open(f))["benchmarks"]:
                times.setdefault(b["name"], {}).setdefault(side, []).append(b["cpu_time"])
    best = sorted((min(v["head"]) / min(v["base"]), n) for n, v in times.items() if len(v) == 2)
    med = [statistics.median(v["head"]) / statistics.median(v["base"]) for v in times.values() if len(v) == 2]
    print(f"{prog}: {len(best)} benchmarks; head/base best-of {statistics.geometric_mean([r for r, _ in best]):.3f} "
          f"({best[0][0]:.2f} {best[0][1]} … {best[-1][0]:.2f} {best[-1][1]}), medians {statistics.geometric_mean(med):.3f}")
PY
rm -rf "$out"
