#!/usr/bin/env bash
# Builds the libFuzzer targets of the wire decoders (fuzz/) with clang and ASan+UBSan, compiling only
# the sources they need, writes a seed corpus with fuzz/make_seeds, and runs each target.
#   scripts/fuzz.sh [--time SECONDS] [--out DIR]     default 20 s per target, DIR = build-fuzz
# Exits non-zero if a target crashes (the reproducer is left in DIR/crash-*).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
time=20
out="$root/build-fuzz"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --time) time="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    *) echo "usage: $0 [--time SECONDS] [--out DIR]" >&2; exit 2 ;;
  esac
done

cxx=${FUZZ_CXX:-$(command -v clang++-14 || command -v clang++ || true)}
if [[ -z "$cxx" ]]; then echo "fuzz.sh: clang++ not found (scripts/setup.sh installs clang)" >&2; exit 2; fi
eigen=$(pkg-config --cflags-only-I eigen3 2>/dev/null || echo -I/usr/include/eigen3)
common=(-std=c++20 -O1 -g -fno-omit-frame-pointer -I"$root/include" -I"$root/src" -I"$root/fuzz" $eigen)
san=(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
libs=(-lfmt)
sources=(src/core/anchor.cpp src/serve/wire_common.cpp src/serve/json_wire.cpp src/serve/binary_wire.cpp)

mkdir -p "$out/obj"
objs=()
for s in "${sources[@]}"; do
  o="$out/obj/$(basename "${s%.cpp}").o"
  if [[ ! -f "$o" || "$root/$s" -nt "$o" || "$root/include/rtls/serve/wire.hpp" -nt "$o" ]]; then
    "$cxx" "${common[@]}" "${san[@]}" -fsanitize=fuzzer-no-link -c "$root/$s" -o "$o"
  fi
  objs+=("$o")
done
"$cxx" "${common[@]}" "${san[@]}" "$root/fuzz/make_seeds.cpp" "${objs[@]}" "${libs[@]}" -o "$out/make_seeds"
"$out/make_seeds" "$out/seeds" >/dev/null

status=0
for target in json binary; do
  exe="$out/fuzz_${target}_wire"
  "$cxx" "${common[@]}" "${san[@]}" -fsanitize=fuzzer "$root/fuzz/fuzz_${target}_wire.cpp" "${objs[@]}" \
    "${libs[@]}" -o "$exe"
  mkdir -p "$out/corpus/$target"
  extra=()
  [[ -d "$root/fuzz/corpus/$target" ]] && extra=("$root/fuzz/corpus/$target")
  echo "== fuzz_${target}_wire for ${time} s"
  if ! (cd "$out" && "$exe" -max_total_time="$time" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 "$out/corpus/$target" "$out/seeds/$target" "${extra[@]}" 2>"$out/${target}.log"); then
    echo "fuzz_${target}_wire FAILED: see $out/${target}.log" >&2
    tail -n 40 "$out/${target}.log" >&2
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|cov:" "$out/${target}.log" | tail -n 3
done
exit $status
