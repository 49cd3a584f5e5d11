#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (one per parser) with clang and ASan+UBSan, compiling only the
# sources each needs (not through CMake), and runs them on their seed corpora (fuzz/corpus/<name>/ plus
# the seeds fuzz/make_seeds writes for the wire decoders). docs/fuzzing.md describes every target.
#   scripts/fuzz.sh [--time S] [--runs N] [--only NAME[,NAME...]] [--jobs J] [--opt L] [--out DIR] [--timeout T] [--known] [--list]
#     --time S   run each target for S seconds (default 20; with --runs: at most S seconds, default none)
#     --runs N   run each target for N executions (-runs=N; a long campaign)
#     --opt L    optimisation level of the build (default 1; 0 compiles ~40 % faster but runs the
#                targets many times slower); objects are kept per level
#     --only     run only these targets (see --list)
#     --jobs J   targets run at once (default: the number of cores; 1 for a campaign on a shared machine)
#     --out DIR  build and work directory (default build-fuzz); objects are reused while no source or
#                header they were built from is newer, and the grown corpus stays in DIR/corpus/<name>
#     --timeout T  seconds one input may take before it counts as a hang (default 10; raise it for a
#                campaign beside other work, where a starved process can trip it)
#     --known    also check the known findings that the targets skip by default (FUZZ_KNOWN=1)
# Exits non-zero if a target crashes or breaks an invariant (the reproducer is DIR/<name>-crash-*).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
time=""
runs=""
opt=""
only=""
jobs=$(nproc 2>/dev/null || echo 2)
out="$root/build-fuzz"
list=0
timeout=10
usage() { sed -n '2,/^set -e/{/^#/p}' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --time) time="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --opt) opt="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --timeout) timeout="$2"; shift 2 ;;
    --known) export FUZZ_KNOWN=1; shift ;;
    --list) list=1; shift ;;
    *) usage ;;
  esac
