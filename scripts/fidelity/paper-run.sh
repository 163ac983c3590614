#!/usr/bin/env bash
# A paper-size sphere campaign for issue 16 item 4: examples/spheres-paper.json with
# config overrides, in the background-friendly way (1 thread, nice 10, resumable).
#
#   scripts/fidelity/paper-run.sh DIR NAME BIN [KEY=JSON ...]
#
# Writes DIR/NAME.json (the example with each dotted KEY set to its JSON value, once:
# an existing DIR/NAME.json is kept, so a rerun resumes the same campaign), then runs
# it into DIR/NAME.ledger, or resumes that ledger when it exists. BIN is a jamlab
# binary copied under runs/ (so rebuilding main does not change a running campaign).
# Appends "NAME rc=... wall=...s bin=... date" to DIR/done.txt.
# Example (mu = 0.5 throughout, the nearest candidate at 2000 spheres):
#   scripts/fidelity/paper-run.sh runs/paper paper-c05 runs/jamlab-XXXX \
#     preparation.friction=0.5 campaign.friction=0.5
# Exit codes: those of jamlab run / resume; 2 for bad usage.
set -uo pipefail
[[ $# -ge 3 ]] || { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
root=$(cd "$(dirname "$0")/../.." && pwd)
dir=$1 name=$2 bin=$(realpath "$3"); shift 3
[[ -x "$bin" ]] || { echo "paper-run.sh: $bin is not an executable" >&2; exit 2; }
mkdir -p "$dir" && cd "$dir" || exit 2
if [[ ! -f "$name.json" ]]; then
  /usr/bin/python3 - "$root/examples/spheres-paper.json" "$name.json" "$@" <<'PY' || exit 2
import json, sys
src, out, sets = sys.argv[1], sys.argv[2], sys.argv[3:]
c = json.load(open(src))
for kv in sets:
    key, _, value = kv.partition("=")
    if not value:
        sys.exit(f"paper-run.sh: expected KEY=JSON, got {kv!r}")
    node = c
    *parents, leaf = key.split(".")
    for p in parents:
        node = node.setdefault(p, {})
    node[leaf] = json.loads(value)
json.dump(c, open(out, "w"), indent=1)
PY
fi
s=$(date +%s)
if [[ -d "$name.ledger" ]]; then
  nice -n 10 "$bin" resume "$name.ledger" --threads 1 -q >> "$name.log" 2>&1; rc=$?
else
  nice -n 10 "$bin" run "$name.json" --ledger "$name.ledger" --threads 1 -q >> "$name.log" 2>&1; rc=$?
fi
echo "$name rc=$rc wall=$(( $(date +%s) - s ))s bin=$bin $(date -u +%FT%TZ)" | tee -a done.txt
exit $rc
