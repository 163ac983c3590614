#!/usr/bin/env bash
# Same-bits guard for refactors (issue 15's rule): runs the two quick examples for a few
# removals with a given jamlab build, at 1 and 2 threads, and prints every step's state
# hash. Two builds give the same bits when their outputs are identical:
#   scripts/bits-guard.sh build/experiments/jamlab > before.txt
#   (change, rebuild)
#   scripts/bits-guard.sh build/experiments/jamlab | diff before.txt -
# Takes 3-5 minutes on 2 cores. Exit code: 0 ok, 1 a run failed, 2 bad usage.
set -u
# Idle OpenMP threads sleep: on a busy machine spinning ones would take a core each.
export OMP_WAIT_POLICY=PASSIVE
BIN=${1:?usage: bits-guard.sh JAMLAB_BINARY}
[[ -x $BIN ]] || { echo "bits-guard: $BIN is not an executable" >&2; exit 2; }
BIN=$(readlink -f "$BIN")
here=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
for ex in spheres-quick:3 ellipsoids-quick:2; do
  name=${ex%%:*} n=${ex##*:}
  /usr/bin/python3 - "$here/examples/$name.json" "$name.json" "$n" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); c["campaign"]["removals"] = int(sys.argv[3])
json.dump(c, open(sys.argv[2], "w"))
PY
  for t in 1 2; do
    "$BIN" run "$name.json" --ledger "$name-$t.ledger" --threads "$t" -q > /dev/null 2>&1 \
      || { echo "bits-guard: $name at $t threads failed" >&2; exit 1; }
    "$BIN" inspect "$name-$t.ledger" --json | /usr/bin/python3 -c "
import json, sys
for s in json.load(sys.stdin)['steps']:
    print('$name', 'threads=$t', 'step', s['step'], s['state_hash'])"
  done
done
