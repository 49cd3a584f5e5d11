#!/usr/bin/env bash
# Installs everything uwb-rtls needs from Debian's packages and configures the build. Idempotent:
# packages already present are not reinstalled, and `apt-get update` runs only when something is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev libceres-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev gnuplot-nox
  libboost-dev libssl-dev openssl libproj-dev libsqlite3-dev libmosquitto-dev mosquitto sqlite3
  chromium clang clang-format libclang-rt-14-dev
  libxgboost-dev libopencv-ml-dev libsvm-dev
  python3 python3-numpy python3-scipy python3-sklearn
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Front end of the web view and its end-to-end test: npm packages pinned by web/package-lock.json.
if [[ -f web/package.json ]]; then
  if ! command -v npm >/dev/null; then
    SUDO=""
    [[ $(id -u) -ne 0 ]] && SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
  fi
  if [[ ! -d web/node_modules ]] || [[ web/package-lock.json -nt web/node_modules ]]; then
    (cd web && npm ci --no-audit --no-fund --loglevel=error)
  fi
fi
