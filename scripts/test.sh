#!/usr/bin/env bash
# Quick start, tests: set up, build, run the whole suite; then build and run it again under
# AddressSanitizer + UndefinedBehaviorSanitizer (skip that second pass with --no-sanitize); every parser
# is fuzzed for 15 s in between (--no-fuzz skips that).
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=1
fuzz=1
for a in "$@"; do
  [[ $a == --no-sanitize ]] && sanitize=0
  [[ $a == --no-fuzz ]] && fuzz=0
done

start=$SECONDS
phase() { echo "== $* [$((SECONDS - start)) s]"; }  # elapsed time at each phase: the CI budget is 45 min

scripts/setup.sh
JOBS=${JOBS:-$(nproc)}

phase "format (clang-format --dry-run -Werror)"
find apps bench fuzz include src tests tools -name '*.[ch]pp' -print0 | xargs -0 clang-format --dry-run -Werror

# -g1 (line tables, no variable locations): full -g costs ~35 % more compile time on the Eigen-heavy units.
phase "build (RelWithDebInfo -g1, warnings as errors)"
BUILD_DIR=build scripts/build.sh -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
phase "tests"
ctest --test-dir build --output-on-failure -j "$JOBS"

if ((fuzz)); then
  phase "fuzz every parser (libFuzzer, 15 s per target)"
  scripts/fuzz.sh --time 15
fi

if ((sanitize)); then
  phase "build (ASan + UBSan, clang)"
  # -O1 without NDEBUG: Eigen's own bounds assertions stay on. clang (which the fuzz targets use too)
  # compiles the same sanitizers in about a quarter less time than GCC, whose UBSan null/alignment checks
  # slow its optimiser (docs/performance.md, Build and CI time); the GCC build above keeps -Werror on
  # GCC's warnings, this one on clang's. A build-asan/ configured earlier keeps its compiler.
  CXX=${ASAN_CXX:-clang++} BUILD_DIR=build-asan scripts/build.sh -DRTLS_SANITIZE=ON -DRTLS_BUILD_BENCH=OFF \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1"
  phase "tests under ASan + UBSan"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j "$JOBS"
fi
phase "done"
