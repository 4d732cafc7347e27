#!/usr/bin/env bash
# Every block of a fresh tower, one turn each (issue 17: every legal block
# ends standing, tight or risky, or is refused before anything moves; no
# failed turn, no fall): one new game per block, then the table by level.
# About 4 minutes a seed on 2 cores.
#   scripts/every-block.sh [JENGA_BINARY] [LEVELS] [SEEDS...]
set -euo pipefail
bin=${1:-build/jenga}
levels=${2:-18}
shift $(( $# > 2 ? 2 : $# )) || true
seeds=${*:-1}
out=${EVERY_OUT:-$(mktemp -d)}
echo "raw turn lines in $out" >&2
for s in $seeds; do
  mkdir -p "$out/$s"
  seq 0 $((3 * levels - 1)) | xargs -P 2 -I{} sh -c \
    "'$bin' play --levels '$levels' --seed '$s' --blocks {} --turns 1 > '$out/$s/{}.jsonl' 2>&1 || true"
done
python3 - "$out" $seeds <<'PY'
import collections, glob, json, os, sys
out, seeds = sys.argv[1], sys.argv[2:]
cols = ["standing", "tight", "risky", "refused", "failed", "fallen"]
for s in seeds:
    by = collections.defaultdict(collections.Counter)
    notes = []
    for f in glob.glob(f"{out}/{s}/*.jsonl"):
        block = int(os.path.basename(f).split(".")[0])
        text = open(f).read()
        lines = [json.loads(l) for l in text.splitlines() if l.startswith("{")]
        turn = next((l for l in lines if "outcome" in l), None)
        # no turn line: the select was refused (illegal, cannot_take), in words on stderr
        outcome = turn["outcome"] if turn else "refused"
        by[turn["from"]["level"] if turn else block // 3][outcome] += 1
        if outcome in ("failed", "fallen"):
            notes.append(f"  block {block}: {outcome}: {turn['reason']}")
    total = collections.Counter()
    print(f"seed {s}\n{'level':>5} " + " ".join(f"{c:>8}" for c in cols))
    for level in sorted(by):
        total.update(by[level])
        print(f"{level:>5} " + " ".join(f"{by[level][c]:>8}" for c in cols))
    print(f"{'all':>5} " + " ".join(f"{total[c]:>8}" for c in cols))
    print("\n".join(notes))
PY
