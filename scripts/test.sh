#!/usr/bin/env bash
# Sets everything up (Debian packages, npm packages for the browser tests),
# builds, and runs every test through ctest. Usage: scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
if [[ -f tests/e2e/package.json ]]; then
  (cd tests/e2e && { [[ -d node_modules ]] || npm install --no-audit --no-fund --loglevel=error; })
fi
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 900
