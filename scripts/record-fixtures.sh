#!/usr/bin/env bash
# Re-records the committed fixture sessions (tests/fixtures/sessions) that
# tests/game/fixtures_test.cpp replays bit for bit. Any change to physics,
# planning or the skills changes every hash: after such a change on purpose,
# run this, check the printed outcomes, and commit the new files.
#   scripts/record-fixtures.sh [JENGA_BINARY]   (default build/jenga)
set -euo pipefail
bin=${1:-build/jenga}
dir=$(cd "$(dirname "$0")/.." && pwd)/tests/fixtures/sessions
mkdir -p "$dir"
# a normal game: three middle blocks (levels 3, 4, 2) taken from an 8-level tower, all standing
"$bin" play --levels 8 --seed 3 --blocks 10,13,7 --record "$dir/normal.jsonl"
# a game that ends in a fall: level 2 left on one edge block (8, then the
# middle 7), then level 3 the same way (11, 10)
# (the watch and the tipping refusal off: a careful robot backs off before
# this fall, or refuses the block)
"$bin" play --levels 8 --seed 3 --blocks 8,7,11,10 --watch-moved 1 --refuse-tipping false --record "$dir/fall.jsonl" || true
# a build: 24 blocks scattered, found by the camera, built into 8 levels
"$bin" play --build --blocks 24 --seed 4 --record "$dir/build.jsonl"
ls -l "$dir"
