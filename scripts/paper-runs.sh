#!/usr/bin/env bash
# The paper-size runs (docs/benchmarks.md), one scene per call, resumable.
#
#   scripts/paper-runs.sh SCENE [--out DIR] [--threads N] [--jamlab BIN]
#
# SCENE is one of
#   spheres            examples/spheres-paper.json: 5000 spheres, preparation + 350 removals
#                      (the adopted protocol of docs/fidelity.md: mu = 0.5, walls 0.25 throughout)
#   ellipsoids-dense   examples/ellipsoids-paper-dense.json, preparation only (mu = 0, eta = 0)
#   ellipsoids-loose   examples/ellipsoids-paper-loose.json, preparation only (mu = 1000, eta = 1 Pa s)
#   ellipsoids         examples/ellipsoids-paper.json: the paper's campaign, preparation
#                      (mu = 1000, eta = 0.1 Pa s: phi near 0.575) + 800 removals
#   ellipsoids-proxy   examples/ellipsoids-proxy.json: issue 18's reduced proxy, 1500 ellipsoids
#                      in a box of the paper's height (a third of its area), preparation
#                      + 267 removals (the paper's fraction removed)
#   table LEDGER       print the step table (phi, chi_theta, wall time) of an existing ledger
#
# Each scene writes DIR/SCENE.ledger (default DIR: runs/, git-ignored) and a log
# beside it. A ledger that already exists is resumed, not restarted, so the
# command can be repeated after an interruption (SIGINT/SIGTERM leave the
# ledger at its last commit; a preparation continues from its last checkpoint
# in DIR/SCENE.ledger.preparing, saved every 10 min and on SIGINT/SIGTERM).
# At the end the script prints the rows that docs/benchmarks.md records: phi
# at steps 0, 100, 200, 300, 350 (spheres) or every 100 (ellipsoids), and the
# summed wall time.
#
# Cost on the 2-core machine of docs/benchmarks.md: spheres about 2 h with
# 2 threads; the ellipsoid preparations 0.5-2 h (dense) and several hours
# (loose); the 800-removal ellipsoid campaign is a cluster job.
# Exit codes: 0 ok, 1 a run failed, 2 bad usage.
set -euo pipefail

usage() { sed -n '2,30p' "$0" | sed 's/^# \{0,1\}//'; }

root=$(cd "$(dirname "$0")/.." && pwd)
scene=${1:-}
[[ -z "$scene" || "$scene" == "-h" || "$scene" == "--help" ]] && { usage; [[ -z "$scene" ]] && exit 2; exit 0; }
shift
out="$root/runs" threads=2 bin="$root/build/experiments/jamlab" table_ledger=""
if [[ "$scene" == table ]]; then
  table_ledger=${1:?"table needs a ledger folder"}
  shift
fi
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --jamlab) bin=$2; shift 2 ;;
    *) echo "paper-runs.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ -x "$bin" ]] || { echo "paper-runs.sh: no jamlab binary at $bin (build first, or pass --jamlab)" >&2; exit 2; }

# Print the rows benchmarks.md records from `jamlab inspect --json`.
table() {
  local tmp
  tmp=$(mktemp)
  "$bin" inspect "$1" --json > "$tmp"
  /usr/bin/python3 - "$tmp" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
steps = d["steps"]
# A branch numbers its steps from its branch point; count removals from the root.
offset = sum(e["branched_at"] for e in d["lineage"][1:] if e["branched_at"] >= 0)
last = offset + steps[-1]["step"]
marks = {offset, last} | set(range(0, last + 1, 100)) | ({350} if last >= 350 else set())
print("step  removal  grains  phi_after  certified  chi_theta (normalised)")
for s in steps:
    if offset + s["step"] in marks:
        chi = "-" if s.get("chi_theta") is None else "%.3f (%.3f)" % (s["chi_theta"], 2 * s["chi_theta"] - 1)
        print("%4d  %7d  %6d  %.4f     %-5s      %s"
              % (s["step"], offset + s["step"], s["grains"], s["phi_after"], s["certified"], chi))
wall = [s["wall_time"] for s in steps if s.get("wall_time") is not None]
print("steps %d, wall time %.0f s in all (this ledger)" % (len(steps), sum(wall)))
rem = sorted(s["wall_time"] for s in steps if s["step"] > 0 and s.get("wall_time") is not None)
if rem:
    print("median per removal %.1f s; hit the relaxation limit: %d"
          % (rem[len(rem) // 2], sum(1 for s in steps if s["hit_step_limit"])))
PY
  rm -f "$tmp"
}

if [[ "$scene" == table ]]; then
  table "$table_ledger"
  exit 0
fi

prep_only=0
case "$scene" in
  spheres) config="$root/examples/spheres-paper.json" ;;
  ellipsoids) config="$root/examples/ellipsoids-paper.json" ;;
  ellipsoids-proxy) config="$root/examples/ellipsoids-proxy.json" ;;
  ellipsoids-dense) config="$root/examples/ellipsoids-paper-dense.json"; prep_only=1 ;;
  ellipsoids-loose) config="$root/examples/ellipsoids-paper-loose.json"; prep_only=1 ;;
  *) echo "paper-runs.sh: unknown scene '$scene' (see --help)" >&2; exit 2 ;;
esac
mkdir -p "$out"
ledger="$out/$scene.ledger"
log="$out/$scene.log"
if [[ $prep_only == 1 ]]; then
  # The same scene with no removals: step 0 is the preparation.
  derived="$out/$scene.json"
  /usr/bin/python3 -c '
import json, sys
c = json.load(open(sys.argv[1]))
c["campaign"]["removals"] = 0
json.dump(c, open(sys.argv[2], "w"), indent=1)
' "$config" "$derived"
  config=$derived
fi
export OMP_WAIT_POLICY=PASSIVE
set +e
if [[ -d "$ledger" || -d "$ledger.preparing" ]]; then
  "$bin" resume "$ledger" --threads "$threads" 2>&1 | tee -a "$log"
else
  "$bin" run "$config" --ledger "$ledger" --threads "$threads" 2>&1 | tee -a "$log"
fi
rc=${PIPESTATUS[0]}
set -e
[[ $rc == 0 ]] || { echo "paper-runs.sh: jamlab exited with $rc; the ledger stays at its last commit" >&2; exit 1; }
table "$ledger"
