#!/usr/bin/env bash
# Two jamlab binaries side by side on the removals of one ledger: each
# `jamlab replay LEDGER --step K --force` is run ROUNDS times per binary,
# alternating the binaries, and the median wall time per step, their sum and
# the ratio BASE / CANDIDATE are printed. Every replay must reproduce the
# recorded state hash (exit 0), so the two binaries are also shown to give
# the same bits. Needs the machine otherwise idle (stop background runs).
#
#   tests/bench/replay_cost.sh BASE_BIN CANDIDATE_BIN LEDGER THREADS ROUNDS STEP [STEP ...]
#
# Exit codes: 0 ok, 1 a replay failed or did not reproduce its hash, 2 bad usage.
set -u
[[ $# -ge 6 ]] || { echo "usage: replay_cost.sh BASE_BIN CANDIDATE_BIN LEDGER THREADS ROUNDS STEP [STEP ...]" >&2; exit 2; }
base=$1 cand=$2 ledger=$3 threads=$4 rounds=$5
shift 5
for b in "$base" "$cand"; do [[ -x $b ]] || { echo "replay_cost.sh: $b is not an executable" >&2; exit 2; }; done
[[ -d $ledger ]] || { echo "replay_cost.sh: $ledger is not a ledger folder" >&2; exit 2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# One timed replay; appends "STEP WHICH SECONDS" to the times file.
one() {  # bin which step
  local t0 t1
  t0=$(date +%s.%N)
  if ! "$1" --threads "$threads" -q replay "$ledger" --step "$3" --force > "$tmp/log" 2>&1; then
    echo "replay_cost.sh: $1 failed on step $3:" >&2; tail -3 "$tmp/log" >&2; exit 1
  fi
  t1=$(date +%s.%N)
  echo "$3 $2 $(echo "$t1 - $t0" | bc)" >> "$tmp/times"
}
for ((r = 0; r < rounds; ++r)); do
  for k in "$@"; do
    if (( r % 2 == 0 )); then one "$base" base "$k"; one "$cand" cand "$k"
    else one "$cand" cand "$k"; one "$base" base "$k"; fi
  done
done
/usr/bin/python3 - "$tmp/times" "$threads" "$rounds" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
steps = sorted({int(r[0]) for r in rows})
med = {(s, w): statistics.median(float(r[2]) for r in rows if int(r[0]) == s and r[1] == w)
       for s in steps for w in ("base", "cand")}
print(f"threads {sys.argv[2]}, medians of {sys.argv[3]} replays per step and binary (wall seconds, ledger load included)")
print(f"{'step':>6} {'base':>9} {'candidate':>10} {'ratio':>7}")
for s in steps:
    print(f"{s:>6} {med[s, 'base']:9.2f} {med[s, 'cand']:10.2f} {med[s, 'base'] / med[s, 'cand']:7.2f}")
tb = sum(med[s, 'base'] for s in steps); tc = sum(med[s, 'cand'] for s in steps)
print(f"{'sum':>6} {tb:9.2f} {tc:10.2f} {tb / tc:7.2f}")
PY
