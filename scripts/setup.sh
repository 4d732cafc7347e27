#!/usr/bin/env bash
# Installs every Debian package the project needs (idempotent, no prompts),
# then configures and builds.
# Usage: scripts/setup.sh [build-dir]     packages, configure, build
#        scripts/setup.sh --deps-only     packages only
set -euo pipefail
cd "$(dirname "$0")/.."
DEPS_ONLY=0
if [[ "${1:-}" == "--deps-only" ]]; then DEPS_ONLY=1; shift; fi
BUILD_DIR="${1:-build}"

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libode-dev libcpp-httplib-dev nlohmann-json3-dev libcli11-dev
  libosmesa6-dev libjpeg62-turbo-dev libturbojpeg0-dev libpng-dev zlib1g-dev
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev ffmpeg
  libgtest-dev libgmock-dev libbenchmark-dev
  liborocos-kdl-dev libompl-dev
  chromium
  nginx   # scripts/cluster.sh and tests/cluster: several servers behind one proxy
)
# node and npm: the machine may ship its own (which conflicts with Debian's npm)
command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  # installing nginx would start the system's nginx on port 80: no package
  # may start a service here (policy-rc.d's 101), scripts/cluster.sh runs its own
  policy=""
  if [[ ! -e /usr/sbin/policy-rc.d ]]; then
    policy=/usr/sbin/policy-rc.d
    trap '$SUDO rm -f "$policy"' EXIT  # removed also when the install fails
    printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$policy" >/dev/null
    $SUDO chmod +x "$policy"
  fi
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
  [[ -n "$policy" ]] && $SUDO rm -f "$policy"
fi

if ((DEPS_ONLY)); then exit 0; fi

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
