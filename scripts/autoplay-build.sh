#!/usr/bin/env bash
# Build mode over seeds (issue 6 target: 24 blocks -> a standing 8-level tower
# in >= 9 of 10 seeds): runs `jenga play --build` per seed and tabulates
# placed blocks, levels, sim time per block and wall time.
#   scripts/autoplay-build.sh [JENGA_BINARY] [BLOCKS] [SEEDS...]
set -euo pipefail
bin=${1:-build/jenga}
blocks=${2:-24}
shift $(( $# > 2 ? 2 : $# )) || true
seeds=${*:-1 2 3 4 5 6 7 8 9 10}
out=$(mktemp -d)
for s in $seeds; do
  "$bin" play --build --blocks "$blocks" --seed "$s" > "$out/$s.jsonl" 2>&1 || true
done
python3 - "$out" $seeds <<'PY'
import json, sys
out, seeds = sys.argv[1], sys.argv[2:]
ok = 0
print(f"{'seed':>4} {'ok':>3} {'placed':>6} {'levels':>6} {'looks':>5} {'sim s/block':>11} {'sim s':>7} {'wall s':>7}  reason")
for s in seeds:
    lines = [json.loads(l) for l in open(f"{out}/{s}.jsonl") if l.startswith("{")]
    b = next((l for l in lines if l.get("build")), None)
    if b is None:
        print(f"{s:>4} no build line: {open(f'{out}/{s}.jsonl').read()[:200]}")
        continue
    ok += b["ok"] and b["levels"] * 3 >= b["total"]
    print(f"{s:>4} {'yes' if b['ok'] else 'no':>3} {b['placed']:>6} {b['levels']:>6} {b['looks']:>5} "
          f"{b['sim_seconds_per_block']:>11.2f} {b['sim_seconds']:>7.1f} {b['wall_seconds']:>7.1f}  {b['reason']}")
print(f"standing towers: {ok} of {len(seeds)}")
PY
