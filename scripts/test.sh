#!/usr/bin/env bash
# Sets everything up (Debian packages, npm packages for the browser tests),
# builds, and runs every test through ctest. Usage: scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --deps-only
# the browser tests' driver, before configuring: CMake registers them when it is there
(cd tests/e2e && { [[ -d node_modules/playwright-core ]] || npm install --no-audit --no-fund --loglevel=error; })
scripts/setup.sh build
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 900
