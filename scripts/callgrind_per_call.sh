#!/usr/bin/env bash
# Instructions per call of one function in one Google Benchmark, counted by valgrind's callgrind:
# deterministic where this VM's timings are not (docs/performance.md). The benchmark runs twice,
# differing only in --benchmark_min_time, and the figure is the difference of the function's
# inclusive instructions over the difference of its calls, so that start-up and set-up cancel.
#   scripts/callgrind_per_call.sh BENCH_BINARY BENCHMARK [FUNCTION] [SHORT LONG]
#     BENCHMARK  a benchmark name, matched exactly (e.g. BM_TrackerProcess/ekf_toa)
#     FUNCTION   the function counted (default rtls::track::Tracker::process)
#     SHORT LONG the two --benchmark_min_time values in seconds (default 0.02 0.3)
set -euo pipefail
[[ $# -ge 2 ]] || { sed -n '2,/^set -e/{/^#/p}' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
bin=$1
bench=$2
fn=${3:-rtls::track::Tracker::process}
short=${4:-0.02}
long=${5:-0.3}
command -v valgrind >/dev/null || { echo "callgrind_per_call.sh: valgrind is not installed" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Sums calls and inclusive cost of the calls into functions whose name contains $fn.
count() {
  awk -v fn="$fn(" '
    /^c?fn=\(/ {
      id = $0; sub(/^c?fn=\(/, "", id); name = id; sub(/\).*/, "", id)
      if (sub(/^[0-9]+\) /, "", name)) names[id] = name
      if ($0 ~ /^cfn=/) cur = names[id]
      next
    }
    /^calls=/ {
      if (index(cur, fn) > 0) {
        n = $0; sub(/^calls=/, "", n); sub(/ .*/, "", n); calls += n
        getline; incl += $2
      }
    }
    END { printf "%d %d\n", calls, incl }' "$1"
}

pattern=$(printf '%s' "$bench" | sed 's/[][\\.*^$+?(){}|]/\\&/g')  # the name as a literal regex
for t in "$short" "$long"; do
  valgrind --tool=callgrind --callgrind-out-file="$work/$t.out" "$bin" \
    --benchmark_filter="^${pattern}\$" --benchmark_min_time="$t" >/dev/null 2>&1
done
read -r calls_a incl_a < <(count "$work/$short.out")
read -r calls_b incl_b < <(count "$work/$long.out")
(( calls_b > calls_a )) || { echo "callgrind_per_call.sh: no calls of $fn in $bench" >&2; exit 1; }
echo "$bench: $(( (incl_b - incl_a) / (calls_b - calls_a) )) instructions per $fn (over $(( calls_b - calls_a )) calls)"
