#!/usr/bin/env bash
# Autoplay over seeds (issue 17 target: >= 30 standing turns before the first
# fall or failed turn in 9 of 10 18-level games on seeds not tuned on, median
# sim time per standing turn <= 16 s, wall below sim): runs `jenga play
# --autoplay` per seed (two at a time) and tabulates the turns, the standing
# turns before the first fall or failure, tight and risky probes, failures,
# falls, and the median sim and wall time per standing turn.
# About half a minute a seed on 2 cores; AUTOPLAY_ARGS="--queue" passes options on.
#   scripts/autoplay-seeds.sh [JENGA_BINARY] [LEVELS] [TURNS] [SEEDS...]
set -euo pipefail
bin=${1:-build/jenga}
levels=${2:-18}
turns=${3:-60}
shift $(( $# > 3 ? 3 : $# )) || true
seeds=${*:-1 2 3 4 5 6 7 8 9 10}
out=${AUTOPLAY_OUT:-$(mktemp -d)}
mkdir -p "$out"
echo "raw turn lines in $out" >&2
printf '%s\n' $seeds | xargs -P 2 -I{} sh -c \
  "'$bin' play --autoplay --levels '$levels' --seed {} --turns '$turns' ${AUTOPLAY_ARGS:-} > '$out/{}.jsonl' 2>&1 || true"

python3 - "$out" $seeds <<'PY'
import json, statistics, sys
out, seeds = sys.argv[1], sys.argv[2:]
good = 0
print(f"{'seed':>5} {'turns':>5} {'stand':>5} {'first':>5} {'tight':>5} {'risky':>5} {'failed':>6} {'fell':>4} {'sim s/turn':>10} {'wall s/turn':>11}  end")
for s in seeds:
    lines = [json.loads(l) for l in open(f"{out}/{s}.jsonl") if l.startswith("{")]
    turns = [l for l in lines if "outcome" in l]
    # standing turns before the first fall or failed turn (tight and risky break nothing)
    first = 0
    for t in turns:
        if t["outcome"] in ("fallen", "failed"):
            break
        first += t["outcome"] == "standing"
    stand = [t for t in turns if t["outcome"] == "standing"]
    sim = statistics.median([t["sim_seconds"] for t in stand]) if stand else 0.0
    wall = statistics.median([t["wall_seconds"] for t in stand]) if stand else 0.0
    count = lambda o: sum(t["outcome"] == o for t in turns)
    good += first >= 30
    summary = next((l for l in lines if l.get("summary")), {})
    end = next((t["reason"] for t in turns if t["outcome"] in ("fallen", "failed")), None)
    end = (end or summary.get("over_reason") or f"{len(turns)} turns played")[:70]
    print(f"{s:>5} {len(turns):>5} {len(stand):>5} {first:>5} {count('tight'):>5} {count('risky'):>5} "
          f"{count('failed'):>6} {'yes' if count('fallen') else 'no':>4} {sim:>10.1f} {wall:>11.2f}  {end}")
print(f"seeds with >= 30 standing turns before the first fall or failed turn: {good} of {len(seeds)}")
print("(sim and wall s/turn: medians over the standing turns)")
PY