done
[[ "$out" = /* ]] || out="$PWD/$out"
[[ -n "$runs" || -n "$time" ]] || time=20
[[ -n "$opt" ]] || opt=1
obj="$out/obj-O$opt"

# ---- the targets: name → the sources it links (besides fuzz/fuzz_<name>.cpp), libraries, max_len --------
# Sources under fuzz/ other than the targets are checkers, built without coverage instrumentation.
io="src/io/csv.cpp src/io/diagnostics.cpp src/core/anchor.cpp src/core/utf8.cpp"
wire="src/core/anchor.cpp src/core/utf8.cpp src/core/rx_diagnostics.cpp src/serve/text.cpp src/serve/wire_common.cpp src/serve/json_wire.cpp src/serve/binary_wire.cpp"
declare -A SRC LIBS MAXLEN
names=(json_wire binary_wire csv config json_output http_request ws_message omlox_ws)
SRC[json_wire]="$wire";   LIBS[json_wire]="-lfmt";   MAXLEN[json_wire]=8192
SRC[binary_wire]="$wire"; LIBS[binary_wire]="-lfmt"; MAXLEN[binary_wire]=8192
SRC[csv]="$io src/core/fix.cpp src/io/anchors_io.cpp src/io/importers.cpp src/io/measurements_io.cpp
  src/io/inter_anchor_io.cpp src/io/fixes_io.cpp src/io/track_io.cpp src/io/rx_diagnostics_io.cpp
  src/io/twr_log_io.cpp src/io/arrival_log_io.cpp src/io/device_ticks.cpp src/io/records.cpp
  src/ranging/twr_range.cpp src/ranging/twr_intervals.cpp src/ranging/twr_timestamps.cpp
  src/ranging/tdoa_pipeline.cpp src/ranging/blink_assembly.cpp src/ranging/wireless_sync.cpp
  src/ranging/tdoa_gate.cpp src/ranging/blink_tdoa.cpp"
LIBS[csv]="-lfmt"; MAXLEN[csv]=8192
SRC[config]="$io src/core/fix.cpp src/io/anchors_io.cpp src/serve/config.cpp src/serve/address_filter.cpp src/serve/log_level.cpp
  src/serve/zone.cpp src/serve/zone_config.cpp src/serve/site.cpp src/serve/text.cpp"
LIBS[config]="-lfmt -lyaml-cpp"; MAXLEN[config]=4096
SRC[json_output]="src/core/anchor.cpp src/core/utf8.cpp src/core/fix.cpp src/serve/fix_json.cpp src/serve/live_state.cpp
  src/serve/text.cpp src/serve/latency.cpp src/serve/site.cpp src/serve/zone.cpp fuzz/json_parse.cpp"
LIBS[json_output]="-lfmt"; MAXLEN[json_output]=2048
SRC[http_request]="src/serve/static_files.cpp src/serve/url.cpp"
LIBS[http_request]="-lfmt"; MAXLEN[http_request]=20000
SRC[ws_message]="src/serve/ws_subscription.cpp src/core/utf8.cpp src/serve/text.cpp fuzz/json_parse.cpp"
LIBS[ws_message]="-lfmt"; MAXLEN[ws_message]=4096
SRC[omlox_ws]="src/serve/omlox_ws.cpp src/core/utf8.cpp fuzz/json_parse.cpp"
LIBS[omlox_ws]="-lfmt"; MAXLEN[omlox_ws]=4096

if ((list)); then printf '%s\n' "${names[@]}"; exit 0; fi
selected=()
if [[ -n "$only" ]]; then
  IFS=, read -r -a selected <<<"$only"
  for t in "${selected[@]}"; do
    [[ -n "${SRC[$t]+x}" ]] || { echo "fuzz.sh: unknown target '$t' (known: ${names[*]})" >&2; exit 2; }
  done
else
  selected=("${names[@]}")
fi

cxx=${FUZZ_CXX:-$(command -v clang++-14 || command -v clang++ || true)}
if [[ -z "$cxx" ]]; then echo "fuzz.sh: clang++ not found (scripts/setup.sh installs clang)" >&2; exit 2; fi
eigen=$(pkg-config --cflags-only-I eigen3 2>/dev/null || echo -I/usr/include/eigen3)
# clang (unlike GCC) wants `.template as<bool>()` in rtls/sim/yaml_field.hpp: a patched copy of that one
# header, regenerated from the original whenever it changes, shadows it (a no-op once it is fixed).
shim="$out/shim/rtls/sim/yaml_field.hpp"
mkdir -p "$(dirname "$shim")" "$obj"
sed 's/\bf\.node_\.as</f.node_.template as</' "$root/include/rtls/sim/yaml_field.hpp" >"$shim.new"
if cmp -s "$shim.new" "$shim"; then rm "$shim.new"; else mv "$shim.new" "$shim"; fi
common=(-std=c++20 -O"$opt" -gline-tables-only -fno-omit-frame-pointer -I"$out/shim" -I"$root/include" -I"$root/src"
        -I"$root/fuzz" $eigen)
san=(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
flags_id=$(cat <(echo "$cxx ${common[*]} ${san[*]}") "$root/fuzz/coverage_ignore.txt" | md5sum | cut -c1-12)
if [[ "$(cat "$obj/flags" 2>/dev/null)" != "$flags_id" ]]; then rm -f "$obj"/*.o; echo "$flags_id" >"$obj/flags"; fi

# ---- objects: each source once, rebuilt when it or a header it included (its -MMD list) is newer -------
obj_of() { local s=$1; s=${s%.cpp}; echo "$obj/${s//\//_}.o"; }
stale() {  # object, source
  local o=$1 d=${1%.o}.d f
  [[ -f "$o" && -f "$d" && ! "$2" -nt "$o" ]] || return 0
  for f in $(sed -e 's/^[^:]*://' -e 's/\\$//' "$d"); do [[ "$f" -nt "$o" ]] && return 0; done
  return 1
}
compile() {  # source (relative to root), extra flags...
  local s=$1 o; shift
  o=$(obj_of "$s")
  stale "$o" "$root/$s" || return 0
  "$cxx" "${common[@]}" "${san[@]}" "$@" -MMD -MF "${o%.o}.d" -c "$root/$s" -o "$o.tmp" && mv "$o.tmp" "$o"
}
declare -A wanted=()
for t in "${selected[@]}"; do
  for s in ${SRC[$t]} "fuzz/fuzz_$t.cpp"; do wanted[$s]=1; done
done
[[ " ${selected[*]} " == *" json_wire "* || " ${selected[*]} " == *" binary_wire "* ]] && wanted[fuzz/make_seeds.cpp]=1
rm -f "$obj"/*.failed
for s in "${!wanted[@]}"; do
  case "$s" in
    fuzz/fuzz_*.cpp | src/*) extra=(-fsanitize=fuzzer-no-link -fsanitize-coverage-ignorelist="$root/fuzz/coverage_ignore.txt") ;;
    *) extra=() ;;  # checkers and the seed writer: not instrumented for coverage
  esac
  (compile "$s" "${extra[@]}" || touch "$(obj_of "$s").failed") &
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
done
wait
if compgen -G "$obj/*.failed" >/dev/null; then echo "fuzz.sh: compilation failed" >&2; exit 2; fi

link() {  # target
  local t=$1 exe="$obj/fuzz_$1" objs=() s
  for s in ${SRC[$t]} "fuzz/fuzz_$t.cpp"; do objs+=("$(obj_of "$s")"); done
  local newest=0 o
  for o in "${objs[@]}"; do [[ -f "$exe" && ! "$o" -nt "$exe" ]] || newest=1; done
  ((newest)) || return 0
  # shellcheck disable=SC2086
  "$cxx" "${san[@]}" -fsanitize=fuzzer "${objs[@]}" ${LIBS[$t]} -o "$exe.tmp" && mv "$exe.tmp" "$exe"
}
rm -f "$out"/*.link-failed
for t in "${selected[@]}"; do
  (link "$t" || touch "$out/$t.link-failed") &
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
done
wait
if compgen -G "$out/*.link-failed" >/dev/null; then echo "fuzz.sh: link failed" >&2; exit 2; fi
if [[ -n "${wanted[fuzz/make_seeds.cpp]:-}" ]]; then
  o=$(obj_of fuzz/make_seeds.cpp)
  if [[ ! -f "$obj/make_seeds" || "$o" -nt "$obj/make_seeds" ]]; then
    "$cxx" "${san[@]}" "$o" $(for s in $wire; do obj_of "$s"; done) -lfmt -o "$obj/make_seeds"
  fi
  "$obj/make_seeds" "$out/seeds" >/dev/null
fi

# ---- runs ---------------------------------------------------------------------------------------------
run() {  # target → DIR/<target>.log; returns the fuzzer's status
  local t=$1 dirs=("$out/corpus/$t")
  mkdir -p "$out/corpus/$t"
  [[ -d "$root/fuzz/corpus/$t" ]] && dirs+=("$root/fuzz/corpus/$t")
  [[ -d "$out/seeds/$t" ]] && dirs+=("$out/seeds/$t")
  local budget=()
  [[ -n "$time" ]] && budget+=(-max_total_time="$time")
  [[ -n "$runs" ]] && budget+=(-runs="$runs")
  local rc=0
  # Every allocation's stack goes into ASan's stack depot, which never shrinks: over a long campaign
  # the ever-new stacks of a recursive parser (yaml-cpp) made `config` slow from ~5 000 to ~450
  # exec/s. Three frames keep it small; a crash's own stack is whole, and rerunning the reproducer
  # without this option gives full allocation stacks. ASAN_OPTIONS from the caller wins.
  local asan=${ASAN_OPTIONS:-malloc_context_size=3}
  (cd "$out" && ASAN_OPTIONS=$asan "$obj/fuzz_$t" "${budget[@]}" -max_len="${MAXLEN[$t]}" -timeout="$timeout" -rss_limit_mb=2048 \
     -print_final_stats=1 -artifact_prefix="$out/$t-" "${dirs[@]}" >"$out/$t.log" 2>&1) || rc=$?
  echo "$rc" >"$out/$t.status"
}
summary() {  # target status
  local t=$1 log="$out/$1.log" execs rate cov
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -n 1)
  printf '%-13s %-6s %12s execs %8s exec/s  %s\n' "$t" "$2" "${execs:-?}" "${rate:-?}" "${cov:-}"
}
echo "== fuzzing ${selected[*]}: ${runs:+$runs runs }${time:+$time s }each, $jobs at a time (-O$opt)"
status=0
for t in "${selected[@]}"; do
  rm -f "$out/$t.status"
  run "$t" &
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
done
wait
for t in "${selected[@]}"; do
  if [[ "$(cat "$out/$t.status" 2>/dev/null)" == 0 ]]; then
    summary "$t" ok
  else
    summary "$t" FAILED
    echo "fuzz_$t FAILED: see $out/$t.log (reproducer: $(ls "$out/$t"-* 2>/dev/null | tail -n 1))" >&2
    grep -E -m 1 -A 30 'invariant failed|ERROR: |runtime error|terminate called' "$out/$t.log" >&2 || tail -n 30 "$out/$t.log" >&2
    status=1
  fi
done
exit $status
