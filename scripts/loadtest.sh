#!/usr/bin/env bash
# Load test of the real-time server on this machine: `rtls serve` (Release) with UDP ingest, one-shot
# GN pipeline and the SQLite history, driven by `rtls loadgen` over loopback at a list of rates; one
# fresh server per rate. Prints per rate what was sent, the fixes/s the server published and its
# latency from arrival to publication (p50/p99/max). See docs/performance.md §Server.
#
#   scripts/loadtest.sh                       # rates 50k 100k 200k 300k 400k epochs/s, 10 s each
#   RATES="100000 300000" DURATION=5 scripts/loadtest.sh
#
# Environment: BUILD_DIR (default build-bench), RATES, DURATION (s), TAGS (default 2000), BATCH (epochs
# per datagram, default 32), ANCHORS (4 or 8, default 4), WORKERS (engine threads, default 0 = one per
# core), HISTORY_INTERVAL (s per tag between stored fixes, default 1), OUT (default a temporary dir).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-bench}
RATES=${RATES:-"50000 100000 200000 300000 400000"}
DURATION=${DURATION:-10}
TAGS=${TAGS:-2000}
BATCH=${BATCH:-32}
ANCHORS=${ANCHORS:-4}
WORKERS=${WORKERS:-0}
HISTORY_INTERVAL=${HISTORY_INTERVAL:-1}
OUT=${OUT:-$(mktemp -d /tmp/rtls-loadtest.XXXXXX)}
mkdir -p "$OUT"

echo "== machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1); load: $(cut -d' ' -f1-3 /proc/loadavg)"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)" --target rtls_cli | tail -1
RTLS="$BUILD_DIR/bin/rtls"

{
  echo "id,x,y,z"
  if [[ $ANCHORS == 8 ]]; then
    echo "A0,0,0,0.5"; echo "A1,30,0,3"; echo "A2,30,30,0.5"; echo "A3,0,30,3"
    echo "A4,15,0,4"; echo "A5,30,15,1"; echo "A6,15,30,4"; echo "A7,0,15,1"
  else
    echo "A0,0,0,0.5"; echo "A1,30,0,3"; echo "A2,30,30,0.5"; echo "A3,0,30,3"
  fi
} >"$OUT/anchors.csv"

printf "%10s %12s %12s %12s %9s %9s %9s %8s %8s\n" "rate" "sent/s" "fixes/s" "meas/s" "p50 ms" "p99 ms" "max ms" "shed" "unsolved"
for rate in $RATES; do
  rm -f "$OUT/history.db"*
  cat >"$OUT/site.yaml" <<YAML
site: {name: loadtest}
anchors_file: anchors.csv
server: {listen: "127.0.0.1:0"}
ingest: {udp: "127.0.0.1:0", workers: $WORKERS}
history: {path: history.db, interval: $HISTORY_INTERVAL}
pipelines: [{solver: gn, filter: none}]
YAML
  "$RTLS" serve --config "$OUT/site.yaml" >"$OUT/serve-$rate.log" 2>&1 &
  pid=$!
  for _ in $(seq 50); do grep -q "UDP ingest on port" "$OUT/serve-$rate.log" && break; sleep 0.1; done
  http=$(sed -n 's|.*listening on http://\(127.0.0.1:[0-9]*\)/.*|\1|p' "$OUT/serve-$rate.log")
  udp=$(sed -n 's|.*UDP ingest on port \([0-9]*\).*|\1|p' "$OUT/serve-$rate.log")
  "$RTLS" loadgen --target "127.0.0.1:$udp" --http "$http" --anchors "$OUT/anchors.csv" --tags "$TAGS" \
    --rate "$rate" --duration "$DURATION" --max-epochs $((rate * DURATION * 2)) --batch "$BATCH" \
    --format binary --measurement range >"$OUT/loadgen-$rate.json"
  kill "$pid"; wait "$pid" || true
  python3 - "$OUT/loadgen-$rate.json" "$rate" "$ANCHORS" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
def g(*keys, d=None):
    v = j
    for k in keys:
        if not isinstance(v, dict) or k not in v:
            return d
        v = v[k]
    return v
sent = g("send_rate", d=0)
fixes = g("server", "fixes_per_s", d=0)
lat = g("server", "latency", d={})
shed = g("server", "counters", "shed", d="?")
lost = g("sent_epochs", d=0) - g("server", "fixes_delta", d=0)  # shed, or dropped by the kernel's UDP buffer
print(f"{int(sys.argv[2]):10d} {sent:12.0f} {fixes:12.0f} {fixes * int(sys.argv[3]):12.0f} "
      f"{lat.get('p50_ms', 0):9.3f} {lat.get('p99_ms', 0):9.3f} {lat.get('max_ms', 0):9.2f} {shed!s:>8} {lost:>8}")
PY
done
echo "raw output: $OUT"
