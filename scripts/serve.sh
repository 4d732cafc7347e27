#!/usr/bin/env bash
# Sets everything up, builds, and starts the server on http://127.0.0.1:8080.
# Extra arguments go to `jenga serve` (e.g. --port 9000 --levels 12).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
if build/jenga serve --help >/dev/null 2>&1; then
  exec build/jenga serve "$@"
fi
# the web layer has not landed yet: show what the executable can do
exec build/jenga --help
