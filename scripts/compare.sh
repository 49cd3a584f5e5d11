#!/usr/bin/env bash
# Side-by-side comparison of our Gauss–Newton with Ceres and scipy.optimize.least_squares on identical
# TOA problems (4, 8, 16 anchors); prints one table of per-fix times and ratios. See docs/performance.md.
#
#   scripts/compare.sh              # build Release into build-bench/, compare, rtls bench solve
#   scripts/compare.sh --solvers    # also the fixes/s table of every solver (bench/solvers_bench)
#
# Environment: BUILD_DIR (default build-bench), PROBLEMS (per anchor count, default 1000),
# REPS (repetitions of each benchmark, default 3), MIN_TIME (s per repetition, default 0.2),
# SOLVERS_MIN_TIME (s per solvers_bench benchmark, default 0.1),
# OUT (directory for the raw JSON, default a fresh temporary directory), PYTHON (default /usr/bin/python3,
# Debian's interpreter that has python3-scipy).
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD_DIR=${BUILD_DIR:-build-bench}
PROBLEMS=${PROBLEMS:-1000}
REPS=${REPS:-3}
MIN_TIME=${MIN_TIME:-0.2}
SOLVERS_MIN_TIME=${SOLVERS_MIN_TIME:-0.1}
PYTHON=${PYTHON:-/usr/bin/python3}
OUT=${OUT:-$(mktemp -d /tmp/rtls-compare.XXXXXX)}
SOLVERS=0
for arg in "$@"; do
  case "$arg" in
    --solvers) SOLVERS=1 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "unknown argument: $arg" >&2; exit 2 ;;
  esac
done
mkdir -p "$OUT"

echo "== machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1); load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== build (Release) into $BUILD_DIR"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=(rtls_cli ceres_compare_bench)
[[ $SOLVERS == 1 ]] && targets+=(solvers_bench)
cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${targets[@]}" | tail -1

t0=$SECONDS
echo "== ours vs Ceres (Google Benchmark, $REPS repetitions interleaved at random, $PROBLEMS problems each)"
"$BUILD_DIR/bin/ceres_compare_bench" --problems="$PROBLEMS" --export="$OUT" \
  --benchmark_repetitions="$REPS" --benchmark_min_time="$MIN_TIME" --benchmark_enable_random_interleaving=true \
  --benchmark_out="$OUT/ceres_compare.json" --benchmark_out_format=json >"$OUT/ceres_compare.txt"
echo "   done in $((SECONDS - t0)) s (console output in $OUT/ceres_compare.txt)"

echo "== scipy.optimize.least_squares on the exported problems"
"$PYTHON" tools/compare_scipy.py "$OUT" --repeats "$REPS" --bench-json "$OUT/ceres_compare.json" \
  --out "$OUT/scipy.json"

echo
echo "== rtls bench solve --method gn --anchors 8 --json"
"$BUILD_DIR/bin/rtls" bench solve --method gn --anchors 8 --json | tee "$OUT/rtls_bench_gn8.json"

if [[ $SOLVERS == 1 ]]; then
  echo
  echo "== every solver (bench/solvers_bench), fixes per second"
  "$BUILD_DIR/bin/solvers_bench" --benchmark_min_time="$SOLVERS_MIN_TIME" --benchmark_out="$OUT/solvers.json" \
    --benchmark_out_format=json >"$OUT/solvers.txt"
  "$PYTHON" - "$OUT/solvers.json" <<'EOF'
import json, sys
rows = {}
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    method, kind, anchors = b["name"].split("/")
    rows.setdefault((method, kind), {})[anchors] = b
cols = ["2", "4", "8", "16"]
print("fixes per CPU-second (Google Benchmark items_per_second), one run\n")
print("| solver | measurements | " + " | ".join(f"{c} anchors" for c in cols) + " | allocs/fix |")
print("|---|---|" + "---:|" * (len(cols) + 1))
for (method, kind), by in rows.items():
    cells = [f"{by[c]['items_per_second'] / 1e3:.0f} k" if c in by else "" for c in cols]
    allocs = max(b["allocs_per_fix"] for b in by.values())
    print(f"| {method} | {kind} | " + " | ".join(cells) + f" | {allocs:g} |")
EOF
fi
echo
echo "raw results in $OUT; total $SECONDS s"
