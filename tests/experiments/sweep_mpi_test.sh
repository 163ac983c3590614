#!/usr/bin/env bash
# A sweep over MPI ranks: `mpirun -n 2 --oversubscribe jamlab sweep run DIR --mpi`.
# Rank 0 hands out the tasks; every good task must end done, its ledger bit
# for bit a plain `jamlab run` of its config, and the failing ones (a stored
# packing that does not exist) reported failed after their retries, without
# stopping the others.
#   sweep_mpi_test.sh JAMLAB MPIRUN
set -euo pipefail
jamlab="$1"
mpirun="$2"
tmp="$(mktemp -d /tmp/jamlab-sweep-mpi.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/spec.json" <<JSON
{
  "base": {"seed": 3, "grains": {"count": 30, "radius": 0.005}, "container": {"kind": "cylinder", "radius": 0.025},
           "preparation": {"max_time": 1.0}, "campaign": {"removals": 1, "max_relax_time": 0.1},
           "measure": {"bulk_margin_diameters": 1}},
  "grid": {"campaign.removals": [0, 1]},
  "protocols": {"ok": {}, "broken": {"from": {"ledger": "$tmp/no-such-ledger", "step": 0}}},
  "seeds": [1, 2]
}
JSON
"$jamlab" sweep plan "$tmp/spec.json" --out "$tmp/s" -q
set +e
"$mpirun" -n 2 --oversubscribe "$jamlab" sweep run "$tmp/s" --mpi --retries 1 > "$tmp/run.txt" 2>&1
rc=$?
set -e
cat "$tmp/run.txt"
fail() { echo "FAIL: $*"; exit 1; }
[[ $rc -eq 1 ]] || fail "mpirun exit $rc, expected 1 (failed tasks)"
grep -q "sweep: MPI with 2 rank(s)" "$tmp/run.txt" || fail "no MPI line"
"$jamlab" sweep status "$tmp/s" | tee "$tmp/status.txt"
grep -q "^8 tasks: 4 done, 0 running, 4 failed, 0 pending" "$tmp/status.txt" || fail "status"
for id in broken_removals=0_s1 broken_removals=1_s2; do
  grep -q "\"attempts\":2" "$tmp/s/tasks/$id/status.json" || fail "$id: not retried once"
done
# One good task against a plain run of its config: the same state hashes.
"$jamlab" run "$tmp/s/tasks/ok_removals=1_s2/config.json" --ledger "$tmp/ref" -q
hashes() { "$jamlab" inspect "$1" --json | /usr/bin/python3 -c \
  'import json,sys; print(" ".join(s["state_hash"] for s in json.load(sys.stdin)["steps"]))'; }
a="$(hashes "$tmp/ref")"
b="$(hashes "$tmp/s/tasks/ok_removals=1_s2/ledger")"
echo "reference: $a"
echo "sweep:     $b"
[[ -n "$a" && "$a" == "$b" ]] || fail "state hashes differ"
echo "PASS"
