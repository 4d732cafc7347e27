#!/usr/bin/env bash
# Autoplay over seeds (issue 6 target: >= 10 consecutive successful turns in
# >= 8 of 10 seeded 18-level games, sim time per turn <= 20 s, wall <= sim):
# runs `jenga play --autoplay` per seed and tabulates turns survived, the
# longest run of standing turns, tight blocks, sim and wall time per turn.
# Slow (minutes a seed): run it in the background.
#   scripts/autoplay-seeds.sh [JENGA_BINARY] [LEVELS] [TURNS] [SEEDS...]
set -euo pipefail
bin=${1:-build/jenga}
levels=${2:-18}
turns=${3:-12}
shift $(( $# > 3 ? 3 : $# )) || true
seeds=${*:-1 2 3 4 5 6 7 8 9 10}
out=${AUTOPLAY_OUT:-$(mktemp -d)}
mkdir -p "$out"
echo "raw turn lines in $out" >&2
for s in $seeds; do
  "$bin" play --autoplay --levels "$levels" --seed "$s" --turns "$turns" > "$out/$s.jsonl" 2>&1 || true
done
python3 - "$out" $seeds <<'PY'
import json, sys
out, seeds = sys.argv[1], sys.argv[2:]
good = 0
print(f"{'seed':>4} {'turns':>5} {'stand':>5} {'run':>4} {'tight':>5} {'failed':>6} {'fell':>4} {'sim s/turn':>10} {'wall s/turn':>11}  last")
for s in seeds:
    lines = [json.loads(l) for l in open(f"{out}/{s}.jsonl") if l.startswith("{")]
    turns = [l for l in lines if "outcome" in l]
    run = best = 0
    for t in turns:
        if t["outcome"] == "standing":
            run += 1; best = max(best, run)
        elif t["outcome"] != "tight":
            run = 0
    stand = [t for t in turns if t["outcome"] == "standing"]
    sim = sum(t["sim_seconds"] for t in stand) / max(len(stand), 1)
    wall = sum(t["wall_seconds"] for t in stand) / max(len(stand), 1)
    fell = any(t["outcome"] == "fallen" for t in turns)
    good += best >= 10
    last = turns[-1]["reason"][:60] if turns else open(f"{out}/{s}.jsonl").read()[:60]
    print(f"{s:>4} {len(turns):>5} {len(stand):>5} {best:>4} {sum(t['outcome']=='tight' for t in turns):>5} "
          f"{sum(t['outcome']=='failed' for t in turns):>6} {'yes' if fell else 'no':>4} {sim:>10.1f} {wall:>11.1f}  {last}")
print(f"seeds with >= 10 consecutive standing turns: {good} of {len(seeds)}")
PY
